"""PIP Sequence (#14): one object through P0 … Pn, each reached at a keyframe, through the operator, the panel's
properties and the API, as a user would.

References are independent of the add-on: at a shape's key the volume of Blender's own loop triangles of that
source and its support function; between two keys pipcore.interpolate of the two sources built here from
their world arrays, and scipy hulls of the weighted sums; glTF morph targets read from the exported file;
moved keys against the closed-form piecewise linear map of their frames.
"""
import bpy
import numpy as np
import pytest

from helpers import (add_primitive, addon_part, blender_triangles, compat, fibonacci_directions, hull_of_sums,
                     signed_volume, support, tetra_volume, world_mesh)
from test_errors import l_shape
from test_portability import read_glb_json
from test_extended import GridLayout

VOLUME_RTOL = 1e-6  # float32 storage and mixing of shape keys (test_geometry's module docstring)
SUM_ATOL = 1e-6  # the key values are float32 curve evaluations of values 0..1
FRAMES = (1, 21)  # three shapes spread over 1..21 are reached at 1, 11 and 21
#: Three convex shapes named in sequence order (the operator orders by name, the active one last).
SHAPES = [("cube", "S0", {"location": (-3, 0, 0), "rotation": (0.3, 0.2, 0.1), "scale": (1.0, 0.7, 1.2)}),
          ("icosphere", "S1", {"location": (0, 1, 0.5), "scale": (1.2, 1.0, 0.8)}),
          ("cone", "S2", {"location": (3, 0, 0), "rotation": (0.2, 0.0, 0.7)})]


@pytest.fixture(autouse=True)
def frames(empty_scene):
    """Every test here runs frames 1..21."""
    empty_scene.frame_start, empty_scene.frame_end = FRAMES
    return empty_scene


@pytest.fixture
def api():
    """The add-on's API module."""
    return addon_part("api")


def shapes():
    """The SHAPES objects in order."""
    return [add_primitive(kind, name, **place) for kind, name, place in SHAPES]


def select(objects, active):
    """Select exactly ``objects`` with ``active`` active."""
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in objects)
    bpy.context.view_layer.objects.active = active


def make_sequence(**options):
    """(sources, sequence object) made by pip.sequence from a selection with the last shape active."""
    sources = shapes()
    select(sources[::-1], sources[-1])  # selected in reverse: the order must come from the names
    assert bpy.ops.pip.sequence('EXEC_DEFAULT', True, **options) == {'FINISHED'}
    return sources, bpy.context.active_object


def volume_now(obj):
    """Signed volume of the evaluated mesh at the current frame (degenerate faces add nothing)."""
    return signed_volume(*world_mesh(obj))


def blender_volume(source):
    """Volume of Blender's own loop triangles of ``source``."""
    return tetra_volume(*blender_triangles(source))


def pipcore_half(addon, a, b, t=0.5):
    """Volume of PIP(a, b) at t by pipcore.interpolate of the two sources' world arrays read here."""
    pipcore = addon.pipcore
    polys = [pipcore.Polyhedron(*world_mesh(source)) for source in (a, b)]
    pip = pipcore.interpolate(*polys)
    sizes, indices = np.asarray(pip.face_sizes), np.asarray(pip.face_indices)
    polygons = np.split(indices, np.cumsum(sizes)[:-1])
    return signed_volume(pip.positions(t), [tuple(p) for p in polygons])


def key_values(obj, frame):
    """(n,) the values of keys P1..Pn at ``frame``, from their F-curves."""
    key = obj.data.shape_keys
    curves = [compat().find_fcurve(key.animation_data, f'key_blocks["{b.name}"].value') for b in key.key_blocks[1:]]
    return np.array([curve.evaluate(frame) for curve in curves])


def test_each_shape_at_its_key_and_the_pair_pip_halfway(addon, frames):
    sources, obj = make_sequence()
    assert [c.shape for c in obj.pip.controls] == sources
    assert [b.name for b in obj.data.shape_keys.key_blocks] == ["Basis", "P1", "P2"]
    assert len(obj.data.shape_keys.animation_data.drivers) == 0  # keyframed, not driven
    directions = fibonacci_directions()
    for frame, source in zip((1, 11, 21), sources):
        frames.frame_set(frame)
        expected = blender_volume(source)
        assert volume_now(obj) == pytest.approx(expected, rel=VOLUME_RTOL), frame
        size = np.ptp(world_mesh(source)[0], axis=0).max()
        np.testing.assert_allclose(support(world_mesh(obj)[0], directions),
                                   support(world_mesh(source)[0], directions), atol=1e-6 * size)
    for frame, (a, b) in zip((6, 16), zip(sources, sources[1:])):
        frames.frame_set(frame)
        assert volume_now(obj) == pytest.approx(pipcore_half(addon, a, b), rel=VOLUME_RTOL), frame
        hull = hull_of_sums(world_mesh(a)[0], world_mesh(b)[0], 0.5)
        assert volume_now(obj) == pytest.approx(hull.volume, rel=VOLUME_RTOL), frame


