"""The only module that moves data between Blender meshes and numpy (foreach_get / foreach_set)."""
import json
from contextlib import contextmanager
from dataclasses import dataclass, field
from itertools import chain
from operator import attrgetter

import bpy
import numpy as np

from . import compat
from .core import MeshArrays, exact_solid, kept
from .core.interpolate import native


def with_evaluated_mesh(obj, depsgraph, read):
    """read(mesh, matrix_world (4,4) float64) of obj's evaluated mesh (modifiers, shape keys applied), which is
    freed again afterwards."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        return read(mesh, np.array(evaluated.matrix_world, dtype=np.float64))
    finally:
        evaluated.to_mesh_clear()


def read_world_mesh(obj, depsgraph):
    """The evaluated mesh of ``obj`` (modifiers, shape keys applied) in world coordinates, as MeshArrays."""
    return with_evaluated_mesh(obj, depsgraph, _world_arrays)


def _world_arrays(mesh, matrix, loops=None):
    """MeshArrays of ``mesh`` transformed by the 4×4 ``matrix``; windings flip back when it mirrors. ``loops``:
    its loop_arrays when already read."""
    local = _get(mesh.vertices, "co", np.float32, 3 * len(mesh.vertices)).reshape(-1, 3)
    world = local.astype(np.float64) @ matrix[:3, :3].T + matrix[:3, 3]
    sizes, indices = _polygon_loops(mesh, loops)
    if not (sizes > 3).any():  # a triangle is never bent: no tessellation to split by (core.solids.split_bent)
        triangles = owners = None
    else:
        triangles, owners = _loop_triangles(mesh)
    if np.linalg.det(matrix[:3, :3]) < 0.0:
        indices = _reverse_each(sizes, indices)
        triangles = None if triangles is None else triangles[:, ::-1]
    return MeshArrays(vertices=world, face_sizes=sizes, face_indices=indices,
                      triangles=None if triangles is None else np.ascontiguousarray(triangles),
                      triangle_polygons=owners)


def _loop_triangles(mesh):
    """(triangles (T,3) vertex indices, polygon of each (T,)): the tessellation Blender draws ``mesh`` with,
    grouped by polygon. A bent polygon is split into exactly these, so the PIP starts on the solid Blender shows.
    """
    compat.calc_loop_triangles(mesh)
    count = len(mesh.loop_triangles)
    triangles = _get_indices(mesh.loop_triangles, "MeshLoopTriangle", "vertices", 3 * count).reshape(-1, 3)
    owners = _get_indices(mesh.loop_triangles, "MeshLoopTriangle", "polygon_index", count)
    order = np.argsort(owners, kind="stable")
    return triangles[order], owners[order]


def loop_arrays(mesh):
    """(loop_start, loop_total (P,), vertex_index (L,)) of ``mesh``'s polygons and loops, int32, as Blender
    stores them: what _polygon_loops and looks' source reading both need, read once per source (#13)."""
    count = len(mesh.polygons)
    return (_get_indices(mesh.polygons, "MeshPolygon", "loop_start", count),
            _get_indices(mesh.polygons, "MeshPolygon", "loop_total", count),
            _get_indices(mesh.loops, "MeshLoop", "vertex_index", len(mesh.loops)))


def _polygon_loops(mesh, arrays=None):
    """(face_sizes, face_indices) of ``mesh``, polygons in order, each polygon's loops in order; ``arrays``: its
    loop_arrays when already read."""
    starts, sizes, loop_vertices = loop_arrays(mesh) if arrays is None else arrays
    offsets = np.cumsum(sizes) - sizes
    loops = np.repeat(starts - offsets, sizes) + np.arange(int(sizes.sum()))
    return sizes, loop_vertices[loops]


def polygon_loops(mesh):
    """(face_sizes, face_indices) of ``mesh``: its polygons in order, each polygon's loops in order."""
    return _polygon_loops(mesh)


def _reverse_each(sizes, indices):
    """Reverse the vertex order of every polygon in the concatenated ``indices``."""
    ends = np.cumsum(sizes)
    position = np.repeat(ends - sizes, sizes) + np.repeat(ends - 1, sizes) - np.arange(len(indices))
    return indices[position]


def _get_indices(collection, struct, attribute, count):
    """foreach_get of an index ``attribute`` in the dtype Blender copies at once (compat.index_dtype), as int32."""
    return _get(collection, attribute, compat.index_dtype(struct, attribute), count).astype(np.int32, copy=False)


def _get(collection, attribute, dtype, count):
    """collection.foreach_get(attribute) into a new flat array of ``count`` elements."""
    values = np.empty(count, dtype=dtype)
    collection.foreach_get(attribute, values)
    return values


