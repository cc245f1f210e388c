"""Scene building and independent geometric references for the Blender tests.

Nothing here uses the add-on's own code: meshes are read with plain per-element Python access and the
references come from scipy, so a bug in pip_addon cannot hide itself.
"""
import importlib
import os

import bpy
import numpy as np
from mathutils import Vector
from scipy.spatial import ConvexHull

#: Colour distance above which a pixel is not background: 8-bit PNG quantisation plus dithering.
PIXEL_TOLERANCE = 3 / 255

#: Blender primitives by name, each closed and convex, with the operator arguments used.
PRIMITIVES = {
    "cube": (bpy.ops.mesh.primitive_cube_add, {"size": 2.0}),
    "cone": (bpy.ops.mesh.primitive_cone_add, {"vertices": 32, "radius1": 1.0, "depth": 2.0}),
    "uvsphere": (bpy.ops.mesh.primitive_uv_sphere_add, {"segments": 16, "ring_count": 8}),
    "cylinder": (bpy.ops.mesh.primitive_cylinder_add, {"vertices": 24}),
    "icosphere": (bpy.ops.mesh.primitive_ico_sphere_add, {"subdivisions": 2}),
}

#: Object transforms for operand A and B: off-centre, rotated and non-uniformly scaled, so that a reader
#: that ignored matrix_world would give different volumes.
PLACE_A = {"location": (-1.5, 0.3, 0.0), "rotation": (0.3, 0.2, 0.1), "scale": (1.0, 0.7, 1.2)}
PLACE_B = {"location": (1.5, 0.0, 0.5), "rotation": (0.0, 0.0, 0.4), "scale": (0.9, 0.9, 1.1)}


def addon_module_name():
    """The enabled add-on's module: "pip_addon", or "bl_ext.<repository>.pip_addon" as an extension (run.py
    sets PIP_ADDON_MODULE once it has enabled it)."""
    return os.environ.get("PIP_ADDON_MODULE", "pip_addon")


def addon_part(dotted=""):
    """The add-on's module ``dotted`` ("operators", "core.estimate"; "" for the package) under its real name."""
    name = addon_module_name()
    return importlib.import_module(f"{name}.{dotted}" if dotted else name)


def compat():
    """The add-on's compatibility module, for reading F-curves the same way on every Blender."""
    return addon_part("compat")


def add_primitive(kind, name, location=(0, 0, 0), rotation=(0, 0, 0), scale=(1, 1, 1)):
    """Add a primitive mesh object ``kind`` (a PRIMITIVES key) named ``name`` with the given transform."""
    operator, arguments = PRIMITIVES[kind]
    operator(location=location, rotation=rotation, **arguments)
    obj = bpy.context.active_object
    obj.name = name
    obj.scale = scale
    return obj


def select_pair(a, b):
    """Select exactly a and b, with b (the end shape) active."""
    for obj in bpy.context.view_layer.objects:
        obj.select_set(False)
    a.select_set(True)
    b.select_set(True)
    bpy.context.view_layer.objects.active = b


def world_mesh(obj):
    """(world vertices (N,3) float64, polygons as tuples) of obj's evaluated mesh at the current frame."""
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    matrix = evaluated.matrix_world
    vertices = np.array([tuple(matrix @ Vector(v.co)) for v in mesh.vertices], dtype=np.float64)
    polygons = [tuple(p.vertices) for p in mesh.polygons]
    evaluated.to_mesh_clear()
    return vertices, polygons


def signed_volume(vertices, polygons):
    """Volume enclosed by the polygons (fan-triangulated), positive for outward windings.

    Measured from the vertex centroid, which keeps the tetrahedra small and the cancellation mild.
    """
    p = vertices - vertices.mean(axis=0)
    total = 0.0
    for polygon in polygons:
        for i in range(1, len(polygon) - 1):
            total += np.dot(p[polygon[0]], np.cross(p[polygon[i]], p[polygon[i + 1]]))
    return total / 6.0


def hull_of_sums(vertices_a, vertices_b, t):
    """scipy ConvexHull of all (1-t)·a + t·b: the reference shape of C(t) for convex A and B."""
    sums = (1.0 - t) * vertices_a[:, None, :] + t * vertices_b[None, :, :]
    return ConvexHull(sums.reshape(-1, 3))


def directed_edges(polygons):
    """All directed edges (u, v) of the polygons, in a list (duplicates kept)."""
    return [(p[i], p[(i + 1) % len(p)]) for p in polygons for i in range(len(p))]


def run_pip(**properties):
    """bpy.ops.pip.interpolate as the UI calls it (with its own undo step); returns the operator's result."""
    return bpy.ops.pip.interpolate('EXEC_DEFAULT', True, **properties)


def pip_object():
    """The single object whose name starts with PIP_ (fails the test otherwise)."""
    found = [obj for obj in bpy.data.objects if obj.name.startswith("PIP_")]
    assert len(found) == 1, [obj.name for obj in bpy.data.objects]
    return found[0]


def render_rgba(scene, path):
    """Render a still to path and return its pixels, (height, width, 4) floats in [0, 1]."""
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(str(path))
    pixels = np.empty(len(image.pixels), dtype=np.float32)
    image.pixels.foreach_get(pixels)
    shape = (image.size[1], image.size[0], 4)
    bpy.data.images.remove(image)
    return pixels.reshape(shape)


def foreground(pixels):
    """Boolean mask of the pixels that differ from the background (read from a corner)."""
    return np.abs(pixels[..., :3] - pixels[0, 0, :3]).max(axis=2) > PIXEL_TOLERANCE


