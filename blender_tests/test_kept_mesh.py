"""A rebuild whose PIP keeps its polygons keeps the PIP's mesh (issue #13): the same datablock, its edges, its
materials, the user's keyframes and the user's own attributes, with new positions in both keys and the looks
that changed. A rebuild whose polygons change makes a new mesh. Either way the mesh equals a fresh build.

References: pipcore.interpolate called here on the sources' world vertices read per element (helpers.world_mesh),
and a fresh Create PIP of the same sources, compared element by element through plain bpy access.
"""
import bpy
import numpy as np
import pytest

from helpers import add_primitive, addon_part, compat, world_mesh

#: Keys are float32: a coordinate of size ~3 is stored within 2.4e-7; 1e-5 leaves room for the world transform.
POSITION_ATOL = 1e-5
#: Corner normals of two meshes with the same positions and the same custom normals agree to float32 rounding.
NORMAL_ATOL = 1e-6
USER_ATTRIBUTE = "user_weight"


@pytest.fixture
def api():
    """The add-on's API module."""
    return addon_part("api")


def material(name):
    """A new material ``name``."""
    return bpy.data.materials.new(name)


@pytest.fixture
def made(api, empty_scene):
    """(A, B, PIP) of a flat cube A with two material slots (its faces all in the first) and a smooth UV sphere
    B with another, the PIP carrying a user keyframe at frame 50 and a user point attribute."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    a = add_primitive("cube", "A", location=(-2, 0, 0), rotation=(0.3, 0.2, 0.1), scale=(1.0, 0.7, 1.2))
    b = add_primitive("uvsphere", "B", location=(2, 0.3, 0.5), rotation=(0.0, 0.4, 0.2))
    a.data.materials.append(material("Red"))
    a.data.materials.append(material("Green"))  # on no face of A yet
    b.data.materials.append(material("Blue"))
    for polygon in b.data.polygons:
        polygon.use_smooth = True
    obj = api.create_pip(a, b)
    block = obj.data.shape_keys.key_blocks["PIP"]
    block.value = 0.3
    block.keyframe_insert("value", frame=50)
    mark_user_attribute(obj.data)
    return a, b, obj


def mark_user_attribute(mesh):
    """Give ``mesh`` the user's own point attribute, each vertex its index."""
    attribute = mesh.attributes.new(USER_ATTRIBUTE, 'FLOAT', 'POINT')
    for i, item in enumerate(attribute.data):
        item.value = float(i)


def user_attribute(mesh):
    """The user's attribute values, or None when the mesh has none."""
    attribute = mesh.attributes.get(USER_ATTRIBUTE)
    return None if attribute is None else [item.value for item in attribute.data]


def keyframes(obj):
    """[(frame, value)] of the key value's F-curve."""
    curve = compat().find_fcurve(obj.data.shape_keys.animation_data, 'key_blocks["PIP"].value')
    return [tuple(point.co) for point in curve.keyframe_points]


def state(mesh):
    """Everything a fresh build writes into ``mesh``, read element by element."""
    edges = {tuple(sorted(edge.vertices)): (edge.use_edge_sharp, edge.use_seam) for edge in mesh.edges}
    return {
        "vertices": np.array([tuple(v.co) for v in mesh.vertices]),
        "keys": {block.name: np.array([tuple(p.co) for p in block.data]) for block in mesh.shape_keys.key_blocks},
        "polygons": [tuple(p.vertices) for p in mesh.polygons],
        "smooth": [p.use_smooth for p in mesh.polygons],
        "material_index": [p.material_index for p in mesh.polygons],
        "materials": [m.name if m else None for m in mesh.materials],
        "edges": edges,
        "uv": {layer.name: np.array([tuple(d.uv) for d in layer.data]) for layer in mesh.uv_layers},
        "normals": np.asarray(compat().corner_normals(mesh), dtype=np.float64).reshape(-1, 3),
        "ints": {a.name: [d.value for d in a.data] for a in mesh.attributes if a.name.startswith("pip_")},
    }