def read_world_source(obj, depsgraph):
    """(MeshArrays in world coordinates, material_index per polygon) of obj's evaluated mesh."""
    return with_evaluated_mesh(obj, depsgraph, world_source)


def world_source(mesh, matrix, loops=None):
    """read_world_source of the evaluated ``mesh`` (with_evaluated_mesh's reader), for readers that also take
    other data from the same evaluated mesh (looks.read_source_with_looks, which gives its ``loops``,
    loop_arrays)."""
    return _world_arrays(mesh, matrix, loops), material_indices(mesh)


def read_world_source_at(obj, depsgraph, frame):
    """read_world_source of ``obj`` as it is at ``frame`` (None: the current frame); see at_frame."""
    return at_frame(obj, depsgraph, frame, read_world_source)


#: What at_frame read inside keeping_reads: (object pointer, reader) → (proof, value), proof = what says the
#: object is as it was (_proof); forget_changed drops an entry when the depsgraph reports its object changed.
_kept_reads = {}
_keeping = [False]


@contextmanager
def keeping_reads():
    """Within the block, at_frame hands out again what it read of a source that is not animated, as long as
    forget_changed has seen no geometry or transform update of it, its mesh or its shape keys since, and its
    matrix_world, mode and mesh (_proof) and the scene's frame are the same. Live rebuilds use it (issue #13):
    while the user drags a vertex of A in Edit Mode, B is read once. Outside the block nothing is kept or
    reused."""
    previous, _keeping[0] = _keeping[0], True
    try:
        yield
    finally:
        _keeping[0] = previous


def forget_changed(depsgraph):
    """Drop the kept reads of every object the ``depsgraph`` update reports changed (geometry or transform):
    an object, or one whose mesh or shape keys are the changed ID. Called by live's depsgraph handler on every
    update, whoever made it."""
    if not _kept_reads:
        return
    changed = {u.id.original.as_pointer() for u in depsgraph.updates if u.is_updated_geometry or
               u.is_updated_transform}
    for key, (proof, _) in list(_kept_reads.items()):
        if changed.intersection(proof[:3]):
            del _kept_reads[key]


def forget_reads():
    """Drop every kept read (another file was loaded, or an undo step restored the file), and what
    _write_weights remembers of the vertex groups it wrote."""
    _kept_reads.clear()
    _written_weights.clear()


def _proof(obj):
    """(object, mesh, shape keys pointers, mode, matrix_world): what must be unchanged to reuse a read."""
    data = obj.data
    key = getattr(data, "shape_keys", None)
    return (obj.as_pointer(), data.as_pointer() if data else 0, key.as_pointer() if key else 0, obj.mode,
            tuple(value for column in obj.matrix_world for value in column))


def _kept(obj, depsgraph, reader):
    """reader(obj, depsgraph), reused from _kept_reads inside keeping_reads (see there)."""
    if not _keeping[0]:
        return reader(obj, depsgraph)
    scene = depsgraph.scene  # a frame change need not reach the handler: a texture may animate a modifier
    key, proof = (obj.as_pointer(), reader), (*_proof(obj), scene.frame_current, scene.frame_subframe)
    found = _kept_reads.get(key)
    if found is not None and found[0] == proof:
        return found[1]
    value = reader(obj, depsgraph)
    _kept_reads[key] = (proof, value)
    return value


def at_frame(obj, depsgraph, frame, reader):
    """reader(obj, depsgraph) with ``obj`` as it is at ``frame`` (None: the current frame).

    An animated source (keyframes or drivers on it, its parents, its mesh or its shape keys) is read at that
    frame, with the scene's frame put back afterwards, so a PIP built at any frame starts on A as it is at the
    first frame and ends on B as it is at the last; anything else is read as it is now, with no frame change
    (and inside keeping_reads, reused while it has not changed).
    """
    scene = depsgraph.scene
    if not is_animated(obj):
        return _kept(obj, depsgraph, reader)
    if frame is None or int(frame) == scene.frame_current:
        return reader(obj, depsgraph)
    current, subframe = scene.frame_current, scene.frame_subframe
    scene.frame_set(int(frame))
    try:
        return reader(obj, bpy.context.evaluated_depsgraph_get())
    finally:
        scene.frame_set(current, subframe=subframe)


def is_animated(obj):
    """True when obj's shape or place changes with the frame: keyframes or drivers on obj or a parent, on its
    mesh or on its shape keys."""
    def driven(datablock):
        data = getattr(datablock, "animation_data", None)
        return data is not None and (data.action is not None or len(data.drivers) > 0)

    while obj is not None:
        key = getattr(obj.data, "shape_keys", None)
        if driven(obj) or driven(obj.data) or (key is not None and driven(key)):
            return True
        obj = obj.parent
    return False


