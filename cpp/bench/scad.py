"""OpenSCAD source for the benchmark and reference scripts (no pipcore, no bpy: Blender scripts import it too)."""


def scad_polyhedron(vertices, faces):
    """An OpenSCAD polyhedron() statement of the vertices printed exactly (repr of each double) and the faces
    reversed (OpenSCAD wants them clockwise seen from outside)."""
    points = ",\n".join("[" + ", ".join(repr(float(c)) for c in v) + "]" for v in vertices)
    polygons = ",\n".join("[" + ", ".join(str(i) for i in reversed(f)) + "]" for f in faces)
    return f"polyhedron(points=[\n{points}],\nfaces=[\n{polygons}]);"