@pytest.mark.parametrize("easing", ["LINEAR", "EASE_IN_OUT", "EASE_IN", "EASE_OUT"])
def test_only_the_two_weights_of_a_segment_count_and_they_sum_to_one(api, frames, easing):
    sources = shapes()
    obj = api.create_sequence(sources, frames=[1, 8, 21], easing=easing)
    assert api.sequence_frames(obj) == [1, 8, 21]
    assert api.timing(obj) == (1, 21, easing)
    knots = [1, 8, 21]
    for frame in np.linspace(0.0, 22.0, 89):
        values = key_values(obj, frame)
        weights = np.concatenate([[1.0 - values.sum()], values])  # the Basis' weight is 1 - Σ values
        segment = min(max(int(np.searchsorted(knots, frame, side="right")) - 1, 0), len(knots) - 2)
        others = np.delete(weights, [segment, segment + 1])
        assert np.all(np.abs(others) <= SUM_ATOL), (frame, weights)
        assert weights[segment] + weights[segment + 1] == pytest.approx(1.0, abs=SUM_ATOL), (frame, weights)
        assert np.all(weights >= -SUM_ATOL), (frame, weights)
    frames.frame_set(5)  # an eased weight, not ½: the mesh is still PIP(P0, P1) at that weight
    t = key_values(obj, 5)[0]
    assert volume_now(obj) == pytest.approx(hull_of_sums(world_mesh(sources[0])[0], world_mesh(sources[1])[0],
                                                          t).volume, rel=VOLUME_RTOL)


def test_moving_a_shape_frame_moves_its_keys_and_stretches_the_users(api, frames):
    sources, obj = make_sequence()
    key = obj.data.shape_keys
    p1 = compat().find_fcurve(key.animation_data, 'key_blocks["P1"].value')
    p1.keyframe_points.insert(6, 0.3)  # the animator's own key in segment P0 → P1
    obj.pip.controls[1].frame = 15  # the panel's Frame field of P1
    assert obj.pip.controls[1].frame == 15
    assert api.sequence_frames(obj) == [1, 15, 21]
    frames_p1 = sorted(p.co[0] for p in p1.keyframe_points)
    assert frames_p1 == pytest.approx([1, 1 + (6 - 1) * (15 - 1) / (11 - 1), 15, 21])  # 6 → 8, its segment's map
    p2 = compat().find_fcurve(key.animation_data, 'key_blocks["P2"].value')
    assert sorted(p.co[0] for p in p2.keyframe_points) == pytest.approx([15, 21])
    frames.frame_set(15)
    assert volume_now(obj) == pytest.approx(blender_volume(sources[1]), rel=VOLUME_RTOL)
    api.set_sequence_frame(obj, 2, 30)  # the last shape later: only its segment stretches
    assert api.sequence_frames(obj) == [1, 15, 30]
    with pytest.raises(api.PipError, match="before P2"):
        api.set_sequence_frame(obj, 1, 30)
    obj.pip.controls[1].frame = 40  # the panel refuses in the status and changes nothing
    assert api.sequence_frames(obj) == [1, 15, 30] and "Frame not changed" in obj.pip.status


def test_start_end_stretch_and_reset_timing_respreads(api, frames):
    _, obj = make_sequence()
    obj.pip.frame_end = 41
    assert api.sequence_frames(obj) == [1, 21, 41]
    api.set_sequence_frame(obj, 1, 11)
    api.reset_timing(obj, 1, 21, "EASE_IN_OUT")
    assert api.sequence_frames(obj) == [1, 11, 21] and api.timing(obj).easing == "EASE_IN_OUT"


def test_users_keys_survive_a_rebuild(frames):
    sources, obj = make_sequence()
    key = obj.data.shape_keys
    p2 = compat().find_fcurve(key.animation_data, 'key_blocks["P2"].value')
    p2.keyframe_points.insert(16, 0.8)
    assert addon_part("api").timing(obj).easing == "CUSTOM"
    sources[1].location.z += 0.5
    assert bpy.ops.pip.rebuild('EXEC_DEFAULT', True) == {'FINISHED'}
    p2 = compat().find_fcurve(obj.data.shape_keys.animation_data, 'key_blocks["P2"].value')
    assert [tuple(p.co) for p in p2.keyframe_points] == [(11.0, 0.0), (16.0, pytest.approx(0.8)), (21.0, 1.0)]
    frames.frame_set(11)
    assert volume_now(obj) == pytest.approx(blender_volume(sources[1]), rel=VOLUME_RTOL)


def test_removing_a_shape_respreads_the_rest_over_the_range(api, frames):
    sources, obj = make_sequence()
    obj.pip.control_index = 1
    select([obj], obj)
    assert bpy.ops.pip.control_remove('EXEC_DEFAULT', True) == {'FINISHED'}
    api.rebuild(obj)
    assert [b.name for b in obj.data.shape_keys.key_blocks] == ["Basis", "P1"]
    assert api.sequence_frames(obj) == [1, 21]
    paths = [c.data_path for c in compat().fcurves_of(obj.data.shape_keys.animation_data)]
    assert paths == ['key_blocks["P1"].value']  # P2's curve went with its key
    frames.frame_set(21)
    assert volume_now(obj) == pytest.approx(blender_volume(sources[2]), rel=VOLUME_RTOL)


