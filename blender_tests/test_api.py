"""pip_addon.api, the scripting API (issue #14): every function with no selection and no active object, its
PipError for each kind of bad input, and keyframes the user made surviving range and easing edits (through the
API, the PIP panel's properties and the operators).

References are independent of the add-on: volumes of scipy hulls of the Minkowski combination, closed-form
affine maps of the keys' frames, the F-curve's own evaluate() before an edit.
"""
import os
import re
import subprocess
from pathlib import Path

import bpy
import numpy as np
import pytest

from helpers import add_primitive, addon_part, compat, hull_of_sums, signed_volume, world_mesh
from test_errors import open_cube
from test_settings import RecordingLayout

REPO = Path(__file__).resolve().parent.parent
VOLUME_RTOL = 1e-6  # float32 storage and mixing of shape keys (test_geometry's module docstring)
FRAME_ATOL = 1e-3  # keyframe frames and handles are float32: 1e-3 frames is far above their rounding at ~100
VALUE_PATH = 'key_blocks["PIP"].value'


@pytest.fixture
def api():
    """The add-on's API module."""
    return addon_part("api")


@pytest.fixture
def pair(empty_scene):
    """A cube and a cone apart, nothing selected, no active object; frames 1..101."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    a = add_primitive("cube", "A", location=(-2, 0, 0), rotation=(0.3, 0.2, 0.1), scale=(1.0, 0.7, 1.2))
    b = add_primitive("cone", "B", location=(2, 0, 0.5))
    unselect()
    return a, b


def unselect():
    """No object selected and none active: the API must not need either."""
    for obj in bpy.context.view_layer.objects:
        obj.select_set(False)
    bpy.context.view_layer.objects.active = None


def world_vertices(obj):
    """World coordinates of obj's evaluated vertices."""
    return world_mesh(obj)[0]


def mid_volume(a, b):
    """Volume of C(1/2) = ½A ⊕ ½B: the scipy hull of all pairwise midpoints (A and B are convex)."""
    return hull_of_sums(world_vertices(a), world_vertices(b), 0.5).volume


def value_curve(obj):
    """The F-curve of the plain PIP's key value t."""
    return compat().find_fcurve(obj.data.shape_keys.animation_data, VALUE_PATH)


def points(fcurve):
    """[(frame, value)] of the curve's keys."""
    return [tuple(p.co) for p in fcurve.keyframe_points]


def test_create_pip_needs_no_selection_and_takes_its_frames(api, pair, empty_scene):
    a, b = pair
    obj = api.create_pip(a, b, frame_start=5, frame_end=25)
    assert api.is_pip(obj) and (obj.pip.source_a, obj.pip.source_b) == (a, b)
    assert points(value_curve(obj)) == [(5.0, 0.0), (25.0, 1.0)]
    assert bpy.context.view_layer.objects.active is None and not bpy.context.selected_objects  # left alone
    assert a.hide_get() and b.hide_render
    empty_scene.frame_set(15)  # t = 1/2 with linear easing
    assert signed_volume(*world_mesh(obj)) == pytest.approx(mid_volume(a, b), rel=VOLUME_RTOL)


def test_create_pip_keeps_sources_visible_when_asked(api, pair):
    a, b = pair
    api.create_pip(a, b, hide_sources=False, easing="EASE_IN")
    assert not a.hide_get() and not b.hide_render


@pytest.mark.parametrize("arguments, message", [
    (lambda a, b: (a, a), "'A' is given twice"),
    (lambda a, b: (a, "B"), "B must be a bpy.types.Object"),
    (lambda a, b: (a, bpy.data.objects.new("Empty", None)), "B \\('Empty'\\) is a empty, not a mesh"),
])
def test_create_pip_refuses_bad_sources(api, pair, arguments, message):
    before = len(bpy.data.objects)
    with pytest.raises(api.PipError, match=message):
        api.create_pip(*arguments(*pair))
    assert len(bpy.data.objects) == before + (1 if "Empty" in message else 0)  # nothing of the PIP's added