def merged_facet_count(hull, angle_tolerance):
    """Faces of a scipy hull once neighbouring triangles whose normals differ by < angle_tolerance are merged."""
    parent = list(range(len(hull.simplices)))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    cos_tolerance = np.cos(angle_tolerance)
    for i, neighbours in enumerate(hull.neighbors):
        for j in neighbours:
            if hull.equations[i, :3] @ hull.equations[j, :3] > cos_tolerance:
                parent[root(i)] = root(j)
    return len({root(i) for i in range(len(parent))})


def fibonacci_directions(count=200):
    """``count`` unit vectors spread evenly over the sphere (a Fibonacci lattice), (count, 3)."""
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    phi = np.pi * (1.0 + 5 ** 0.5) * k
    r = np.sqrt(1.0 - z * z)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def support(vertices, directions):
    """Support function h(n) = max over vertices of n·v, for each direction (K,)."""
    return (vertices @ directions.T).max(axis=0)


def rebuild():
    """bpy.ops.pip.rebuild as the UI calls it (with its own undo step)."""
    return bpy.ops.pip.rebuild('EXEC_DEFAULT', True)


def join(objects, name):
    """Join ``objects`` into one mesh object named ``name`` (its loose parts are the objects) and return it."""
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in objects)
    bpy.context.view_layer.objects.active = objects[0]
    bpy.ops.object.join()
    joined = bpy.context.active_object
    joined.name = name
    return joined


#: Relative volume tolerance for "a PIP end is its source" (both meshes are stored in float32).
END_VOLUME_RTOL = 1e-6


def blender_triangles(obj):
    """(world vertices (N,3), loop triangles (T,3)) of obj's evaluated mesh, as Blender tessellates it."""
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    if hasattr(mesh, "calc_loop_triangles"):
        mesh.calc_loop_triangles()
    matrix = evaluated.matrix_world
    vertices = np.array([tuple(matrix @ Vector(v.co)) for v in mesh.vertices], dtype=np.float64)
    triangles = np.array([tuple(t.vertices) for t in mesh.loop_triangles], dtype=np.int64).reshape(-1, 3)
    evaluated.to_mesh_clear()
    if matrix.determinant() < 0:
        triangles = triangles[:, ::-1]
    return vertices, triangles


def tetra_volume(vertices, triangles):
    """Signed volume of the closed triangles, by signed tetrahedra from the vertex mean."""
    p = vertices - vertices.mean(axis=0)
    return float(np.einsum("ij,ij->i", p[triangles[:, 0]], np.cross(p[triangles[:, 1]], p[triangles[:, 2]])).sum()
                 / 6.0)


def pip_end(obj, t):
    """(world positions, distinct polygons of non-zero area) of the PIP object at t = 0 or 1."""
    blocks = obj.data.shape_keys.key_blocks
    block = blocks[0] if t == 0 else blocks[1]
    matrix = obj.matrix_world
    positions = np.array([tuple(matrix @ Vector(p.co)) for p in block.data], dtype=np.float64)
    scale = np.ptp(positions, axis=0).max()
    seen, polygons = set(), []
    for polygon in obj.data.polygons:
        corners = list(polygon.vertices)
        q = positions[corners]
        area = np.linalg.norm(sum(np.cross(q[i], q[(i + 1) % len(q)]) for i in range(len(q))))
        if area <= 1e-10 * scale * scale:
            continue  # an edge ⊕ edge or vertex ⊕ face feature, a segment or a point at this end
        normal = tuple(np.sign(np.round(sum(np.cross(q[i], q[(i + 1) % len(q)]) for i in range(len(q))) / area, 3)))
        key = (frozenset(map(tuple, np.round(q, 6))), normal)  # a wall between two parts: both sides stay
        if key not in seen:
            seen.add(key)
            polygons.append(corners)
    return positions, polygons


def polygon_volume(positions, polygons):
    """Signed volume bounded by ``polygons`` (lists of indices into positions), each fanned from its first corner."""
    triangles = np.array([(p[0], p[i], p[i + 1]) for p in polygons for i in range(1, len(p) - 1)])
    return tetra_volume(positions, triangles)


def assert_end_is(pip, t, source):
    """The PIP object at t (0 or 1) is ``source`` as Blender draws it: the same volume, no vertex that is not
    one of the source's, the same support function in 200 directions (#11)."""
    positions, polygons = pip_end(pip, t)
    vertices, triangles = blender_triangles(source)
    expected = tetra_volume(vertices, triangles)
    assert abs(polygon_volume(positions, polygons) - expected) <= END_VOLUME_RTOL * abs(expected), (t, expected)
    size = np.ptp(vertices, axis=0).max()
    used = np.unique([i for p in polygons for i in p])
    distance = np.min(np.linalg.norm(positions[used][:, None, :] - vertices[None, :, :], axis=2), axis=1)
    assert distance.max() <= 1e-6 * size, f"a PIP vertex at t={t} is {distance.max():.3g} from every vertex"
    directions = fibonacci_directions()
    np.testing.assert_allclose(support(positions[used], directions), support(vertices, directions),
                               atol=1e-6 * size)


def open_cube_object(name, **place):
    """A 2-unit cube (placed by add_primitive's ``place``) with its top face deleted: an open mesh, four
    boundary edges."""
    import bmesh
    obj = add_primitive("cube", name, **place)
    mesh = bmesh.new()
    mesh.from_mesh(obj.data)
    top = max(mesh.faces, key=lambda face: face.calc_center_median().z)
    bmesh.ops.delete(mesh, geom=[top], context='FACES_ONLY')
    mesh.to_mesh(obj.data)
    mesh.free()
    return obj
