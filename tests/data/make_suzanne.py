"""Writes tests/data/suzanne_filled.json: Blender's monkey with its eyes filled (Edit Mode, Select All,
Mesh > Clean Up > Fill Holes, sides 0), a mesh Blender reports as manifold (issue #11).

Run once, from the repository root: blender -b --factory-startup --python tests/data/make_suzanne.py
"""
import json
import pathlib

import bmesh
import bpy

bpy.ops.mesh.primitive_monkey_add()
obj = bpy.context.active_object
bpy.ops.object.mode_set(mode="EDIT")
bpy.ops.mesh.select_all(action="SELECT")
bpy.ops.mesh.fill_holes(sides=0)
bpy.ops.object.mode_set(mode="OBJECT")
mesh = obj.data
bm = bmesh.new()
bm.from_mesh(mesh)
assert all(e.is_manifold for e in bm.edges) and all(v.is_manifold for v in bm.verts), "Blender says not manifold"
bm.free()
data = {
    "blender": bpy.app.version_string,
    # float32 as Blender stores them, written with repr so that json round-trips them exactly
    "vertices": [list(v.co) for v in mesh.vertices],
    "face_sizes": [len(p.vertices) for p in mesh.polygons],
    "face_indices": [i for p in mesh.polygons for i in p.vertices],
}
out = pathlib.Path(__file__).resolve().parent / "suzanne_filled.json"
out.write_text(json.dumps(data, separators=(",", ":")) + "\n")
print(f"wrote {out}: {len(mesh.vertices)} vertices, {len(mesh.polygons)} faces")