def assert_same_mesh(mesh, fresh):
    """``mesh`` has what the fresh build ``fresh`` has (positions to float32, normals to NORMAL_ATOL)."""
    got, want = state(mesh), state(fresh)
    for name in ("polygons", "smooth", "material_index", "materials", "edges", "ints"):
        assert got[name] == want[name], name
    np.testing.assert_allclose(got["vertices"], want["vertices"], atol=POSITION_ATOL)
    assert got["keys"].keys() == want["keys"].keys() and got["uv"].keys() == want["uv"].keys()
    for name in want["keys"]:
        np.testing.assert_allclose(got["keys"][name], want["keys"][name], atol=POSITION_ATOL, err_msg=name)
    for name in want["uv"]:
        np.testing.assert_allclose(got["uv"][name], want["uv"][name], atol=1e-7, err_msg=name)
    np.testing.assert_allclose(got["normals"], want["normals"], atol=NORMAL_ATOL)


def fresh_build(api, a, b):
    """A new PIP of a and b by Create PIP (the reference a rebuild must equal)."""
    return api.create_pip(a, b, hide_sources=False)


def assert_keys_are_the_sum(obj, a, b):
    """Basis and "PIP" hold the ends of pipcore.interpolate of the sources' world vertices, vertex for vertex as
    (t = 0, t = 1) pairs; the mesh's own vertices are Basis."""
    pipcore = addon_part("core.interpolate").native()
    polyhedra = [pipcore.Polyhedron(*world_mesh(source)) for source in (a, b)]
    pip = pipcore.interpolate(*polyhedra)
    want = np.hstack([pip.positions(0.0), pip.positions(1.0)])
    blocks = obj.data.shape_keys.key_blocks
    keys = [np.array([tuple(p.co) for p in block.data]) for block in blocks]
    got = np.hstack(keys)
    assert got.shape == want.shape
    np.testing.assert_allclose(got[np.lexsort(got.T[::-1])], want[np.lexsort(want.T[::-1])], atol=POSITION_ATOL)
    np.testing.assert_array_equal(np.array([tuple(v.co) for v in obj.data.vertices]), keys[0])


def test_a_move_keeps_the_mesh_its_keys_materials_and_attributes(api, made):
    a, b, obj = made
    mesh, name, pointer, keys = obj.data, obj.data.name, obj.data.as_pointer(), keyframes(obj)
    before = state(mesh)["keys"]["Basis"]
    a.location.x += 0.37  # a translation of A moves the PIP's vertices but not its normal fan
    api.rebuild(obj)
    assert obj.data.as_pointer() == pointer and obj.data.name == name and obj.data == mesh
    assert not np.allclose(state(obj.data)["keys"]["Basis"], before)  # A's end did move (a real rebuild)
    assert_keys_are_the_sum(obj, a, b)
    assert keyframes(obj) == keys and len(keys) == 3
    assert [m.name for m in obj.data.materials] == ["Red", "Green", "Blue"]
    assert user_attribute(obj.data) == [float(i) for i in range(len(obj.data.vertices))]
    assert_same_mesh(obj.data, fresh_build(api, a, b).data)


@pytest.mark.parametrize("edit", ["smooth", "flat", "uv", "seam", "material"])
def test_looks_that_change_with_the_same_topology_are_written(api, made, edit):
    """Shading, UVs, seams or material slots of a source change what the PIP's faces and corners carry, not its
    polygons."""
    a, b, obj = made
    pointer = obj.data.as_pointer()
    if edit == "smooth":
        for polygon in a.data.polygons:
            polygon.use_smooth = True
    elif edit == "flat":  # smooth B to flat: custom normals must go, which only a new mesh does (the one case)
        for polygon in b.data.polygons:
            polygon.use_smooth = False
    elif edit == "uv":
        for item in a.data.uv_layers.active.data:
            item.uv = (0.5 * item.uv[0] + 0.25, 0.5 * item.uv[1])
    elif edit == "seam":
        for edge in list(a.data.edges)[:5]:
            edge.use_seam = True
    else:
        for polygon in list(a.data.polygons)[:3]:
            polygon.material_index = 1
    a.data.update()
    api.rebuild(obj)
    assert (obj.data.as_pointer() == pointer) == (edit != "flat")
    assert_same_mesh(obj.data, fresh_build(api, a, b).data)


def test_a_topology_change_makes_a_new_mesh_equal_to_a_fresh_build(api, made):
    a, b, obj = made
    faces, keys = len(obj.data.polygons), keyframes(obj)
    a.modifiers.new("Bevel", 'BEVEL').width = 0.1
    api.rebuild(obj)
    assert len(obj.data.polygons) != faces
    assert user_attribute(obj.data) is None  # a new mesh: the user's attribute went with the old one
    assert keyframes(obj) == keys and [m.name for m in obj.data.materials] == ["Red", "Green", "Blue"]
    assert_keys_are_the_sum(obj, a, b)
    assert_same_mesh(obj.data, fresh_build(api, a, b).data)