def replace_family_mesh(obj, family, key_names, materials=()):
    """Give ``obj`` a new mesh holding the core.family.CombinationMesh ``family`` in place of its current one.

    Basis = control 0 and one relative shape key per further control, named ``key_names`` (a plain PIP:
    "PIP", whose value is t; an extended PIP: its weights, driven or baked). Kept from the old mesh: its name,
    the materials (or ``materials`` when given, for a new object), the value of every key that keeps its
    name, and the shape-key action with its slot (the user's keyframes on t, or baked weights); drivers are
    not kept (the caller adds them). The old mesh is removed when nothing else uses it. Returns the new mesh; the
    caller calls mesh.update() once it has written the looks (write_looks does).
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
    # a key made with from_mix=False copies the vertices, which take an array at once, where a key's own points
    # are set one at a time in Blender 3.4 (0.7 against 0.05 ms per 8,000 vertices, #13): each control goes
    # into the vertices, then into its new key, and control 0 back into the vertices (= Basis) at the end
    for name, positions in zip(key_names, family.controls[1:]):
        mesh.vertices.foreach_set("co", np.ascontiguousarray(positions, dtype=np.float32).ravel())
        block = obj.shape_key_add(name=name, from_mix=False)
        value, low, high = kept.get(name, (0.0, 0.0, 1.0))  # t or a weight: [0, 1] unless the user widened it
        block.slider_min, block.slider_max = low, high
        block.value = value
    if len(family.controls) > 1:
        mesh.vertices.foreach_set("co", np.ascontiguousarray(family.controls[0], dtype=np.float32).ravel())
    if binding[0] is not None and mesh.shape_keys is not None:
        compat.assign_action(mesh.shape_keys, *binding)
    if old.users == 0:
        name, key_name = old.name, old_key.name if old_key else None
        bpy.data.meshes.remove(old)
        mesh.name = name
        if key_name and mesh.shape_keys:  # one Key in the Dope Sheet, not Key.001, Key.002... (#14)
            mesh.shape_keys.name = key_name
    return mesh


def keeps_topology(mesh, family, key_names, looks=None):
    """True when ``mesh`` can take the core.family.CombinationMesh ``family`` in place (write_family_positions, then
    write_looks with fresh=False) instead of a new mesh (#13: a drag step that moves vertices but keeps the PIP's
    structure): it is the PIP's own (no other object uses it, not linked, not in Edit Mode), has relative shape keys
    named Basis-then-``key_names``, the family's vertex count and the same polygons (sizes, then vertex indices;
    lengths first), and the looks.PipLooks ``looks`` (when given) fit it: the UV maps and corner attributes
    write_looks wrote last (LOOKS_DIGESTS) are the same names and are there, and it has no custom normals if the
    looks are flat (write_looks writes no normals then, and only a new mesh has none)."""
    key = mesh.shape_keys if mesh is not None else None
    if (key is None or not key.use_relative or mesh.is_editmode or mesh.library is not None
            or mesh.users - int(mesh.use_fake_user) != 1 or [b.name for b in key.key_blocks[1:]] != list(key_names)):
        return False
    sizes = np.asarray(family.face_sizes)
    if (len(mesh.vertices) != family.controls.shape[1] or len(mesh.polygons) != len(sizes)
            or len(mesh.loops) != len(family.face_indices)):
        return False
    if looks is not None and not _looks_fit(mesh, looks):
        return False
    have_sizes, have_indices = _polygon_loops(mesh)
    return np.array_equal(have_sizes, sizes) and np.array_equal(have_indices, family.face_indices)


def _looks_fit(mesh, looks):
    """True when write_looks(mesh, looks, fresh=False) can write ``looks`` (see keeps_topology)."""
    stored = _stored_digests(mesh)
    if not stored or (looks.flat and mesh.has_custom_normals):
        return False
    uv = {name[3:] for name in stored if name.startswith("uv:")}
    attributes = {name[10:] for name in stored if name.startswith("attribute:")}
    if uv != set(looks.uv) or attributes != set(looks.attributes):
        return False
    found = mesh.attributes
    return all(name in mesh.uv_layers for name in uv) and all(
        found.get(name) is not None and found[name].domain == 'CORNER' and found[name].data_type == kind
        for name, (kind, _) in looks.attributes.items())


def write_family_positions(mesh, family):
    """Write the controls of ``family`` into the kept ``mesh`` (keeps_topology): control 0 into its vertices
    and Basis, control k into its key k. Everything else on the mesh (edges, materials, attributes, key values,
    keyframes) stays as it is. The caller calls mesh.update() (write_looks does)."""
    blocks = mesh.shape_keys.key_blocks
    basis = np.ascontiguousarray(family.controls[0], dtype=np.float32).ravel()
    mesh.vertices.foreach_set("co", basis)
    blocks[0].data.foreach_set("co", basis)
    for block, positions in zip(blocks[1:], family.controls[1:]):
        block.data.foreach_set("co", np.ascontiguousarray(positions, dtype=np.float32).ravel())


def set_face_ints(mesh, name, values):
    """Write the integer face attribute ``name`` (created if missing) from ``values`` (F,)."""
    attribute = mesh.attributes.get(name) or mesh.attributes.new(name, 'INT', 'FACE')
    attribute.data.foreach_set("value", np.ascontiguousarray(values, dtype=np.int32))


def material_indices(mesh):
    """(F,) the material slot index of every polygon."""
    return _get_indices(mesh.polygons, "MeshPolygon", "material_index", len(mesh.polygons))


#: Hidden custom property of a PIP's mesh: the digest of the material indices set_material_indices wrote.
MATERIALS_DIGEST = "_pip_materials"


def set_material_indices(mesh, indices, kept=False):
    """Assign the material slot index of every polygon from ``indices`` (F,); on a ``kept`` mesh
    (keeps_topology) only when they differ from those written last, else (a new mesh, all in slot 0) only when
    some is not 0 (Blender 3.4 writes them one polygon at a time: 3.4 ms per 50,000)."""
    indices = np.asarray(indices, dtype=np.int32)
    digest = _digest(indices)
    if kept and mesh.get(MATERIALS_DIGEST) == digest:
        return
    if kept or indices.any():  # a new mesh's polygons are all in slot 0
        mesh.polygons.foreach_set("material_index", _indices(indices, "MeshPolygon", "material_index"))
    mesh[MATERIALS_DIGEST] = digest


def _indices(values, struct, attribute):
    """Non-negative ``values`` in the dtype foreach_set copies at once for that property (compat.index_dtype)."""
    return np.ascontiguousarray(values, dtype=compat.index_dtype(struct, attribute))


#: Hidden custom property of a PIP's mesh (a leading "_" keeps it out of the panel): JSON, each look that
#: write_looks wrote (smooth, sharp, seam, "uv:NAME", "attribute:NAME", normals) → a digest of its values, so a
#: rebuild that keeps the topology rewrites only what changed (#13). Undo and saving keep it with the data.
LOOKS_DIGESTS = "_pip_looks"


def write_looks(mesh, looks, middle, fresh=True):
    """Write the looks.PipLooks ``looks`` into the PIP's ``mesh``: face smooth flags, sharp edges and seams, UV
    maps, corner attributes, and the custom split normals. ``fresh``: a new mesh (mesh_io.new_mesh,
    replace_family_mesh), whose flags are all off; else the mesh a rebuild kept (keeps_topology: the same
    polygons, UV maps and attributes), where only the looks whose values differ from those written last
    (LOOKS_DIGESTS) are written again.

    Blender stores custom normals relative to each smooth fan's own normal, computed from the vertex positions
    when they are set; they are set with the vertices at ``middle`` (M,3), the family's middle, where no face
    is degenerate, and the Basis positions put back. A PIP's faces keep their normals and corner angles for
    every t, so the normals stay the ones given at every frame; with other positions at the middle (a source
    moved) they must be set again even when the normals are the same, so their digest covers ``middle``.
    """
    stored = {} if fresh else _stored_digests(mesh)
    digests = {}

    def changed(name, *arrays):
        digests[name] = _digest(*arrays)
        return digests[name] != stored.get(name)

    # a new mesh's faces are flat and its edges unflagged (_fill_mesh), and 3.4 sets these one element at a time
    if changed("smooth", looks.smooth) and (not fresh or looks.smooth.any()):
        mesh.polygons.foreach_set("use_smooth", np.ascontiguousarray(looks.smooth, dtype=bool))
    _set_edge_flags(mesh, {name: pairs for name, pairs in (("use_edge_sharp", looks.sharp), ("use_seam", looks.seam))
                           if changed(name, pairs) and (not fresh or len(pairs))})
    for name, values in looks.uv.items():
        # do_init=False: no default UVs computed per polygon first (0.7 ms per 22,712 corners), all are written
        layer = mesh.uv_layers.new(name=name, do_init=False) if fresh else mesh.uv_layers[name]
        if changed(f"uv:{name}", values):
            layer.data.foreach_set("uv", np.ascontiguousarray(values, dtype=np.float32).ravel())
        layer.active_render = layer.active = name == looks.active_uv or len(mesh.uv_layers) == 1
    for name, (kind, values) in looks.attributes.items():
        attribute = mesh.attributes.new(name, kind, 'CORNER') if fresh else mesh.attributes[name]
        key = "color" if kind.endswith("COLOR") else "vector" if values.shape[1] > 1 else "value"
        if changed(f"attribute:{name}", np.array([kind]), values):
            attribute.data.foreach_set(key, np.ascontiguousarray(values).ravel())
    _set_colour_names(mesh.color_attributes, *looks.colours)
    # corners that all shade with their faces' normals need no custom normals (they cost); keeps_topology
    # leaves a mesh that has them for a new one when the looks turn flat
    if changed("normals", *(() if looks.flat else (looks.normals, middle))) and not looks.flat:
        basis = _get(mesh.vertices, "co", np.float32, 3 * len(mesh.vertices))
        mesh.vertices.foreach_set("co", np.ascontiguousarray(middle, dtype=np.float32).ravel())
        mesh.update()  # foreach_set does not mark the normals stale: the fans must be those at the middle
        compat.set_custom_normals(mesh, looks.normals)
        mesh.vertices.foreach_set("co", basis)
    mesh[LOOKS_DIGESTS] = json.dumps(digests)
    mesh.update()


#: Hidden custom property of a PIP's mesh (where Blender 3.0+ keeps vertex group names): JSON, each vertex group
#: write_vertex_groups wrote from the sources → a digest of its weights. A group not named there is the user's.
VERTEX_GROUPS = "_pip_vertex_groups"


def read_vertex_weights(mesh, count):
    """(count, V) float32: each vertex's weight in each of the first ``count`` vertex groups of ``mesh``, 0 where
    it is not a member. Blender has no foreach_get for deform weights: one pass over the vertices' group
    elements (about 0.5 µs per element in 3.4), and nothing at all when ``count`` is 0."""
    vertices = mesh.vertices
    weights = np.zeros((count, len(vertices)), dtype=np.float32)
    if not count or not len(vertices):
        return weights
    per_vertex = [vertex.groups for vertex in vertices]
    sizes = np.fromiter(map(len, per_vertex), dtype=np.int64, count=len(per_vertex))
    total = int(sizes.sum())
    if total:
        elements = list(chain.from_iterable(per_vertex))
        group = np.fromiter(map(attrgetter("group"), elements), dtype=np.int64, count=total)
        weight = np.fromiter(map(attrgetter("weight"), elements), dtype=np.float32, count=total)
        vertex = np.repeat(np.arange(len(vertices)), sizes)
        inside = group < count
        weights[group[inside], vertex[inside]] = weight[inside]
    return weights


@dataclass
class VertexGroups:
    """What a PIP object's vertex groups were before a rebuild (vertex_group_state): names in order, those the
    add-on wrote (name → digest, VERTEX_GROUPS), each group's weights (V,) when read (else None) and lock flag,
    the active group's name and the vertex count."""
    names: list = field(default_factory=list)
    ours: dict = field(default_factory=dict)
    weights: dict = field(default_factory=dict)
    locked: dict = field(default_factory=dict)
    active: str = ""
    count: int = 0


