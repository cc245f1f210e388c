"""Create PIP and Apply PIP at Frame give the same arrays in every Blender process (#12, session 14).

Blender's UV sphere operator (3.4 and 4.3) makes the same vertices and polygons in every process, but the
polygons in another order, and the PIP followed that order: the same scene made the torus 48×24 → UV sphere PIP
in another order, and its exact solid with 7,484 vertices in one run and 7,480 in the next. Each
Blender here is a new process (`blender -b` running this file as a script) that builds the same scene, makes
the PIP and its exact solid at t = ½ and writes every array of both; a third one also reverses the order of
the sphere's polygons (bmesh sort) before the build, so the test does not rely on the operator to shuffle them.
The reference is the first process's arrays: the others must equal them bit for bit, but for the corner
normals: Blender's own vertex normals of the sphere differ by one float32 step (1.2e-7) in about 90 of its 1,446
coordinates from one process to the next (it sums each vertex's polygon normals in polygon order), and the PIP
carries its sources' normals as Blender gives them.
"""
import os
import subprocess
import sys

import numpy as np

#: Set in the Blenders this test starts: the .npz file to write (and "reversed" to reverse the sphere's polygons)
OUT = "PIP_REPEATABLE_OUT"
REVERSED = "PIP_REPEATABLE_REVERSED"
#: Custom normals are stored as two 16-bit angles (test_apply_at_frame.py): a source normal one float32 step
#: away can land one step of those away, about 1e-4 (9e-5 seen on the solid, 3e-6 on the PIP).
NORMAL_ATOL = 5e-4


def child():
    """Make the torus 24×12 → UV sphere PIP, apply it at frame 51 of 1..101 and write both meshes' arrays."""
    import importlib

    import bmesh
    import bpy
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples"))
    import common
    addon = common.enable_addon()
    api, compat = addon.api, importlib.import_module(f"{addon.__name__}.compat")
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 101
    bpy.ops.mesh.primitive_torus_add(major_segments=24, minor_segments=12, major_radius=1.0, minor_radius=0.35)
    torus = bpy.context.active_object
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.6, location=(1.4, 0.0, 0.3))
    sphere = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    if os.environ.get(REVERSED):
        mesh = bmesh.new()
        mesh.from_mesh(sphere.data)
        mesh.faces.ensure_lookup_table()
        count = len(mesh.faces)
        mesh.faces.sort(key=lambda face: count - face.index)
        mesh.to_mesh(sphere.data)
        mesh.free()
    obj = api.create_pip(torus, sphere, method="general")
    arrays = mesh_arrays("pip", obj.data, compat)
    arrays.update(mesh_arrays("solid", api.apply_at_frame(obj, 51).data, compat))
    arrays["sphere_first_polygon"] = np.array(sphere.data.polygons[0].vertices[:])
    np.savez(os.environ[OUT], **arrays)


def mesh_arrays(prefix, mesh, compat):
    """Every array of ``mesh`` a user sees: positions (and shape keys), polygons, materials, smooth flags, UV
    maps, corner normals (the add-on's compat), integer face attributes."""
    out = {"positions": read(mesh.vertices, "co", np.float32, 3), "corners": read(mesh.loops, "vertex_index"),
           "sizes": read(mesh.polygons, "loop_total"), "materials": read(mesh.polygons, "material_index"),
           "smooth": read(mesh.polygons, "use_smooth", bool), "normals": compat.corner_normals(mesh)}
    for block in mesh.shape_keys.key_blocks if mesh.shape_keys else ():
        out[f"key {block.name}"] = read(block.data, "co", np.float32, 3)
    for layer in mesh.uv_layers:
        out[f"uv {layer.name}"] = read(layer.data, "uv", np.float32, 2)
    for attribute in mesh.attributes:
        if attribute.domain == 'FACE' and attribute.data_type == 'INT':
            out[f"attribute {attribute.name}"] = read(attribute.data, "value")
    return {f"{prefix} {name}": values for name, values in out.items()}