def test_gltf_has_one_morph_target_per_further_shape(frames, tmp_path):
    _, obj = make_sequence()
    select([obj], obj)
    path = tmp_path / "sequence.glb"
    compat().export_gltf(path, export_format='GLB', use_selection=True, export_morph=True, export_animations=True)
    gltf = read_glb_json(path)
    assert len(gltf["meshes"]) == 1
    primitives = gltf["meshes"][0]["primitives"]
    assert primitives and all(len(p["targets"]) == 2 for p in primitives)  # n = k - 1 morph targets
    channels = [c for animation in gltf["animations"] for c in animation["channels"]]
    assert any(c["target"]["path"] == "weights" for c in channels)  # animated as keyed, no bake needed


def near_every(points, of, atol):
    """Every point of ``of`` lies within atol of some point of ``points``."""
    from scipy.spatial import cKDTree
    distance, _ = cKDTree(points).query(of)
    return float(distance.max()) <= atol, float(distance.max())


def test_non_convex_shapes_make_a_sequence_of_their_pair_pips(addon, api, frames):
    """#13: a sequence through a non-convex shape is built (pipcore.sequence, the neighbouring pairs' supersets):
    at each key the source's vertices are the mesh's and its support is the source's; halfway through each
    segment every vertex of pipcore.interpolate(a, b, general) of the two sources' world arrays is one of the
    mesh's, and the supports agree. Its size is the pairs' sum, far below the k-shape product."""
    sources = [add_primitive("cube", "Box", location=(-3, 0, 0), rotation=(0.3, 0.2, 0.1)), l_shape("Ell"),
               add_primitive("cone", "Tip", location=(3, 0, 0), rotation=(0.2, 0.0, 0.7))]
    obj = api.create_sequence(sources)
    pipcore = addon.pipcore
    polys = [pipcore.Polyhedron(*world_mesh(source)) for source in sources]
    pairs = [pipcore.interpolate(a, b, method="general") for a, b in zip(polys, polys[1:])]
    assert not polys[1].is_convex and obj.pip.stat_faces <= sum(len(p.face_sizes) for p in pairs)
    assert obj.pip.stat_faces < len(pipcore.combine(polys, method="general").face_sizes)
    directions = fibonacci_directions()
    size = max(np.ptp(world_mesh(source)[0], axis=0).max() for source in sources)
    for frame, source in zip((1, 11, 21), sources):
        frames.frame_set(frame)
        ok, worst = near_every(world_mesh(obj)[0], world_mesh(source)[0], 1e-6 * size)
        assert ok, (frame, worst)
        np.testing.assert_allclose(support(world_mesh(obj)[0], directions),
                                   support(world_mesh(source)[0], directions), atol=1e-6 * size)
    for frame, pair in zip((6, 16), pairs):
        frames.frame_set(frame)
        ok, worst = near_every(world_mesh(obj)[0], pair.positions(0.5), 1e-6 * size)
        assert ok, (frame, worst)
        np.testing.assert_allclose(support(world_mesh(obj)[0], directions), support(pair.positions(0.5), directions),
                                   atol=1e-6 * size)
    assert api.sequence_frames(obj) == [1, 11, 21]


def test_api_refuses_bad_arguments(api, frames):
    sources = shapes()
    with pytest.raises(api.PipError, match="at least two"):
        api.create_sequence(sources[:1])
    with pytest.raises(api.PipError, match="must increase"):
        api.create_sequence(sources, frames=[1, 10, 5])
    with pytest.raises(api.PipError, match="one whole frame per shape"):
        api.create_sequence(sources, frames=[1, 10])
    with pytest.raises(api.PipError, match="easing"):
        api.create_sequence(sources, easing="BOUNCE")
    obj = api.create_sequence(sources)
    with pytest.raises(api.PipError, match="PIP Sequence"):
        api.bake(obj)
    with pytest.raises(api.PipError, match="no shape P7"):
        api.set_sequence_frame(obj, 7, 5)


class SplitLayout(GridLayout):
    """GridLayout that also splits (the sequence's list rows)."""

    def split(self, **_):
        return self


def test_panel_lists_the_shapes_with_their_frames(frames):
    _, obj = make_sequence()
    panel = bpy.types.VIEW3D_PT_pip
    shown = []
    fake = type("Panel", (), {})()
    fake.layout = SplitLayout(shown)  # a real UILayout exists only while Blender draws: record instead
    fake.draw_sequence = lambda layout, o: panel.draw_sequence(fake, layout, o)
    fake.draw_control_list, fake.draw_figures = panel.draw_control_list, panel.draw_figures
    panel.draw(fake, bpy.context)
    for name in ("controls", "pip.control_add", "pip.control_move", "frame_start", "easing", "pip.rebuild"):
        assert name in shown
    row = []
    bpy.types.PIP_UL_controls.draw_item(None, bpy.context, SplitLayout(row), obj.pip, obj.pip.controls[1], 0,
                                        None, "", 1)
    assert row == ["P1 S1", "frame"]
    assert "shape" in shown  # the active shape's field under the list