def vertex_group_state(obj, read_weights, users_only=True):
    """VertexGroups of ``obj`` as it is; the weights are read when ``read_weights`` (obj is about to get a new
    mesh, which takes the groups' names with it), of the user's groups only when ``users_only`` (the add-on's
    are written again from the sources: reading them would cost as much as writing them)."""
    groups, mesh = obj.vertex_groups, obj.data
    if not len(groups) and VERTEX_GROUPS not in mesh:
        return VertexGroups(count=len(mesh.vertices))
    try:
        ours = json.loads(mesh.get(VERTEX_GROUPS, "{}"))
    except (TypeError, ValueError):
        ours = {}
    names = [group.name for group in groups]
    ours = {name: digest for name, digest in ours.items() if name in names}
    wanted = [name not in ours or not users_only for name in names]
    weights = [None] * len(names)
    if read_weights and any(wanted):
        weights = [w if keep else None for w, keep in zip(read_vertex_weights(mesh, len(names)), wanted)]
    return VertexGroups(names=names, ours=ours,
                        weights=dict(zip(names, weights)), locked={g.name: g.lock_weight for g in groups},
                        active=groups.active.name if groups.active else "", count=len(mesh.vertices))


def write_vertex_groups(obj, groups, state, fresh, active=""):
    """Give the PIP ``obj`` the sources' vertex groups ``groups`` (name → (M,) weights, 0 = not a member, in
    order; None: not known, every group stays as it was) after a rebuild, ``state`` (vertex_group_state) being
    what it had before. A group the add-on did not write (not in state.ours) is the user's and is never removed
    or written: on a ``fresh`` mesh it comes back with its weights when the vertex count is the same, empty
    otherwise; a source group of the same name is then left out. On a kept mesh (keeps_topology) only groups
    whose weights changed are written again, a group no source has any more is removed, a new one is added
    last; on a fresh one the groups come back in their old order, new names after them. The active group stays
    the one it was when it is there, else ``active`` (the first source's), else the first."""
    vertex_groups, mesh = obj.vertex_groups, obj.data
    if not groups and not state.names:
        return  # nothing to write, nothing to keep: no cost for PIPs without groups
    ours = {}
    sourced = {} if groups is None else {name: w for name, w in groups.items() if name not in state.weights
                                        or name in state.ours}
    if fresh:
        for name in [n for n in state.names if n in sourced or n not in state.ours or groups is None] + [
                n for n in sourced if n not in state.names]:
            group = vertex_groups.new(name=name)
            group.lock_weight = state.locked.get(name, False)
            if name in sourced:
                ours[name] = _write_weights(group, sourced[name], None, mesh)
            else:
                if state.weights.get(name) is not None and state.count == len(mesh.vertices):
                    _write_weights(group, state.weights[name], None)
                if name in state.ours:  # sources not known: still the add-on's ("": its weights not known)
                    ours[name] = state.ours[name] if state.count == len(mesh.vertices) else ""
    else:
        for name in state.ours:
            if groups is not None and name not in sourced and name in vertex_groups:
                vertex_groups.remove(vertex_groups[name])
            elif groups is None:
                ours[name] = state.ours[name]
        for name, weights in sourced.items():
            group = vertex_groups.get(name) or vertex_groups.new(name=name)
            written = state.ours.get(name, "") if name in state.names else None
            ours[name] = _write_weights(group, weights, written, mesh)
    if ours or VERTEX_GROUPS in mesh:
        mesh[VERTEX_GROUPS] = json.dumps(ours)
    names = [group.name for group in vertex_groups]
    for wanted in (state.active, active):
        if wanted in names:
            vertex_groups.active_index = names.index(wanted)
            break