def test_unchanged_sources_rebuild_into_the_same_mesh_twice(api, made):
    a, b, obj = made
    pointer, first = obj.data.as_pointer(), state(obj.data)
    for _ in range(2):
        api.rebuild(obj)
    assert obj.data.as_pointer() == pointer
    assert_same_mesh(obj.data, fresh_build(api, a, b).data)
    np.testing.assert_array_equal(state(obj.data)["keys"]["PIP"], first["keys"]["PIP"])


def test_undo_after_a_kept_mesh_rebuild_gives_the_previous_shape(api, made):
    a, _, obj = made
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    name, before = obj.name, state(obj.data)["keys"]
    a.location.x += 0.37
    bpy.ops.ed.undo_push(message="Move A")
    pointer = obj.data.as_pointer()
    assert bpy.ops.pip.rebuild('EXEC_DEFAULT', True) == {'FINISHED'}
    assert obj.data.as_pointer() == pointer
    moved = state(obj.data)["keys"]
    assert not np.allclose(moved["Basis"], before["Basis"])
    bpy.ops.ed.undo()
    restored = state(bpy.data.objects[name].data)["keys"]
    for key in before:
        np.testing.assert_array_equal(restored[key], before[key], err_msg=key)
    bpy.ops.ed.redo()
    again = state(bpy.data.objects[name].data)["keys"]
    np.testing.assert_array_equal(again["Basis"], moved["Basis"])


def test_a_live_drag_step_that_moves_a_source_keeps_the_mesh(api, made):
    a, b, obj = made
    live = addon_part("live")
    live.flush()
    obj.pip.live_update = True
    pointer = obj.data.as_pointer()
    for step in range(3):
        for vertex in a.data.vertices:  # the whole mesh grabbed in Edit Mode: a translation
            vertex.co.y += 0.05
        a.data.update()
        bpy.context.view_layer.update()
        assert live.pending() == {obj.name}
        assert live.flush() == [obj.name], obj.pip.status
        assert obj.data.as_pointer() == pointer, step
    assert user_attribute(obj.data) is not None
    assert_keys_are_the_sum(obj, a, b)


def test_a_sequence_keeps_its_mesh_and_keys(api, empty_scene):
    shapes = [add_primitive("cube", "P0", location=(-4, 0, 0)), add_primitive("cone", "P1", location=(0, 0, 0)),
              add_primitive("icosphere", "P2", location=(4, 0, 0), rotation=(0.2, 0.3, 0.1))]
    obj = api.create_sequence(shapes, frames=[1, 20, 40])
    mark_user_attribute(obj.data)
    pointer = obj.data.as_pointer()
    shapes[1].location.z += 0.5
    api.rebuild(obj)
    assert obj.data.as_pointer() == pointer and user_attribute(obj.data) is not None
    assert api.sequence_frames(obj) == [1, 20, 40]
    assert_same_mesh(obj.data, api.create_sequence(shapes, frames=[1, 20, 40]).data)


def test_a_drag_splits_the_unchanged_source_into_parts_once(api, made, monkeypatch):
    """Inside Live Update the unchanged source's parts (walls, loose parts, bent polygons split) are reused
    with its arrays; once it changes they are made again and the PIP follows it."""
    a, b, obj = made
    live, pipeline = addon_part("live"), addon_part("core.pipeline")
    live.flush()
    obj.pip.live_update = True
    made_parts, real = [], pipeline._planar_parts
    monkeypatch.setattr(pipeline, "_planar_parts", lambda mesh, label, operand: (
        made_parts.append(label), real(mesh, label, operand))[1])
    for source, steps in ((a, 3), (b, 1), (a, 1)):
        for _ in range(steps):
            made_parts.clear()
            for vertex in source.data.vertices:
                vertex.co.y += 0.05
            source.data.update()
            bpy.context.view_layer.update()
            assert live.flush() == [obj.name], obj.pip.status
        assert made_parts == ["A" if source == a else "B"], made_parts  # the other source's were kept
    assert_keys_are_the_sum(obj, a, b)
    made_parts.clear()
    b.location.x += 0.1
    api.rebuild(obj)  # outside Live Update every source is read again, parts made for changed arrays (core.kept)
    assert made_parts == ["B"]