@pytest.mark.parametrize("options, message", [
    ({"method": "fast"}, "method must be one of 'auto', 'convex', 'general' \\(got 'fast'\\)"),
    ({"alignment": "none"}, "alignment must be one of"),
    ({"motion": "SLIDE"}, "motion must be one of"),
    ({"easing": "CUSTOM"}, "easing must be one of"),
    ({"frame_start": 10, "frame_end": 10}, "frame_end \\(10\\) must come after frame_start \\(10\\)"),
    ({"frame_start": 1.5, "frame_end": 10}, "must be whole frames"),
])
def test_create_pip_refuses_bad_options(api, pair, options, message):
    with pytest.raises(api.PipError, match=message):
        api.create_pip(*pair, **options)
    assert not [obj for obj in bpy.data.objects if obj.name.startswith("PIP_")]


def test_failed_build_is_a_pip_error_naming_the_objects(api, pair):
    hole = open_cube("Hole")
    with pytest.raises(api.PipError, match="Cannot create a PIP from 'A' \\(A\\) to 'Hole'.*boundary edges"):
        api.create_pip(pair[0], hole)
    assert isinstance(api.PipError("x"), ValueError)  # scripts that catch ValueError keep working


def test_bezier_pip_and_its_errors(api, pair, empty_scene):
    a, b = pair
    c = add_primitive("icosphere", "C", location=(0, 3, 0))
    obj = api.create_bezier_pip([a, b, c], frame_start=1, frame_end=21)
    assert obj.pip.kind == "BEZIER" and [ctl.shape for ctl in obj.pip.controls] == [a, b, c]
    assert [k.name for k in obj.data.shape_keys.key_blocks] == ["Basis", "P1", "P2"]
    empty_scene.frame_set(21)  # t = 1: the last control
    assert signed_volume(*world_mesh(obj)) == pytest.approx(signed_volume(*world_mesh(c)), rel=VOLUME_RTOL)
    with pytest.raises(api.PipError, match="at least two control shapes \\(1 given\\)"):
        api.create_bezier_pip([a])
    with pytest.raises(api.PipError, match="P2 \\('Camera'\\) is a camera"):
        api.create_bezier_pip([a, b, bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))])


def test_patch_takes_corners_by_u_and_v(api, pair, empty_scene):
    a, b = pair
    c = add_primitive("icosphere", "C", location=(0, 3, 0))
    d = add_primitive("cylinder", "D", location=(0, -3, 0))
    obj = api.create_patch([[a, b], [c, d]])  # corners[u][v]
    assert obj.pip.kind == "PATCH" and [ctl.shape for ctl in obj.pip.controls] == [a, b, c, d]
    obj["u"], obj["v"] = 0.0, 1.0  # S(0,1) = b
    obj.animation_data_clear()
    empty_scene.frame_set(1)
    assert signed_volume(*world_mesh(obj)) == pytest.approx(signed_volume(*world_mesh(b)), rel=VOLUME_RTOL)
    for corners in ([a, b, c, d], [[a, b], [c]], "abcd"):
        with pytest.raises(api.PipError, match="2 × 2 list"):
            api.create_patch(corners)


def test_set_controls_rebuilds_and_refuses_bad_lists(api, pair, empty_scene):
    a, b = pair
    c = add_primitive("icosphere", "C", location=(0, 3, 0))
    c.data.materials.append(bpy.data.materials.new("Green"))
    obj = api.create_bezier_pip([a, b], frame_start=1, frame_end=21)
    assert api.set_controls(obj, [a, c]) is obj and [ctl.shape for ctl in obj.pip.controls] == [a, c]
    assert bpy.data.materials["Green"] in list(obj.data.materials)  # the new shape brought its slot
    empty_scene.frame_set(21)  # t = 1: the new last control
    assert signed_volume(*world_mesh(obj)) == pytest.approx(signed_volume(*world_mesh(c)), rel=VOLUME_RTOL)
    for shapes, message in (([a], "at least two"), ([a, obj], "cannot be a control of itself"),
                            ([a, a], "given twice")):
        with pytest.raises(api.PipError, match=message):
            api.set_controls(obj, shapes)
        assert [ctl.shape for ctl in obj.pip.controls] == [a, c]  # unchanged
    hole = open_cube("Hole")
    with pytest.raises(api.PipError, match="Cannot rebuild"):
        api.set_controls(obj, [a, hole])
    assert [ctl.shape for ctl in obj.pip.controls] == [a, c]  # the failed build put the old list back
    with pytest.raises(api.PipError, match="plain PIP"):
        api.set_controls(api.create_pip(b, add_primitive("cube", "E", location=(0, 5, 0))), [a, b])