#: (mesh pointer, group name) → (digest, weights (V,) float32) of what _write_weights wrote last into that group,
#: so a rebuild after a few weights changed (a weight-paint stroke on a source) writes only those (#13's
#: figures: cpp/bench/bench_addon_vs_core.py --groups). Used only while the mesh's stored digest is the same.
_written_weights = {}


def _write_weights(group, weights, written, mesh=None):
    """Make ``group`` hold the vertices of ``weights`` (V,) > 0 at those weights, unless ``written`` (the digest
    of what it holds; "": unknown; None: it is new and empty) says it does already; returns the digest. When
    _written_weights has what ``mesh``'s group holds, only the vertices whose weight changed are written."""
    weights = np.asarray(weights, dtype=np.float32)
    digest = _digest(weights)
    key = (mesh.as_pointer(), group.name) if mesh is not None else None
    if digest == written:
        return digest
    before = _written_weights.get(key, (None, None))
    if written and before[0] == written and len(before[1]) == len(weights):
        gone = np.flatnonzero((before[1] > 0.0) & (weights <= 0.0))
        if len(gone):
            group.remove(gone.tolist())
        _add_weights(group, np.where(weights != before[1], weights, 0.0))
    else:
        if written is not None:
            group.remove(list(range(len(weights))))
        _add_weights(group, weights)
    if key is not None:
        _written_weights[key] = (digest, weights)
    return digest


