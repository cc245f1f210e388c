"""The only module that moves data between Blender meshes and numpy (foreach_get / foreach_set)."""
import bpy
import numpy as np

from . import compat
from .core import MeshArrays


def read_world_mesh(obj, depsgraph):
    """The evaluated mesh of ``obj`` (modifiers, shape keys applied) in world coordinates, as MeshArrays."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        return _world_arrays(mesh, np.array(evaluated.matrix_world, dtype=np.float64))
    finally:
        evaluated.to_mesh_clear()


def _world_arrays(mesh, matrix):
    """MeshArrays of ``mesh`` transformed by the 4×4 ``matrix``; windings flip back when it mirrors."""
    local = _get(mesh.vertices, "co", np.float32, 3 * len(mesh.vertices)).reshape(-1, 3)
    world = local.astype(np.float64) @ matrix[:3, :3].T + matrix[:3, 3]
    sizes, indices = _polygon_loops(mesh)
    if np.linalg.det(matrix[:3, :3]) < 0.0:
        indices = _reverse_each(sizes, indices)
    return MeshArrays(vertices=world, face_sizes=sizes, face_indices=indices)


def _polygon_loops(mesh):
    """(face_sizes, face_indices) of ``mesh``, polygons in order, each polygon's loops in order."""
    count = len(mesh.polygons)
    starts = _get(mesh.polygons, "loop_start", np.int32, count)
    sizes = _get(mesh.polygons, "loop_total", np.int32, count)
    loop_vertices = _get(mesh.loops, "vertex_index", np.int32, len(mesh.loops))
    offsets = np.cumsum(sizes) - sizes
    loops = np.repeat(starts - offsets, sizes) + np.arange(int(sizes.sum()))
    return sizes, loop_vertices[loops]


def _reverse_each(sizes, indices):
    """Reverse the vertex order of every polygon in the concatenated ``indices``."""
    ends = np.cumsum(sizes)
    position = np.repeat(ends - sizes, sizes) + np.repeat(ends - 1, sizes) - np.arange(len(indices))
    return indices[position]


def _get(collection, attribute, dtype, count):
    """collection.foreach_get(attribute) into a new flat array of ``count`` elements."""
    values = np.empty(count, dtype=dtype)
    collection.foreach_get(attribute, values)
    return values


def read_world_source(obj, depsgraph):
    """(MeshArrays in world coordinates, material_index per polygon) of obj's evaluated mesh."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        arrays = _world_arrays(mesh, np.array(evaluated.matrix_world, dtype=np.float64))
        return arrays, _get(mesh.polygons, "material_index", np.int32, len(mesh.polygons))
    finally:
        evaluated.to_mesh_clear()


def replace_family_mesh(obj, family, key_names, materials=()):
    """Give ``obj`` a new mesh holding the core.family.CombinationMesh ``family`` in place of its current one.

    Basis = control 0 and one relative shape key per further control, named ``key_names`` (a plain PIP:
    "PIP", whose value is t; an extended PIP: its weights, driven or baked). Kept from the old mesh: its name,
    the materials (or ``materials`` when given, for a new object), the value of every key that keeps its
    name, and the shape-key action with its slot (the user's keyframes on t, or baked weights); drivers are
    not kept (the caller adds them). The old mesh is removed when nothing else uses it. Returns the new mesh.
    """
    old = obj.data
    old_key = old.shape_keys
    binding = compat.action_binding(old_key.animation_data if old_key else None)
    kept = {b.name: (b.value, b.slider_min, b.slider_max) for b in old_key.key_blocks} if old_key else {}
    mesh = bpy.data.meshes.new(old.name)
    _fill_mesh(mesh, family.controls[0], family.face_sizes, family.face_indices)
    for material in (materials or old.materials):
        mesh.materials.append(material)
    obj.data = mesh
    obj.shape_key_add(name="Basis", from_mix=False)
    for name, positions in zip(key_names, family.controls[1:]):
        block = obj.shape_key_add(name=name, from_mix=False)
        block.data.foreach_set("co", np.ascontiguousarray(positions, dtype=np.float32).ravel())
        value, low, high = kept.get(name, (0.0, 0.0, 1.0))  # t or a weight: [0, 1] unless the user widened it
        block.slider_min, block.slider_max = low, high
        block.value = value
    if binding[0] is not None and mesh.shape_keys is not None:
        compat.assign_action(mesh.shape_keys, *binding)
    mesh.update()
    if old.users == 0:
        name = old.name
        bpy.data.meshes.remove(old)
        mesh.name = name
    return mesh


def set_face_ints(mesh, name, values):
    """Write the integer face attribute ``name`` (created if missing) from ``values`` (F,)."""
    attribute = mesh.attributes.get(name) or mesh.attributes.new(name, 'INT', 'FACE')
    attribute.data.foreach_set("value", np.ascontiguousarray(values, dtype=np.int32))


def set_material_indices(mesh, indices):
    """Assign the material slot index of every polygon from ``indices`` (F,)."""
    mesh.polygons.foreach_set("material_index", _indices(indices, "MeshPolygon", "material_index"))


def _indices(values, struct, attribute):
    """Non-negative ``values`` in the dtype foreach_set copies at once for that property (compat.index_dtype)."""
    return np.ascontiguousarray(values, dtype=compat.index_dtype(struct, attribute))


def _fill_mesh(mesh, vertices, face_sizes, face_indices):
    """Write vertices (M,3) and polygons (flat sizes and indices) into the empty ``mesh``."""
    mesh.vertices.add(len(vertices))
    mesh.loops.add(len(face_indices))
    mesh.polygons.add(len(face_sizes))
    mesh.vertices.foreach_set("co", np.ascontiguousarray(vertices, dtype=np.float32).ravel())
    mesh.loops.foreach_set("vertex_index", _indices(face_indices, "MeshLoop", "vertex_index"))
    sizes = np.asarray(face_sizes, dtype=np.int64)
    mesh.polygons.foreach_set("loop_start", _indices(np.cumsum(sizes) - sizes, "MeshPolygon", "loop_start"))
    try:
        mesh.polygons.foreach_set("loop_total", _indices(sizes, "MeshPolygon", "loop_total"))
    except (AttributeError, TypeError):
        pass  # read-only in newer Blender, where sizes follow from loop_start
    mesh.polygons.foreach_set("use_smooth", np.zeros(len(sizes), dtype=bool))
    mesh.update(calc_edges=True)