def test_rebuild_follows_the_source_and_keeps_key_and_action_names(api, pair):
    a, b = pair
    obj = api.create_pip(a, b)
    key, action = obj.data.shape_keys.name, obj.data.shape_keys.animation_data.action
    for scale in (1.5, 0.8, 1.2):
        a.scale = (scale, 0.7, 1.2)
        assert api.rebuild(obj) is obj
        assert obj.pip.stat_mid_volume == pytest.approx(mid_volume(a, b), rel=VOLUME_RTOL)
    assert obj.data.shape_keys.name == key == "Key"  # not Key.001, Key.002 ... (#14)
    assert obj.data.shape_keys.animation_data.action == action and len(bpy.data.shape_keys) == 1


def test_rebuild_errors(api, pair):
    a, b = pair
    with pytest.raises(api.PipError, match="'A' is not a PIP"):
        api.rebuild(a)
    obj = api.create_pip(a, b)
    bpy.data.objects.remove(b)
    with pytest.raises(api.PipError, match=f"PIP '{obj.name}' has no source B"):
        api.rebuild(obj)


def test_auto_pairs_and_its_error(api, pair):
    a, b = pair
    obj = api.create_pip(a, b)
    obj.pip.custom_pairs = True
    assert api.auto_pairs(obj).pip.custom_pairs is False
    c = add_primitive("icosphere", "C", location=(0, 3, 0))
    bezier = api.create_bezier_pip([a, c])
    with pytest.raises(api.PipError, match="not a plain one"):
        api.auto_pairs(bezier)


def test_bake_and_unbake(api, pair):
    a, b = pair
    obj = api.create_bezier_pip([a, b])
    block = obj.data.shape_keys.key_blocks["P1"]
    api.bake(obj)
    assert obj.pip.baked and not obj.data.shape_keys.animation_data.drivers
    with pytest.raises(api.PipError, match="already baked"):
        api.bake(obj)
    api.unbake(obj)
    assert not obj.pip.baked and block.id_data.animation_data.drivers
    with pytest.raises(api.PipError, match="driven, not baked"):
        api.unbake(obj)
    with pytest.raises(api.PipError, match="not a Bézier PIP or PIP patch"):
        api.bake(api.create_pip(a, add_primitive("cube", "E", location=(0, 4, 0))))


def test_apply_at_frame_is_the_shape_at_that_frame(api, pair, empty_scene):
    a, b = pair
    obj = api.create_pip(a, b)
    copy = api.apply_at_frame(obj, 51)  # t = 1/2
    assert copy.data.shape_keys is None and copy.animation_data is None
    assert empty_scene.frame_current == 1  # back where it was
    assert signed_volume(*world_mesh(copy)) == pytest.approx(mid_volume(a, b), rel=VOLUME_RTOL)
    with pytest.raises(api.PipError, match="'A' is not a PIP"):
        api.apply_at_frame(a, 1)


def users_bezier_keys(obj):
    """What the issue's animator did in the Graph Editor: keys at 1 and 100, Bézier with hand-set handles."""
    fcurve = value_curve(obj)
    fcurve.keyframe_points[1].co.x = 100.0
    for point, (left, right) in zip(fcurve.keyframe_points, [((-9.0, 0.0), (31.0, 0.2)), ((70.0, 0.9), (110, 1))]):
        point.interpolation = 'BEZIER'
        point.handle_left_type = point.handle_right_type = 'FREE'
        point.handle_left, point.handle_right = left, right
    fcurve.update()
    return fcurve


def stretched(x, old, new):
    """The affine map of frame range old onto new (the reference of a retime)."""
    return new[0] + (x - old[0]) * (new[1] - new[0]) / (old[1] - old[0])