def _add_weights(group, weights):
    """Set the weight of each vertex of ``weights`` (V,) > 0 in ``group`` (others untouched). Blender adds one
    weight to a list of vertices per call: one call per distinct weight (a ramp over n rings: n calls, about
    1 µs each)."""
    members = np.flatnonzero(weights > 0.0)
    if not len(members):
        return
    values, inverse = np.unique(weights[members], return_inverse=True)
    order = np.argsort(inverse, kind="stable")
    bounds = np.searchsorted(inverse[order], np.arange(len(values) + 1)).tolist()
    vertices = members[order].tolist()
    for k, value in enumerate(values.tolist()):
        group.add(vertices[bounds[k]:bounds[k + 1]], value, 'REPLACE')


def write_mesh_vertex_groups(mesh, groups, active=""):
    """Give the new ``mesh`` (an exact solid) the vertex groups ``groups`` (name → (V,) weights, 0 = not a
    member), ``active`` the active one. Blender 3.0+ keeps the names on the mesh but adds groups through an
    object: a temporary one holds it meanwhile."""
    if not groups:
        return
    holder = bpy.data.objects.new("_pip_vertex_groups", mesh)
    try:
        write_vertex_groups(holder, groups, VertexGroups(count=len(mesh.vertices)), fresh=True, active=active)
        if VERTEX_GROUPS in mesh:
            del mesh[VERTEX_GROUPS]  # the solid's groups are the PIP's, not a rebuild's
    finally:
        bpy.data.objects.remove(holder)


def _digest(*arrays):
    """A short hex digest of the arrays' dtypes, shapes and values (core.kept.digest's)."""
    return kept.digest(*arrays).hex()