def read(collection, name, dtype=np.int32, width=1):
    """collection.foreach_get(name) as a flat array."""
    values = np.empty(len(collection) * width, dtype=dtype)
    collection.foreach_get(name, values)
    return values


def run_blender(tmp_path, name, reversed_polygons=False):
    """The arrays a new Blender process writes (child()), as a dict."""
    import bpy
    out = tmp_path / f"{name}.npz"
    env = dict(os.environ, **{OUT: str(out)})
    env.pop(REVERSED, None)
    if reversed_polygons:
        env[REVERSED] = "1"
    finished = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
                               "--python", os.path.abspath(__file__)], env=env, capture_output=True, text=True,
                              timeout=300)
    assert finished.returncode == 0, finished.stdout[-2000:] + finished.stderr[-2000:]
    with np.load(out) as arrays:
        return dict(arrays)


def test_create_pip_and_its_exact_solid_are_the_same_in_every_blender_process(tmp_path):
    runs = [run_blender(tmp_path, "first"), run_blender(tmp_path, "second"),
            run_blender(tmp_path, "reversed", reversed_polygons=True)]
    first = runs[0]
    assert len(first["solid positions"]) > 3 * 500 and {"pip uv UVMap", "solid uv UVMap"} <= set(first)
    # the reversed run did build from the sphere's polygons in another order
    assert not np.array_equal(runs[2]["sphere_first_polygon"], first["sphere_first_polygon"])
    for name, other in (("second", runs[1]), ("reversed", runs[2])):
        assert sorted(other) == sorted(first), name
        exact = [key for key in first if "sphere" not in key and "normals" not in key]
        differ = [key for key in exact if not np.array_equal(first[key], other[key])]
        assert not differ, f"the {name} Blender's arrays differ from the first's: {differ}"
        for key in ("pip normals", "solid normals"):
            assert np.abs(first[key] - other[key]).max() < NORMAL_ATOL, (name, key)


def test_a_pip_numbered_otherwise_is_rebuilt_in_its_own_numbering(empty_scene):
    """A PIP from before session 14 followed its sources' polygon order: simulated by renumbering the mesh of a
    new one (bmesh sort: vertices and polygons reversed, shape keys and attributes moving with them). Its rebuild
    gives the same PIP numbered otherwise; it must keep the mesh, the user's own attribute and the numbering."""
    import bmesh
    import bpy
    from helpers import addon_part
    api = addon_part("api")
    bpy.ops.mesh.primitive_torus_add(major_segments=12, minor_segments=8, major_radius=1.0, minor_radius=0.35)
    torus = bpy.context.active_object
    bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8, radius=0.6, location=(1.4, 0.0, 0.3))
    obj = api.create_pip(torus, bpy.context.active_object, method="general")
    edit = bmesh.new()
    edit.from_mesh(obj.data)
    for elements in (edit.verts, edit.faces):
        elements.ensure_lookup_table()
        count = len(elements)
        elements.sort(key=lambda element: count - element.index)
    edit.to_mesh(obj.data)
    edit.free()
    mesh = obj.data
    mine = mesh.attributes.new("users_own", 'FLOAT', 'FACE')
    mine.data.foreach_set("value", np.arange(len(mesh.polygons), dtype=np.float32))
    before = {name: read(mesh.shape_keys.key_blocks[name].data, "co", np.float32, 3) for name in ("Basis", "PIP")}
    corners = read(mesh.loops, "vertex_index")
    api.rebuild(obj)
    assert obj.data == mesh and "users_own" in mesh.attributes  # the mesh kept, with the user's attribute
    assert np.array_equal(read(mesh.loops, "vertex_index"), corners)
    for name, positions in before.items():
        assert np.array_equal(read(mesh.shape_keys.key_blocks[name].data, "co", np.float32, 3), positions), name


if __name__ == "__main__" and os.environ.get(OUT):
    child()