@pytest.mark.parametrize("how", ["panel", "api"])
def test_a_new_end_stretches_the_users_keys(api, pair, how):
    obj = api.create_pip(*pair)
    fcurve = users_bezier_keys(obj)
    assert (obj.pip.frame_start, obj.pip.frame_end, obj.pip.easing) == (1, 100, "CUSTOM")  # read from the keys
    before = {f: fcurve.evaluate(f) for f in (10.0, 37.0, 80.0)}
    handles = [(tuple(p.handle_left), tuple(p.handle_right)) for p in fcurve.keyframe_points]
    if how == "panel":
        obj.pip.frame_end = 120  # what typing 120 into End does
    else:
        api.set_frame_range(obj, 1, 120)
    fcurve = value_curve(obj)
    assert [p.interpolation for p in fcurve.keyframe_points] == ['BEZIER', 'BEZIER']
    np.testing.assert_allclose(points(fcurve), [(1.0, 0.0), (120.0, 1.0)], atol=FRAME_ATOL)
    for point, (left, right) in zip(fcurve.keyframe_points, handles):
        np.testing.assert_allclose(point.handle_left, (stretched(left[0], (1, 100), (1, 120)), left[1]),
                                   atol=FRAME_ATOL)
        np.testing.assert_allclose(point.handle_right, (stretched(right[0], (1, 100), (1, 120)), right[1]),
                                   atol=FRAME_ATOL)
    for frame, value in before.items():  # the same curve, only slower
        assert fcurve.evaluate(stretched(frame, (1, 100), (1, 120))) == pytest.approx(value, abs=1e-4)
    assert api.timing(obj) == (pytest.approx(1.0), pytest.approx(120.0), "CUSTOM")


def test_a_new_start_keeps_a_key_in_between(api, pair):
    obj = api.create_pip(*pair)
    fcurve = value_curve(obj)
    fcurve.keyframe_points.insert(41.0, 0.8)  # the user's extra key
    obj.pip.frame_start = 21
    np.testing.assert_allclose(points(value_curve(obj)), [(21.0, 0.0), (stretched(41.0, (1, 101), (21, 101)), 0.8),
                                                           (101.0, 1.0)], atol=FRAME_ATOL)


def test_easing_changes_only_the_addons_ramp(api, pair):
    obj = api.create_pip(*pair)
    obj.pip.easing = "EASE_OUT"  # the add-on's ramp: changed
    assert [(p.interpolation, p.easing) for p in value_curve(obj).keyframe_points][0] == ('SINE', 'EASE_OUT')
    assert api.timing(obj).easing == "EASE_OUT"
    users_bezier_keys(obj)
    kept = [(tuple(p.co), tuple(p.handle_right), p.interpolation) for p in value_curve(obj).keyframe_points]
    obj.pip.easing = "LINEAR"  # custom timing: untouched, and the status says why
    assert [(tuple(p.co), tuple(p.handle_right), p.interpolation) for p in value_curve(obj).keyframe_points] == kept
    assert obj.pip.easing == "CUSTOM" and "custom" in obj.pip.status
    with pytest.raises(api.PipError, match="custom timing"):
        api.set_easing(obj, "LINEAR")
    with pytest.raises(api.PipError, match="easing must be one of"):
        api.set_easing(obj, "BOUNCE")


def test_reset_timing_replaces_the_keys_and_the_operator_asks_first(api, pair, monkeypatch):
    obj = api.create_pip(*pair)
    users_bezier_keys(obj)
    api.reset_timing(obj, easing="EASE_IN")
    assert points(value_curve(obj)) == [(1.0, 0.0), (100.0, 1.0)]  # the range it had, a ramp again
    assert api.timing(obj).easing == "EASE_IN"
    users_bezier_keys(obj)
    bpy.context.view_layer.objects.active = obj
    operators, asked = addon_part("operators"), []
    monkeypatch.setattr(operators, "ask", lambda operator, context, event: asked.append(operator) or {'CANCELLED'})
    assert operators.PIP_OT_reset_timing.invoke("stand-in", bpy.context, None) == {'CANCELLED'}
    assert asked == ["stand-in"] and api.timing(obj).easing == "CUSTOM"  # a click asks first; nothing changed
    assert bpy.ops.pip.reset_timing('EXEC_DEFAULT', True) == {'FINISHED'}
    assert api.timing(obj) == (1.0, 100.0, "LINEAR")


def test_patch_retimes_u_and_v_together(api, pair, empty_scene):
    a, b = pair
    c = add_primitive("icosphere", "C", location=(0, 3, 0))
    d = add_primitive("cylinder", "D", location=(0, -3, 0))
    obj = api.create_patch([[a, b], [c, d]], frame_start=1, frame_end=21)
    u = compat().find_fcurve(obj.animation_data, '["u"]')
    u.keyframe_points[1].co.x = 11.0  # u ends early: the family's range is still 1..21 (v's)
    u.update()
    api.set_frame_range(obj, 1, 41)
    assert points(compat().find_fcurve(obj.animation_data, '["u"]'))[1][0] == pytest.approx(21.0)
    assert points(compat().find_fcurve(obj.animation_data, '["v"]'))[1][0] == pytest.approx(41.0)