def _stored_digests(mesh):
    """The LOOKS_DIGESTS of ``mesh`` as a dict ({} when it has none)."""
    try:
        return json.loads(mesh.get(LOOKS_DIGESTS, "{}"))
    except (TypeError, ValueError):
        return {}


def _set_colour_names(colours, active, render):
    """Make the colour attributes named ``active`` and ``render`` the active and the rendered ones (if there)."""
    names = [attribute.name for attribute in colours]
    if active in names:
        colours.active_color = colours[active]
    if render in names:
        colours.render_color_index = names.index(render)


def _set_edge_flags(mesh, flags):
    """Set each edge flag of ``flags`` (name → (S,2) vertex pairs) on ``mesh``'s edges between those vertices
    and clear it on the others. The caller leaves out a flag that needs no writing (Blender 3.4 sets edge
    flags one edge at a time: 25 ms per 100,000 edges)."""
    if not flags:
        return
    ends = _get_indices(mesh.edges, "MeshEdge", "vertices", 2 * len(mesh.edges)).reshape(-1, 2).astype(np.int64)
    count = np.int64(len(mesh.vertices))
    low, high = ends[:, 0], ends[:, 1]
    keys = np.minimum(low, high) * count + np.maximum(low, high)
    # the edges _fill_mesh writes are in increasing key order (_mesh_edges): then no sort is needed
    order = None if (low < high).all() and (keys[1:] > keys[:-1]).all() else np.argsort(keys)
    ordered = keys if order is None else keys[order]
    for name, pairs in flags.items():
        values = np.zeros(len(keys), dtype=bool)
        if len(pairs) and len(keys):
            pairs = np.asarray(pairs, dtype=np.int64)
            wanted = np.minimum(pairs[:, 0], pairs[:, 1]) * count + np.maximum(pairs[:, 0], pairs[:, 1])
            found = np.minimum(np.searchsorted(ordered, wanted), len(keys) - 1)
            found = found if order is None else order[found]
            values[found[keys[found] == wanted]] = True
        attribute = compat.sharp_edge_attribute(mesh) if name == "use_edge_sharp" else None
        if attribute is None:
            mesh.edges.foreach_set(name, values)
        else:  # 4.0+: the flags' own attribute takes the array at once
            layer = mesh.attributes.get(attribute) or mesh.attributes.new(attribute, 'BOOLEAN', 'EDGE')
            layer.data.foreach_set("value", values)


def _mesh_edges(face_sizes, face_indices, count):
    """(edges (E,2), loop_edges (L,)): the edges of the polygons (flat sizes and indices over ``count`` vertices),
    each as (lower, higher) vertex in increasing order of lower·count + higher, and the edge from each corner to
    its polygon's next one: the edges Blender's update(calc_edges=True) makes, in an order that lets
    _set_edge_flags find them by their vertices without sorting (#13). None when some corner has its next one's
    vertex (Blender's own edges are made then). pipcore.mesh_edges, one counting sort in C++: 0.1 against
    1.4-2.3 ms in numpy (_unique_pairs) at 22,712 corners."""
    return native().mesh_edges(face_sizes, face_indices, count)


def _unique_pairs(low, high, count):
    """np.unique(low·count + high, return_inverse=True) of vertex pairs below ``count`` (what _mesh_edges did in
    numpy before pipcore.mesh_edges; kept for blender_tests/test_new_mesh.py, which checks it). Up to 65,536 vertices
    the pairs are ordered by two stable sorts of uint16 (numpy's radix sort, linear) instead of one comparison
    sort: 0.34 against 1.16 ms at 22,712 corners (#13)."""
    keys = low * count + high
    if count > 1 << 16 or not len(keys):
        return np.unique(keys, return_inverse=True)
    order = np.argsort(high.astype(np.uint16), kind="stable")
    order = order[np.argsort(low.astype(np.uint16)[order], kind="stable")]
    ordered = keys[order]
    first = np.empty(len(ordered), dtype=bool)
    first[0] = True
    np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
    inverse = np.empty(len(ordered), dtype=np.int64)
    inverse[order] = np.cumsum(first) - 1
    return ordered[first], inverse


