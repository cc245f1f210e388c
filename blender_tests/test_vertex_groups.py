"""Vertex groups follow their sources (issue #12): every source's groups on the PIP by name, weights from the
first control that has the group (python/pip_addon/looks.py), kept through rebuilds, on the exact solid too.

References are the sources' own: their vertices' world positions and weights, read element by element here, and
matched to the PIP's vertices by position at the key values where the PIP is that source (t = 0: A, t = 1: B,
a key's own positions for a middle control), or, for the exact solid at t = 0.5, by brute force over all pairs
(a, b) of source vertices with (a + b) / 2 at the solid's vertex. Never through the add-on's own matching.
"""
import bpy
import numpy as np
import pytest
from mathutils import Vector
from scipy.spatial import cKDTree

from helpers import add_primitive, addon_part, world_mesh

#: A PIP vertex lies on its source's vertex up to float32 storage of positions near 3 (2.4e-7 steps) after
#: world transforms and key mixing: 1e-4 is far below the sources' vertex spacing (0.2 and more).
SAME_POINT = 1e-4
#: Weights are float32 copies of the sources' (the solid's: a mean of equal values), exact up to rounding.
WEIGHT_ATOL = 1e-6

PLACE_A = {"location": (-1.5, 0.3, 0.0), "rotation": (0.3, 0.2, 0.1)}
PLACE_B = {"location": (1.5, 0.0, 0.5), "rotation": (0.1, 0.5, 0.4), "scale": (0.7, 0.7, 0.7)}


@pytest.fixture
def api():
    return addon_part("api")


def add_group(obj, name, weight_of):
    """A vertex group ``name`` on obj: each vertex whose local position gives weight_of(co) > 0 at that weight."""
    group = obj.vertex_groups.new(name=name)
    for vertex in obj.data.vertices:
        weight = weight_of(vertex.co)
        if weight > 0.0:
            group.add([vertex.index], weight, 'REPLACE')
    return group


def weights_of(obj):
    """name → (V,) weight of each vertex of obj's own mesh (0 when not a member), element by element."""
    names = [group.name for group in obj.vertex_groups]
    found = {name: np.zeros(len(obj.data.vertices)) for name in names}
    for vertex in obj.data.vertices:
        for element in vertex.groups:
            found[names[element.group]][vertex.index] = element.weight
    return found


def members_of(obj):
    """name → set of vertex indices that are members of the group (whatever their weight)."""
    names = [group.name for group in obj.vertex_groups]
    found = {name: set() for name in names}
    for vertex in obj.data.vertices:
        for element in vertex.groups:
            found[names[element.group]].add(vertex.index)
    return found


def snapshot(obj):
    """(world vertex positions, weights_of) of a source, read before the PIP hides it."""
    return world_mesh(obj)[0], weights_of(obj)


def weighted_cube():
    """A: a cube with "top" (local z > 0, weight 1) and "grad" (only x > 0, a ramp in y and z)."""
    a = add_primitive("cube", "A", **PLACE_A)
    add_group(a, "top", lambda co: 1.0 if co.z > 0 else 0.0)
    add_group(a, "grad", lambda co: 0.2 + 0.15 * (co.y + 1) + 0.2 * (co.z + 1) if co.x > 0 else 0.0)
    return a


def weighted_sphere():
    """B: a UV sphere with "grad" (a z ramp above z = -0.5) and "left" (x < 0, a ramp in x)."""
    b = add_primitive("uvsphere", "B", **PLACE_B)
    add_group(b, "grad", lambda co: (co.z + 1) / 2 if co.z > -0.5 else 0.0)
    add_group(b, "left", lambda co: 0.3 - 0.5 * co.x if co.x < -1e-6 else 0.0)
    return b


def pip_positions(scene, pip, frame):
    """World positions of the PIP's vertices at ``frame``."""
    scene.frame_set(frame)
    return world_mesh(pip)[0]