def test_panel_shows_the_real_timing_and_create_buttons(api, pair):
    obj = api.create_pip(*pair)
    users_bezier_keys(obj)
    bpy.context.view_layer.objects.active = obj
    panels = addon_part("panels")
    shown = []
    panels.draw_timing(RecordingLayout(shown), obj)
    assert shown == ["Custom timing, keys 1-100", "pip.reset_timing"]  # read from the keys, not the settings
    shown = []
    panels.VIEW3D_PT_pip_create.draw(type("Panel", (), {"layout": RecordingLayout(shown)})(), bpy.context)
    assert ["pip.interpolate", "pip.bezier", "pip.patch", "pip.sequence"] == [s for s in shown
                                                                             if s.startswith("pip.")]
    assert not hasattr(panels.VIEW3D_PT_pip_create, "poll")  # the PIP tab is there before the first PIP


def readme_script():
    """The complete script of the README's "Scripting API" section."""
    text = (REPO / "README.md").read_text()
    section = text[text.index("## Scripting API"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_readme_script_runs(tmp_path):
    script = tmp_path / "morph.py"
    script.write_text(readme_script())
    path = os.environ.get("PIP_ADDON_PATH", "")
    prelude = f"import sys; sys.path.insert(0, {path!r})" if path else "pass"
    finished = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
                               "--python-expr", prelude, "--python", str(script), "--", str(tmp_path / "morph.blend")],
                              capture_output=True, text=True, timeout=180, env=os.environ.copy())
    assert finished.returncode == 0, finished.stdout + finished.stderr
    assert "Timing(frame_start=1.0, frame_end=96.0, easing='EASE_IN_OUT')" in finished.stdout
    assert "refused: 'Cube' is given twice" in finished.stdout
    assert (tmp_path / "morph.blend").exists()


def test_new_operators_have_tooltips_undo_and_a_menu_entry(api, pair, empty_scene):
    operators = addon_part("operators")
    for name, cls in (("reset_timing", operators.PIP_OT_reset_timing),
                      ("apply_at_frame", operators.PIP_OT_apply_at_frame)):
        rna = getattr(bpy.ops.pip, name).get_rna_type()
        assert rna.description and "\n" not in rna.description and cls.bl_options == {'REGISTER', 'UNDO'}
    obj = api.create_pip(*pair)
    bpy.context.view_layer.objects.active = obj
    empty_scene.frame_set(51)
    assert bpy.ops.pip.apply_at_frame('EXEC_DEFAULT', True) == {'FINISHED'}
    copy = bpy.data.objects[f"{obj.name}_frame_51"]
    assert signed_volume(*world_mesh(copy)) == pytest.approx(mid_volume(*pair), rel=VOLUME_RTOL)


def test_popup_line_keeps_what_and_which_object():
    short_line = addon_part("operators").short_line
    assert short_line("Cannot rebuild 'P': source B is empty") is None  # short already: the popup shows it all
    assert short_line("Cannot create a PIP from 'O' (A) to 'C' (B): A is not a valid polyhedron: not closed: "
                      "4 boundary edges. To fix: Fill Holes") == ("Cannot create a PIP from 'O' (A) to 'C' (B): A is "
                                                                 "not a valid polyhedron: not closed "
                                                                 "(details: Info editor)")


@pytest.mark.parametrize("alignment, noted", [("NONE", True), ("CENTROIDS", False)])
def test_motion_without_alignment_says_the_object_stays(api, pair, alignment, noted):
    obj = api.create_pip(*pair, alignment=alignment, motion="RIGID")
    shown = []
    addon_part("panels").draw_motion_note(RecordingLayout(shown), obj.pip)
    assert (shown == ["No alignment: the object", "stays, the shape travels"]) is noted
    moving = obj.animation_data is not None and compat().fcurves_of(obj.animation_data)
    assert bool(moving) is not noted  # what the note says: with no alignment the object has no motion keys