def _fill_mesh(mesh, vertices, face_sizes, face_indices):
    """Write vertices (M,3) and polygons (flat sizes and indices) into the empty ``mesh``; the caller calls
    mesh.update() after what it adds (Blender's own edges, made when some corner has its next one's vertex, are
    made here)."""
    edges = _mesh_edges(face_sizes, face_indices, len(vertices))
    mesh.vertices.add(len(vertices))
    if edges is not None:
        mesh.edges.add(len(edges[0]))
    mesh.loops.add(len(face_indices))
    mesh.polygons.add(len(face_sizes))
    mesh.vertices.foreach_set("co", np.ascontiguousarray(vertices, dtype=np.float32).ravel())
    mesh.loops.foreach_set("vertex_index", _indices(face_indices, "MeshLoop", "vertex_index"))
    if edges is not None:  # cheaper than calc_edges, and in an order _set_edge_flags need not sort
        mesh.edges.foreach_set("vertices", _indices(edges[0].ravel(), "MeshEdge", "vertices"))
        mesh.loops.foreach_set("edge_index", _indices(edges[1], "MeshLoop", "edge_index"))
    sizes = np.asarray(face_sizes, dtype=np.int64)
    mesh.polygons.foreach_set("loop_start", _indices(np.cumsum(sizes) - sizes, "MeshPolygon", "loop_start"))
    try:
        mesh.polygons.foreach_set("loop_total", _indices(sizes, "MeshPolygon", "loop_total"))
    except (AttributeError, TypeError):
        pass  # read-only in newer Blender, where sizes follow from loop_start
    if len(sizes) and mesh.polygons[0].use_smooth:  # new polygons are flat in 3.4 (one at a time to set), smooth
        mesh.polygons.foreach_set("use_smooth", np.zeros(len(sizes), dtype=bool))  # in 4.1+ (no sharp_face)
    if edges is None:
        mesh.update(calc_edges=True)
    # else no update here: the caller's comes after the looks, as a UV map added after an update costs 3× (#13)


def read_family(mesh):
    """The family a PIP's ``mesh`` holds (core.exact_solid.FamilyArrays): the Basis and each relative key in order
    as controls, its polygons in order, the pip_dim_i face attributes and pip_pair (0 when missing). None when a
    pip_dim_i attribute is missing (a mesh from before they were written)."""
    blocks = mesh.shape_keys.key_blocks if mesh.shape_keys else []
    count = len(mesh.vertices)
    dims = [mesh.attributes.get(f"pip_dim_{i}") for i in range(len(blocks))]
    if not blocks or None in dims:
        return None
    controls = np.stack([_get(block.data, "co", np.float32, 3 * count).reshape(-1, 3) for block in blocks])
    sizes, indices = _polygon_loops(mesh)
    faces = len(mesh.polygons)
    pairs = mesh.attributes.get("pip_pair")
    return exact_solid.FamilyArrays(
        controls=controls.astype(np.float64), face_sizes=sizes, face_indices=indices,
        face_dims=np.stack([_get(d.data, "value", np.int32, faces) for d in dims], axis=1),
        face_pairs=_get(pairs.data, "value", np.int32, faces) if pairs else np.zeros(faces, dtype=np.int32))


def key_weights(mesh):
    """(k,) the weight of each control at the current key values: Blender's relative keys give Basis +
    Σ vₖ·(keyₖ − Basis), that is Σ wᵢ·controlᵢ with wₖ = vₖ (0 when muted) and the Basis weight 1 − Σ vₖ."""
    return key_block_weights(mesh.shape_keys)


def key_block_weights(key):
    """key_weights of the shape keys ``key`` (a Key datablock: a mesh's own, or one evaluated in a depsgraph)."""
    values = np.array([0.0 if block.mute else block.value for block in key.key_blocks[1:]])
    return np.concatenate([[max(0.0, 1.0 - values.sum())], values])


def flat_loops(mesh):
    """(L,) the loop index of each corner of mesh's polygons in order (the flat order of _polygon_loops)."""
    count = len(mesh.polygons)
    starts = _get_indices(mesh.polygons, "MeshPolygon", "loop_start", count)
    sizes = _get_indices(mesh.polygons, "MeshPolygon", "loop_total", count)
    offsets = np.cumsum(sizes) - sizes
    return np.repeat(starts - offsets, sizes) + np.arange(int(sizes.sum()))


def new_mesh(name, vertices, face_sizes, face_indices, materials=(), material_indices=None):
    """A new mesh of vertices (V,3) and polygons (flat sizes and indices), with ``materials`` in its slots and
    each polygon's slot from ``material_indices`` (F,)."""
    mesh = bpy.data.meshes.new(name)
    _fill_mesh(mesh, vertices, face_sizes, face_indices)
    for material in materials:
        mesh.materials.append(material)
    if material_indices is not None:
        set_material_indices(mesh, material_indices)
    mesh.update()
    return mesh


def read_at_positions(mesh, positions, read):
    """read(mesh) with mesh's vertices at ``positions`` (V,3) for the time of the call (normals follow the
    vertices: a PIP's corner normals are read at the family's middle, where no face has collapsed)."""
    basis = _get(mesh.vertices, "co", np.float32, 3 * len(mesh.vertices))
    mesh.vertices.foreach_set("co", np.ascontiguousarray(positions, dtype=np.float32).ravel())
    mesh.update()
    try:
        return read(mesh)
    finally:
        mesh.vertices.foreach_set("co", basis)
        mesh.update()