def source_vertex(source_positions, points):
    """(P,) the source vertex at each of ``points``, asserting every point is one."""
    distances, found = cKDTree(source_positions).query(points)
    assert distances.max() < SAME_POINT, distances.max()
    return found


def assert_group_follows(pip, name, expected):
    """The PIP's group ``name`` holds exactly the vertices of ``expected`` (M,) > 0 at those weights."""
    got, members = weights_of(pip)[name], members_of(pip)[name]
    assert members == set(np.flatnonzero(expected > 0).tolist()), name  # no 0-weight members, none missing
    np.testing.assert_allclose(got, expected, atol=WEIGHT_ATOL, err_msg=name)


@pytest.fixture
def weighted_pip(api, empty_scene):
    """(A, B, A snapshot, B snapshot, the PIP of the weighted cube into the weighted sphere), frames 1..101."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    a, b = weighted_cube(), weighted_sphere()
    sources = snapshot(a), snapshot(b)
    return (a, b, *sources, api.create_pip(a, b, frame_start=1, frame_end=101))


def test_an_aligned_pip_s_groups_follow_both_ends(api, empty_scene):
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    a, b = weighted_cube(), weighted_sphere()
    (a_positions, a_weights), (b_positions, b_weights) = snapshot(a), snapshot(b)
    pip = api.create_pip(a, b, alignment="PRINCIPAL", motion="RIGID", frame_start=1, frame_end=101)
    at_a = source_vertex(a_positions, pip_positions(empty_scene, pip, 1))  # B was moved onto A for the sum
    at_b = source_vertex(b_positions, pip_positions(empty_scene, pip, 101))  # and the object moves it back
    assert_group_follows(pip, "top", a_weights["top"][at_a])
    assert_group_follows(pip, "left", b_weights["left"][at_b])


def test_groups_of_both_sources_in_order(weighted_pip):
    *_, pip = weighted_pip
    assert [group.name for group in pip.vertex_groups] == ["top", "grad", "left"]  # A's, then B's new ones
    assert pip.vertex_groups.active.name == "grad"  # A's active group (the last one added to it)


def test_weights_are_the_first_source_s_that_has_the_group(weighted_pip, empty_scene):
    a, b, (a_positions, a_weights), (b_positions, b_weights), pip = weighted_pip
    at_a = source_vertex(a_positions, pip_positions(empty_scene, pip, 1))  # t = 0: every PIP vertex on A
    at_b = source_vertex(b_positions, pip_positions(empty_scene, pip, 101))  # t = 1: on B
    assert_group_follows(pip, "top", a_weights["top"][at_a])  # A's only
    assert_group_follows(pip, "left", b_weights["left"][at_b])  # B's only: right at t = 1
    assert_group_follows(pip, "grad", a_weights["grad"][at_a])  # both: A's, members where A's are, B's ignored
    assert (b_weights["grad"][at_b] > 0).sum() > (a_weights["grad"][at_a] > 0).sum()  # B's would differ


def test_a_mask_modifier_on_a_group_keeps_its_vertices(weighted_pip, empty_scene):
    a, b, (a_positions, a_weights), _, pip = weighted_pip
    at_a = source_vertex(a_positions, pip_positions(empty_scene, pip, 1))
    mask = pip.modifiers.new("Mask", 'MASK')
    mask.vertex_group = "top"
    empty_scene.frame_set(1)
    kept = len(world_mesh(pip)[0])
    assert kept == int((a_weights["top"][at_a] > 0).sum()) and 0 < kept < len(pip.data.vertices)


def test_rebuild_follows_a_weight_edit_and_keeps_the_user_s_group(api, weighted_pip, empty_scene):
    a, b, (a_positions, _), (b_positions, b_weights), pip = weighted_pip
    mine = pip.vertex_groups.new(name="mine")
    mine.add([0, 3, 5], 0.7, 'REPLACE')
    top = next(v.index for v in a.data.vertices if v.co.z > 0)
    a.vertex_groups["top"].add([top], 0.25, 'REPLACE')
    api.rebuild(pip)
    names = [group.name for group in pip.vertex_groups]
    assert sorted(names) == ["grad", "left", "mine", "top"]  # nothing twice, the user's kept
    at_a = source_vertex(a_positions, pip_positions(empty_scene, pip, 1))
    assert_group_follows(pip, "top", weights_of(a)["top"][at_a])
    assert np.isclose(weights_of(pip)["top"][at_a == top], 0.25).all() and (at_a == top).any()
    assert members_of(pip)["mine"] == {0, 3, 5} and np.allclose(weights_of(pip)["mine"][[0, 3, 5]], 0.7)
    mesh = pip.data
    a.vertex_groups["top"].remove([top])  # out of the group: its PIP vertices leave it
    other = next(v.index for v in a.data.vertices if v.co.z > 0 and v.index != top)
    a.vertex_groups["top"].add([other], 0.6, 'REPLACE')
    a.vertex_groups["grad"].add([top], 0.9, 'REPLACE')  # into A's "grad"
    api.rebuild(pip)
    assert pip.data == mesh  # a kept mesh: only the changed weights written
    assert_group_follows(pip, "top", weights_of(a)["top"][at_a])
    assert_group_follows(pip, "grad", weights_of(a)["grad"][at_a])
    assert [group.name for group in pip.vertex_groups] == names


def test_live_update_follows_a_weight_edit(weighted_pip, empty_scene):
    a, b, (a_positions, _), _, pip = weighted_pip
    live = addon_part("live")
    bpy.context.view_layer.update()
    live.flush()
    corner = next(v.index for v in a.data.vertices if v.co.z > 0)
    a.vertex_groups["top"].add([corner], 0.125, 'REPLACE')
    a.data.update()  # what Weight Paint's stroke does: the mesh's geometry changes
    bpy.context.view_layer.update()
    assert live.pending() == {pip.name}
    assert live.flush() == [pip.name], pip.pip.status
    at_a = source_vertex(a_positions, pip_positions(empty_scene, pip, 1))
    assert np.isclose(weights_of(pip)["top"][at_a == corner], 0.125).all()
    assert_group_follows(pip, "top", weights_of(a)["top"][at_a])


def test_new_mesh_keeps_the_user_s_group_and_drops_a_gone_source_group(api, weighted_pip, empty_scene):
    a, b, (a_positions, a_weights), _, pip = weighted_pip
    mine = pip.vertex_groups.new(name="mine")
    mine.add([1, 2], 0.5, 'REPLACE')
    count = len(pip.data.vertices)
    a.data.uv_layers.new(name="extra")  # new looks: the PIP gets a new mesh of the same vertices
    mesh = pip.data
    api.rebuild(pip)
    assert pip.data != mesh and len(pip.data.vertices) == count
    assert [group.name for group in pip.vertex_groups] == ["top", "grad", "left", "mine"]
    assert members_of(pip)["mine"] == {1, 2} and np.allclose(weights_of(pip)["mine"][[1, 2]], 0.5)
    at_a = source_vertex(a_positions, pip_positions(empty_scene, pip, 1))
    assert_group_follows(pip, "grad", a_weights["grad"][at_a])
    other = add_primitive("icosphere", "other")
    b.data = other.data  # another mesh without groups (Blender keeps their names on the mesh): "left" goes
    bpy.data.objects.remove(other)
    api.rebuild(pip)
    assert len(pip.data.vertices) != count
    assert [group.name for group in pip.vertex_groups] == ["top", "grad", "mine"]
    assert members_of(pip)["mine"] == set()  # kept, empty: its vertices are not there any more


def test_bezier_pip_has_every_control_s_groups(api, empty_scene):
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    first = weighted_cube()
    middle = add_primitive("icosphere", "M", location=(0.0, 0.5, 0.0), rotation=(0.7, 0.1, 0.3))
    add_group(middle, "mid", lambda co: 0.5 + 0.4 * co.y if co.y > 0 else 0.0)
    last = weighted_sphere()
    controls = first, middle, last
    sources = [snapshot(obj) for obj in controls]
    pip = api.create_bezier_pip(list(controls), frame_start=1, frame_end=101)
    assert [group.name for group in pip.vertex_groups] == ["top", "grad", "mid", "left"]
    at_first = source_vertex(sources[0][0], pip_positions(empty_scene, pip, 1))
    at_last = source_vertex(sources[2][0], pip_positions(empty_scene, pip, 101))
    key = pip.data.shape_keys.key_blocks["P1"]  # the middle control's positions, where no frame shows them
    matrix = pip.matrix_world
    at_middle = source_vertex(sources[1][0], np.array([tuple(matrix @ Vector(p.co)) for p in key.data]))
    assert_group_follows(pip, "top", sources[0][1]["top"][at_first])
    assert_group_follows(pip, "mid", sources[1][1]["mid"][at_middle])
    assert_group_follows(pip, "left", sources[2][1]["left"][at_last])
    assert_group_follows(pip, "grad", sources[0][1]["grad"][at_first])


def test_sequence_has_every_shape_s_groups(api, empty_scene):
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    shapes = [weighted_cube(), add_primitive("icosphere", "M", location=(0.0, 0.5, 0.0)), weighted_sphere()]
    add_group(shapes[1], "mid", lambda co: 0.5 + 0.4 * co.y if co.y > 0 else 0.0)
    sources = [snapshot(obj) for obj in shapes]
    pip = api.create_sequence(shapes, frames=[1, 51, 101])
    assert [group.name for group in pip.vertex_groups] == ["top", "grad", "mid", "left"]
    for frame, (positions, weights), name in zip((1, 51, 101), sources, ("top", "mid", "left")):
        assert_group_follows(pip, name, weights[name][source_vertex(positions, pip_positions(empty_scene, pip,
                                                                                             frame))])


def pair_at(a_positions, b_positions, point):
    """(a, b) vertex indices with (a + b) / 2 at ``point``, or None unless exactly one pair is there."""
    sums = (a_positions[:, None, :] + b_positions[None, :, :]) / 2
    found = np.argwhere(np.linalg.norm(sums - point, axis=2) < SAME_POINT)
    return tuple(found[0]) if len(found) == 1 else None


def test_apply_at_frame_gives_the_solid_the_groups(api, weighted_pip, empty_scene):
    a, b, (a_positions, a_weights), (b_positions, b_weights), pip = weighted_pip
    solid = api.apply_at_frame(pip, 51)  # t = 0.5
    assert [group.name for group in solid.vertex_groups] == ["top", "grad", "left"]
    assert solid.vertex_groups.active.name == "grad"
    positions, got, members = world_mesh(solid)[0], weights_of(solid), members_of(solid)
    checked = 0
    for index, point in enumerate(positions):
        pair = pair_at(a_positions, b_positions, point)
        if pair is None:
            continue
        checked += 1
        for name, expected in (("top", a_weights["top"][pair[0]]), ("grad", a_weights["grad"][pair[0]]),
                               ("left", b_weights["left"][pair[1]])):
            assert (index in members[name]) == (expected > 0), (name, index)
            assert abs(got[name][index] - expected) < WEIGHT_ATOL, (name, index)
    assert checked == len(positions)  # a convex pair in general position: every vertex is one pair's


def test_sources_without_groups_give_none(api, empty_scene):
    a = add_primitive("cube", "A", **PLACE_A)
    b = add_primitive("uvsphere", "B", **PLACE_B)
    pip = api.create_pip(a, b)
    assert len(pip.vertex_groups) == 0 and "_pip_vertex_groups" not in pip.data


def test_apply_at_frame_of_a_general_pip_gives_the_solid_the_groups(api, empty_scene):
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    bpy.ops.mesh.primitive_torus_add(major_segments=12, minor_segments=8, major_radius=1.0, minor_radius=0.35)
    a = bpy.context.active_object
    add_group(a, "outer", lambda co: 0.5 * Vector((co.x, co.y)).length - 0.3 if co.to_2d().length > 1.0 else 0.0)
    b = add_primitive("cube", "B", location=(0.3, 0.1, 0.2), rotation=(0.3, 0.2, 0.1), scale=(0.5, 0.5, 0.5))
    add_group(b, "up", lambda co: 0.4 + 0.3 * co.z if co.z > 0 else 0.0)
    (a_positions, a_weights), (b_positions, b_weights) = snapshot(a), snapshot(b)
    pip = api.create_pip(a, b, method="general", frame_start=1, frame_end=101)
    assert not pip.pip.stat_exact  # the general method: of_pieces
    solid = api.apply_at_frame(pip, 51)
    assert [group.name for group in solid.vertex_groups] == ["outer", "up"]
    positions, got, members = world_mesh(solid)[0], weights_of(solid), members_of(solid)
    checked = 0
    for index, point in enumerate(positions):
        pair = pair_at(a_positions, b_positions, point)
        if pair is None:
            continue  # a cut vertex (where the PIP's faces cross) or one of two pairs: no single reference
        checked += 1
        for name, expected in (("outer", a_weights["outer"][pair[0]]), ("up", b_weights["up"][pair[1]])):
            assert (index in members[name]) == (expected > 0), (name, index)
            assert abs(got[name][index] - expected) < WEIGHT_ATOL, (name, index)
    assert checked > len(positions) / 4, (checked, len(positions))


def test_patch_has_every_corner_s_groups(api, empty_scene):
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    corners = [[weighted_cube(), add_primitive("cone", "S01", location=(-2.0, 2.0, 0.0), rotation=(0.6, 0.1, 0.2))],
               [add_primitive("cylinder", "S10", location=(2.0, -2.0, 0.0), rotation=(0.2, 0.7, 0.1)),
                weighted_sphere()]]
    add_group(corners[0][1], "cone", lambda co: 0.3 if co.z > 0 else 0.0)
    add_group(corners[1][0], "cylinder", lambda co: 0.5 + 0.2 * co.x if co.x > 0 else 0.0)
    first, cone, last = snapshot(corners[0][0]), snapshot(corners[0][1]), snapshot(corners[1][1])
    pip = api.create_patch(corners, frame_start=1, frame_end=101)
    assert sorted(group.name for group in pip.vertex_groups) == ["cone", "cylinder", "grad", "left", "top"]
    assert [group.name for group in pip.vertex_groups][:2] == ["top", "grad"]  # S(0,0)'s first
    at_first = source_vertex(first[0], pip_positions(empty_scene, pip, 1))  # S(0,0)
    at_last = source_vertex(last[0], pip_positions(empty_scene, pip, 101))  # S(1,1)
    assert_group_follows(pip, "top", first[1]["top"][at_first])
    assert_group_follows(pip, "left", last[1]["left"][at_last])
    key = pip.data.shape_keys.key_blocks["S(0,1)"]  # S(0,1)'s positions, which no frame shows alone
    at_cone = source_vertex(cone[0], np.array([tuple(pip.matrix_world @ Vector(p.co)) for p in key.data]))
    assert_group_follows(pip, "cone", cone[1]["cone"][at_cone])
    assert len(members_of(pip)["cylinder"]) > 0


def test_a_user_s_group_named_like_a_new_source_group_is_left_alone(api, weighted_pip):
    a, b, _, _, pip = weighted_pip
    mine = pip.vertex_groups.new(name="extra")
    mine.add([2], 0.4, 'REPLACE')
    mine.lock_weight = True
    add_group(a, "extra", lambda co: 1.0)  # the same name on a source afterwards
    for rebuilt in range(2):  # a kept mesh, then a new one (new looks)
        if rebuilt:
            a.data.uv_layers.new(name="extra")
        api.rebuild(pip)
        assert [group.name for group in pip.vertex_groups].count("extra") == 1
        assert members_of(pip)["extra"] == {2} and pip.vertex_groups["extra"].lock_weight
