"""Bézier PIPs and PIP patches as Blender evaluates them: driven keys against pipcore and scipy, playback
without Python, bake and unbake, glTF export, the control list, live update, materials and bad input.

Tolerances are those of test_geometry (float32 storage and mixing of shape keys): volumes to 1e-6 relative,
positions to 1e-5 absolute on coordinates of magnitude ~3.
"""
import json
import os
import subprocess
from functools import partial
from types import SimpleNamespace

import bpy
import numpy as np
import pytest
from scipy.spatial import ConvexHull, cKDTree

from helpers import compat
from helpers import addon_part
from helpers import add_primitive, join, signed_volume, world_mesh
from test_errors import l_shape, open_cube
from test_portability import env_without_addon, read_glb_json
from test_settings import RecordingLayout

VOLUME_RTOL = 1e-6  # float32 storage and mixing (test_geometry's module docstring)
POSITION_ATOL = 1e-5  # float32 rounding of coordinates of magnitude ~3 (3e-7) plus margin
FRAMES = (1, 21)  # frames 1..21: t = (frame - 1) / 20, so t = 0, 0.25, 0.5, 0.75, 1 are whole frames

#: Control shapes (primitive, transform), placed apart, rotated and scaled so parallel and general positions mix.
BEZIER_SHAPES = {
    2: [("cube", {"location": (-3, 0, 0), "rotation": (0.3, 0.2, 0.1), "scale": (1.0, 0.7, 1.2)}),
        ("cone", {"location": (0, 1, 0.5)}),
        ("icosphere", {"location": (3, 0, 0), "scale": (1.2, 1.0, 0.8)})],
    3: [("cube", {"location": (-3, 0, 0)}),
        ("cylinder", {"location": (-1, 2, 0), "rotation": (0.0, 0.4, 0.0)}),
        ("uvsphere", {"location": (1, -2, 0)}),
        ("cone", {"location": (3, 0, 0), "rotation": (0.2, 0.0, 0.7)})],
}
#: Figure 11's four shapes: S(0,0) tetrahedron, S(0,1) block, S(1,0) pentagonal prism, S(1,1) cylinder.
PATCH_SHAPES = [
    (bpy.ops.mesh.primitive_cone_add, {"vertices": 3, "radius1": 1.2, "depth": 1.5, "location": (-2, -2, 0)}),
    (bpy.ops.mesh.primitive_cube_add, {"size": 1.5, "location": (-2, 2, 0), "scale": (1.4, 0.8, 0.6)}),
    (bpy.ops.mesh.primitive_cylinder_add, {"vertices": 5, "radius": 1.0, "depth": 1.2, "location": (2, -2, 0)}),
    (bpy.ops.mesh.primitive_cylinder_add, {"vertices": 24, "radius": 0.8, "depth": 1.8, "location": (2, 2, 0)}),
]


@pytest.fixture(autouse=True)
def frames(empty_scene):
    """Every test here runs frames 1..21."""
    empty_scene.frame_start, empty_scene.frame_end = FRAMES
    return empty_scene


def select(objects, active):
    """Select exactly ``objects`` with ``active`` active."""
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in objects)
    bpy.context.view_layer.objects.active = active


def bezier_controls(degree):
    """The control objects "P0".."Pn" of BEZIER_SHAPES[degree], in order."""
    return [add_primitive(kind, f"P{i}", **place) for i, (kind, place) in enumerate(BEZIER_SHAPES[degree])]


def make_bezier(degree):
    """(controls, Bézier PIP object) made by pip.bezier from a selection with the last control active."""
    controls = bezier_controls(degree)
    select(controls, controls[-1])
    assert bpy.ops.pip.bezier('EXEC_DEFAULT', True) == {'FINISHED'}
    return controls, bpy.context.active_object


def patch_controls():
    """The four patch shapes named "S00", "S01", "S10", "S11" (so name order is control order)."""
    controls = []
    for (operator, arguments), name in zip(PATCH_SHAPES, ("S00", "S01", "S10", "S11")):
        arguments = dict(arguments)
        scale = arguments.pop("scale", (1, 1, 1))
        operator(**arguments)
        obj = bpy.context.active_object
        obj.name, obj.scale = name, scale
        controls.append(obj)
    return controls


def make_patch():
    """(controls, PIP patch object) made by pip.patch, S(1,1) active."""
    controls = patch_controls()
    select(controls, controls[-1])
    assert bpy.ops.pip.patch('EXEC_DEFAULT', True) == {'FINISHED'}
    return controls, bpy.context.active_object


def bernstein(n, t):
    """The n+1 Bernstein weights at t, written out independently of the add-on."""
    from math import comb
    return np.array([comb(n, i) * t ** i * (1 - t) ** (n - i) for i in range(n + 1)])


def bilinear(u, v):
    """Weights of S(0,0), S(0,1), S(1,0), S(1,1) at (u, v)."""
    return np.array([(1 - u) * (1 - v), (1 - u) * v, u * (1 - v), u * v])


def hull_of_weighted_sums(vertex_sets, weights):
    """scipy ConvexHull of all Σ wᵢ·vᵢ, one vertex vᵢ of each control: the reference shape."""
    sums = np.zeros((1, 3))
    for vertices, w in zip(vertex_sets, weights):
        sums = (sums[:, None, :] + w * vertices[None, :, :]).reshape(-1, 3)
    return ConvexHull(sums)


def reference_positions(addon, kind, vertex_sets, polygon_sets, parameters):
    """pipcore's own positions for the world meshes read by helpers (not by the add-on)."""
    pipcore = addon.pipcore
    polys = [pipcore.Polyhedron(v, p) for v, p in zip(vertex_sets, polygon_sets)]
    if kind == "BEZIER":
        return pipcore.bezier(polys).positions(*parameters)
    return pipcore.bilinear(*polys).positions(*parameters)


def assert_same_points(actual, expected):
    """Equal point sets (the same count, every point of each within POSITION_ATOL of one of the other)."""
    assert len(actual) == len(expected)
    assert cKDTree(expected).query(actual)[0].max() < POSITION_ATOL
    assert cKDTree(actual).query(expected)[0].max() < POSITION_ATOL


def set_parameters(obj, **values):
    """Drop the keyframes of obj's parameters and set them to ``values``; re-evaluate."""
    obj.animation_data_clear()
    for name, value in values.items():
        obj[name] = value
    obj.update_tag()
    bpy.context.view_layer.update()


def drivers_of(obj):
    """The drivers on obj's shape-key values, by key name."""
    key = obj.data.shape_keys
    return {d.data_path.split('"')[1]: d.driver for d in (key.animation_data.drivers if key.animation_data else [])}


@pytest.mark.parametrize("degree", [2, 3])
def test_bezier_evaluated_mesh_matches_pipcore_and_hull_of_sums(addon, frames, degree):
    controls, obj = make_bezier(degree)
    meshes = [world_mesh(c) for c in controls]
    key = obj.data.shape_keys
    assert [b.name for b in key.key_blocks] == ["Basis"] + [f"P{i}" for i in range(1, degree + 1)]
    assert all((b.slider_min, b.slider_max) == (0.0, 1.0) for b in key.key_blocks[1:])
    for frame in (1, 6, 11, 16, 21):
        t = (frame - 1) / 20
        frames.frame_set(frame)
        assert obj["t"] == pytest.approx(t, abs=1e-6)  # keyframed 0 → 1 linearly over the scene range
        vertices, polygons = world_mesh(obj)
        assert_same_points(vertices, reference_positions(addon, "BEZIER", *zip(*meshes), [t]))
        hull = hull_of_weighted_sums([m[0] for m in meshes], bernstein(degree, t))
        assert signed_volume(vertices, polygons) == pytest.approx(hull.volume, rel=VOLUME_RTOL)


def test_bezier_endpoints_are_the_first_and_last_controls(frames):
    controls, obj = make_bezier(2)
    for frame, control in ((1, controls[0]), (21, controls[-1])):
        frames.frame_set(frame)
        assert signed_volume(*world_mesh(obj)) == pytest.approx(signed_volume(*world_mesh(control)),
                                                                rel=VOLUME_RTOL)


@pytest.mark.parametrize("u, v", [(0, 0), (0, 1), (1, 0), (1, 1), (0.5, 0.5), (0.25, 0.75), (0.9, 0.2)])
def test_patch_evaluated_mesh_matches_pipcore_and_hull_of_sums(addon, u, v):
    controls, obj = make_patch()
    meshes = [world_mesh(c) for c in controls]
    set_parameters(obj, u=u, v=v)
    vertices, polygons = world_mesh(obj)
    assert_same_points(vertices, reference_positions(addon, "PATCH", *zip(*meshes), [u, v]))
    hull = hull_of_weighted_sums([m[0] for m in meshes], bilinear(u, v))
    assert signed_volume(vertices, polygons) == pytest.approx(hull.volume, rel=VOLUME_RTOL)


def test_patch_keys_and_default_animation(frames):
    controls, obj = make_patch()
    assert [c.shape for c in obj.pip.controls] == controls  # S00, S01, S10 by name, the active S11 last
    assert [b.name for b in obj.data.shape_keys.key_blocks] == ["Basis", "S(0,1)", "S(1,0)", "S(1,1)"]
    frames.frame_set(11)  # u and v both run 0 → 1: the diagonal from S(0,0) to S(1,1)
    assert (obj["u"], obj["v"]) == (pytest.approx(0.5), pytest.approx(0.5))


def test_drivers_are_simple_expressions_and_play_with_auto_run_off(frames):
    preferences = bpy.context.preferences.filepaths
    before = preferences.use_scripts_auto_execute
    preferences.use_scripts_auto_execute = False
    try:
        _, obj = make_bezier(3)
        drivers = drivers_of(obj)
        assert sorted(drivers) == ["P1", "P2", "P3"]
        for driver in drivers.values():
            assert driver.type == 'SCRIPTED' and driver.is_simple_expression and driver.is_valid
            assert "**" not in driver.expression
        volumes = []
        for frame in (1, 8, 14, 21):
            frames.frame_set(frame)
            volumes.append(signed_volume(*world_mesh(obj)))
        assert len({round(v, 6) for v in volumes}) == 4  # the mesh changes with t
    finally:
        preferences.use_scripts_auto_execute = before


PLAYBACK_PROBE = """
import json, sys, bpy
from mathutils import Vector
print("ADDON LOADED:", any(name.split(".")[-1] == "pip_addon" for name in sys.modules),
      "AUTOEXEC:", bpy.context.preferences.filepaths.use_scripts_auto_execute)
scene = bpy.context.scene
obj = bpy.data.objects[sys.argv[-2]]
scene.frame_set(int(sys.argv[-1]))
evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
mesh = evaluated.to_mesh()
print("POSITIONS:", json.dumps([list(evaluated.matrix_world @ Vector(v.co)) for v in mesh.vertices]))
"""


def test_saved_file_plays_without_addon_and_python(frames, tmp_path):
    _, obj = make_bezier(2)
    frames.frame_set(7)
    expected = world_mesh(obj)[0]
    frames.frame_set(1)
    blend = tmp_path / "bezier.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    command = [bpy.app.binary_path, "-b", "--factory-startup", "--disable-autoexec", "--python-exit-code", "1",
               str(blend), "--python-expr", PLAYBACK_PROBE, "--", obj.name, "7"]
    finished = subprocess.run(command, env=env_without_addon(), capture_output=True, text=True, timeout=120)
    assert finished.returncode == 0, finished.stderr[-2000:]
    assert "ADDON LOADED: False AUTOEXEC: False" in finished.stdout
    line = next(line for line in finished.stdout.splitlines() if line.startswith("POSITIONS:"))
    played = np.array(json.loads(line[len("POSITIONS:"):]))
    np.testing.assert_allclose(played, expected, atol=POSITION_ATOL)
    assert np.abs(played - world_mesh(obj)[0]).max() > 0.01  # frame 7 differs from frame 1: the drivers ran


def positions_at(scene, obj, frames_to_check):
    """The evaluated world vertices of obj at each frame, stacked."""
    result = []
    for frame in frames_to_check:
        scene.frame_set(frame)
        result.append(world_mesh(obj)[0])
    return np.array(result)


def test_bake_reproduces_driven_positions_and_unbake_restores_drivers(frames):
    _, obj = make_bezier(3)
    checked = (1, 4, 9, 13, 20, 21)
    driven = positions_at(frames, obj, checked)
    assert bpy.ops.pip.bake_weights('EXEC_DEFAULT', True) == {'FINISHED'}
    assert obj.pip.baked and not drivers_of(obj)
    for name in ("P1", "P2", "P3"):
        fcurve = compat().find_fcurve(obj.data.shape_keys.animation_data, f'key_blocks["{name}"].value')
        assert [p.co[0] for p in fcurve.keyframe_points] == list(range(1, 22))  # every frame of the range
    np.testing.assert_allclose(positions_at(frames, obj, checked), driven, atol=POSITION_ATOL)
    assert not bpy.ops.pip.bake_weights.poll()  # already baked
    assert bpy.ops.pip.unbake_weights('EXEC_DEFAULT', True) == {'FINISHED'}
    assert not obj.pip.baked and sorted(drivers_of(obj)) == ["P1", "P2", "P3"]
    assert obj.data.shape_keys.animation_data.action is None  # only the bake's curves were there
    np.testing.assert_allclose(positions_at(frames, obj, checked), driven, atol=POSITION_ATOL)


def test_rebuild_of_a_baked_pip_stays_baked_and_follows_the_controls(frames):
    controls, obj = make_bezier(2)
    bpy.ops.pip.bake_weights()
    controls[1].scale = (2.0, 2.0, 2.0)
    assert bpy.ops.pip.rebuild('EXEC_DEFAULT', True) == {'FINISHED'}
    assert obj.pip.baked and not drivers_of(obj)
    frames.frame_set(11)
    hull = hull_of_weighted_sums([world_mesh(c)[0] for c in controls], bernstein(2, 0.5))
    assert signed_volume(*world_mesh(obj)) == pytest.approx(hull.volume, rel=VOLUME_RTOL)


@pytest.mark.parametrize("degree", [2, 3])
def test_gltf_of_baked_bezier_has_morph_targets_and_weights(frames, tmp_path, degree):
    _, obj = make_bezier(degree)
    bpy.ops.pip.bake_weights()
    select([obj], obj)
    path = tmp_path / "bezier.glb"
    compat().export_gltf(path, export_format='GLB', use_selection=True, export_morph=True,
                         export_animations=True)
    gltf = read_glb_json(path)
    assert len(gltf["meshes"]) == 1
    primitives = gltf["meshes"][0]["primitives"]
    assert primitives and all(len(p["targets"]) == degree for p in primitives)  # k - 1 morph targets
    channels = [c for animation in gltf["animations"] for c in animation["channels"]]
    weights = [c for c in channels if c["target"]["path"] == "weights"]
    assert weights
    sampler = next(a["samplers"][c["sampler"]] for a in gltf["animations"] for c in a["channels"] if c in weights)
    assert gltf["accessors"][sampler["output"]]["count"] >= degree * 21  # k - 1 weights at every frame


def test_control_list_reorders_and_live_update_rebuilds(addon, frames):
    live = addon_part("live")
    controls, obj = make_bezier(2)
    live.flush()
    settings = obj.pip
    settings.control_index = 0
    assert bpy.ops.pip.control_move('EXEC_DEFAULT', True, direction="DOWN") == {'FINISHED'}
    assert [c.shape for c in settings.controls] == [controls[1], controls[0], controls[2]]
    assert live.flush() == [obj.name]
    frames.frame_set(1)  # t = 0: the new first control
    assert signed_volume(*world_mesh(obj)) == pytest.approx(signed_volume(*world_mesh(controls[1])),
                                                            rel=VOLUME_RTOL)
    controls[2].scale = (0.5, 0.5, 2.0)  # an edit of a control is followed too
    bpy.context.view_layer.update()
    assert live.pending() == {obj.name} and live.flush() == [obj.name]
    hull = hull_of_weighted_sums([world_mesh(controls[i])[0] for i in (1, 0, 2)], bernstein(2, 0.5))
    assert obj.pip.stat_mid_volume == pytest.approx(hull.volume, rel=VOLUME_RTOL)


def test_control_list_add_and_remove_change_the_degree(frames):
    controls, obj = make_bezier(2)
    extra = add_primitive("cylinder", "Extra", location=(0, -3, 0))
    select([obj, extra], obj)
    obj.pip.control_index = 2
    assert bpy.ops.pip.control_add('EXEC_DEFAULT', True) == {'FINISHED'}
    assert [c.shape for c in obj.pip.controls] == controls + [extra]
    assert bpy.ops.pip.rebuild('EXEC_DEFAULT', True) == {'FINISHED'}
    assert len(obj.data.shape_keys.key_blocks) == 4 and sorted(drivers_of(obj)) == ["P1", "P2", "P3"]
    obj.pip.control_index = 0
    assert bpy.ops.pip.control_remove('EXEC_DEFAULT', True) == {'FINISHED'}
    assert bpy.ops.pip.rebuild('EXEC_DEFAULT', True) == {'FINISHED'}
    assert len(obj.data.shape_keys.key_blocks) == 3
    frames.frame_set(1)
    assert signed_volume(*world_mesh(obj)) == pytest.approx(signed_volume(*world_mesh(controls[1])),
                                                            rel=VOLUME_RTOL)


def test_rebuild_keeps_the_users_keyframes_on_t(frames):
    controls, obj = make_bezier(2)
    fcurve = compat().find_fcurve(obj.animation_data, '["t"]')
    fcurve.keyframe_points[1].co = (11.0, 1.0)  # the animator makes the morph twice as fast
    fcurve.keyframe_points[1].handle_left = fcurve.keyframe_points[1].handle_right = (11.0, 1.0)
    controls[0].location.x -= 1.0
    assert bpy.ops.pip.rebuild('EXEC_DEFAULT', True) == {'FINISHED'}
    frames.frame_set(11)
    assert obj["t"] == pytest.approx(1.0)
    assert signed_volume(*world_mesh(obj)) == pytest.approx(signed_volume(*world_mesh(controls[2])),
                                                            rel=VOLUME_RTOL)


def test_selection_order_is_by_name_with_the_active_one_last():
    shapes = [add_primitive("cube", name, location=(3 * i, 0, 0)) for i, name in enumerate("DBCA")]
    select(shapes, shapes[1])  # B active
    assert bpy.ops.pip.bezier('EXEC_DEFAULT', True) == {'FINISHED'}
    assert [c.shape.name for c in bpy.context.active_object.pip.controls] == ["A", "C", "D", "B"]
    assert all(shape.hide_get() and shape.hide_render for shape in shapes)


def test_materials_follow_the_first_shape_that_gives_a_face(frames):
    controls = bezier_controls(2)
    colours = []
    for control, name in zip(controls, ("Red", "Green", "Blue")):
        material = bpy.data.materials.new(name)
        control.data.materials.append(material)
        colours.append(material)
    select(controls, controls[-1])
    assert bpy.ops.pip.bezier('EXEC_DEFAULT', True) == {'FINISHED'}
    obj = bpy.context.active_object
    mesh = obj.data
    assert list(mesh.materials) == colours
    dims = np.array([[item.value for item in mesh.attributes[f"pip_dim_{i}"].data] for i in range(3)]).T
    shape = np.array([item.value for item in mesh.attributes["pip_shape"].data])
    for row, chosen in zip(dims, shape):  # the documented rule, written out again
        expected = next((i for i in range(3) if row[i] == 2), next((i for i in range(3) if row[i] == 1), 0))
        assert chosen == expected
    assert np.array_equal([p.material_index for p in mesh.polygons], shape)  # one slot per control here
    # Independent check: faces parallel to a face of the cube (control 0) are red.
    frames.frame_set(11)
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    cube_normals = np.array([tuple(controls[0].matrix_world.to_3x3() @ p.normal) for p in controls[0].data.polygons])
    cube_normals /= np.linalg.norm(cube_normals, axis=1, keepdims=True)
    for polygon in evaluated.polygons:
        if (cube_normals @ np.array(polygon.normal)).max() > 1 - 1e-5:
            assert polygon.material_index == 0


@pytest.mark.parametrize("operator, count, message", [
    ("bezier", 1, r"Select at least two mesh objects.*\(1 selected\)"),
    ("patch", 3, r"Select exactly four mesh objects.*\(3 selected\)"),
])
def test_too_few_objects_fail_poll(operator, count, message):
    shapes = [add_primitive("cube", f"C{i}", location=(3 * i, 0, 0)) for i in range(count)]
    select(shapes, shapes[-1])
    assert not getattr(bpy.ops.pip, operator).poll()
    with pytest.raises(RuntimeError, match=message):
        getattr(bpy.ops.pip, operator)('EXEC_DEFAULT', True)
    assert len(bpy.data.objects) == count


def test_bad_control_is_reported_not_raised():
    cube, cone = add_primitive("cube", "Cube", location=(-3, 0, 0)), add_primitive("cone", "Cone", location=(3, 0, 0))
    odd = open_cube("Odd")
    select([cube, odd, cone], cone)
    with pytest.raises(RuntimeError, match="Cannot create a Bézier PIP of 'Cube', 'Odd', 'Cone'.*'Odd' \\(P1\\) is "
                                           "not a valid polyhedron"):
        bpy.ops.pip.bezier('EXEC_DEFAULT', True)
    assert sorted(o.name for o in bpy.data.objects) == ["Cone", "Cube", "Odd"]
    assert not any(o.hide_get() for o in bpy.data.objects)


def support(points, directions):
    """(D,) max over points of p·d."""
    return (np.asarray(points) @ np.asarray(directions).T).max(axis=0)


def test_non_convex_bezier_is_the_direct_sum(frames):
    """A Bézier PIP whose middle control is an L (non-convex) takes the general method. At every checked frame
    its support function in 300 directions is Σ Bᵢ(t)·h_Pᵢ (support functions add for any shapes: faces missing
    on the hull, or sticking out of it, would change it), and every vertex and face centre lies in the direct
    sum (1-t)²·cube ⊕ 2t(1-t)·L ⊕ t²·cone = ∪ⱼ hull(w₀·cube ⊕ w₁·boxⱼ ⊕ w₂·cone) over the L's two boxes."""
    cube = add_primitive("cube", "P0", location=(-3, 0, 0), rotation=(0.3, 0.2, 0.1))
    odd = l_shape("P1")
    odd.location = (0, 1, 0.5)
    cone = add_primitive("cone", "P2", location=(3, 0, 0))
    controls = [cube, odd, cone]
    select(controls, cone)
    assert bpy.ops.pip.bezier('EXEC_DEFAULT', True) == {'FINISHED'}
    obj = bpy.context.active_object
    assert [b.name for b in obj.data.shape_keys.key_blocks] == ["Basis", "P1", "P2"]
    meshes = [world_mesh(c) for c in controls]
    corners = np.array([(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    boxes = [corners * (2, 1, 1) + (0, 1, 0.5), corners + (0, 2, 0.5)]  # the L of test_errors.l_shape, moved
    directions = np.random.default_rng(3).normal(size=(300, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    for frame in (6, 11, 16):
        t = (frame - 1) / 20
        w = bernstein(2, t)
        frames.frame_set(frame)
        vertices, polygons = world_mesh(obj)
        expected = sum(wi * support(m[0], directions) for wi, m in zip(w, meshes))
        np.testing.assert_allclose(support(vertices, directions), expected, atol=POSITION_ATOL)
        hulls = [hull_of_weighted_sums([meshes[0][0], box, meshes[2][0]], w) for box in boxes]
        centres = np.array([vertices[list(p)].mean(axis=0) for p in polygons])
        points = np.vstack([vertices, centres])
        depth = np.min([(points @ h.equations[:, :3].T + h.equations[:, 3]).max(axis=1) for h in hulls], axis=0)
        assert depth.max() < POSITION_ATOL, f"t={t}: a point {depth.max():.2e} outside the direct sum"


def test_non_convex_patch_corner_builds_and_the_convex_method_reports():
    """A patch with an L corner builds (Automatic method); asking for the Convex method names the shape and
    leaves the object as it was."""
    controls = patch_controls()
    odd = l_shape("S12")
    select(controls[:3] + [odd], odd)
    assert bpy.ops.pip.patch('EXEC_DEFAULT', True) == {'FINISHED'}
    obj = bpy.context.active_object
    faces_before = len(obj.data.polygons)
    extended = addon_part("kinds.extended")
    obj.pip.method = "convex"
    with pytest.raises(ValueError, match=r"'S12' \(S\(1,1\)\) is not convex: the Convex method needs convex"):
        extended.rebuild(obj, bpy.context.evaluated_depsgraph_get())
    assert len(obj.data.polygons) == faces_before and len(bpy.data.objects) == 6


def test_empty_control_slot_fails_rebuild_poll_and_live_update_reports(frames):
    live = addon_part("live")
    controls, obj = make_bezier(2)
    bpy.data.objects.remove(controls[1])
    with pytest.raises(RuntimeError, match="Control P1 of 'PIP_Bezier_P0_P1_P2' is empty"):
        bpy.ops.pip.rebuild('EXEC_DEFAULT', True)
    live.schedule(obj)
    assert live.flush() == [] and obj.pip.status.startswith("Live update failed: control P1 is empty")


def test_operators_are_in_the_menu_with_tooltips_undo_and_described_properties():
    operators, properties = addon_part("operators"), addon_part("properties")
    for name, cls in (("bezier", operators.PIP_OT_bezier), ("patch", operators.PIP_OT_patch),
                      ("bake_weights", operators.PIP_OT_bake_weights),
                      ("unbake_weights", operators.PIP_OT_unbake_weights),
                      ("control_add", operators.PIP_OT_control_add),
                      ("control_remove", operators.PIP_OT_control_remove),
                      ("control_move", operators.PIP_OT_control_move)):
        rna = getattr(bpy.ops.pip, name).get_rna_type()
        assert rna.description and "\n" not in rna.description and cls.bl_options == {'REGISTER', 'UNDO'}
        for prop in rna.properties:
            if prop.identifier != "rna_type":
                assert prop.name and prop.description, (name, prop.identifier)
    for prop in properties.PIP_PG_control.bl_rna.properties:
        if prop.identifier not in ("rna_type", "name"):
            assert prop.name and prop.description, prop.identifier
    menu = []
    operators.menu_func(SimpleNamespace(layout=SimpleNamespace(
        separator=lambda: None, operator=lambda idname, **_: menu.append(idname))), bpy.context)
    assert {"pip.bezier", "pip.patch"} <= set(menu)


class GridLayout(RecordingLayout):
    """RecordingLayout that also draws grids and the object's custom properties."""

    def prop(self, data, name, **kwargs):
        if name.startswith('["'):
            assert name[2:-2] in data.keys(), name
            self.shown.append(name)
        else:
            super().prop(data, name, **kwargs)

    def grid_flow(self, **_):
        return self

    def operator(self, idname, **kwargs):
        super().operator(idname, **kwargs)
        return SimpleNamespace()  # the operator's properties, which the panel may set


@pytest.mark.parametrize("kind", ["BEZIER", "PATCH"])
def test_panel_draws_controls_parameters_and_bake(kind):
    obj = make_bezier(2)[1] if kind == "BEZIER" else make_patch()[1]
    panel = bpy.types.VIEW3D_PT_pip
    shown = []
    fake = SimpleNamespace(draw_figures=panel.draw_figures, draw_control_list=panel.draw_control_list,
                           draw_patch_grid=panel.draw_patch_grid)
    fake.draw_extended = partial(panel.draw_extended, fake)
    fake.layout = GridLayout(shown)  # a real UILayout exists only while Blender draws: record instead
    panel.draw(fake, bpy.context)
    expected = ["frame_start", "easing", "method", "live_update", "pip.rebuild", "pip.bake_weights", "Exact boundary"]
    expected += ['["t"]', "controls", "pip.control_add", "pip.control_move"] if kind == "BEZIER" else \
        ['["u"]', '["v"]', "shape", "v = 0", "u = 1"]
    for name in expected:
        assert name in shown
    assert any(text.startswith("Volume at ") for text in shown)


def test_panel_of_a_non_convex_bezier_says_superset_and_shows_no_volume():
    """The faces of a superset overlap, so their volume integral is not the solid's: it is not shown."""
    odd = l_shape("P0")
    cube = add_primitive("cube", "P1", location=(-3, 0, 0))  # added last: the view layer knows both
    select([odd, cube], cube)
    assert bpy.ops.pip.bezier('EXEC_DEFAULT', True) == {'FINISHED'}
    obj = bpy.context.active_object
    assert obj.pip.stat_exact is False
    shown = []
    bpy.types.VIEW3D_PT_pip.draw_figures(GridLayout(shown), obj.pip)
    assert "Superset: has inner faces" in shown
    assert not any(text.startswith("Volume at ") for text in shown)


def test_frames_setting_retimes_the_parameters(frames):
    _, obj = make_patch()
    obj.pip.frame_end = 11
    frames.frame_set(6)
    assert (obj["u"], obj["v"]) == (pytest.approx(0.5), pytest.approx(0.5))
    obj.pip.easing = "EASE_IN_OUT"
    assert compat().find_fcurve(obj.animation_data, '["u"]').keyframe_points[0].interpolation == 'BEZIER'


def test_repicked_control_brings_its_material_slot(frames):
    controls = patch_controls()
    materials = []
    for control in controls:
        materials.append(bpy.data.materials.new(f"M{control.name}"))
        control.data.materials.append(materials[-1])
    select(controls, controls[-1])
    assert bpy.ops.pip.patch('EXEC_DEFAULT', True) == {'FINISHED'}
    obj = bpy.context.active_object
    settings = obj.pip
    settings.live_update = False
    settings.controls[0].shape, settings.controls[1].shape = controls[1], controls[0]  # swap in the grid
    assert bpy.ops.pip.rebuild('EXEC_DEFAULT', True) == {'FINISHED'}
    assert list(obj.data.materials) == materials  # found among the PIP's slots: none appended
    shape = np.array([item.value for item in obj.data.attributes["pip_shape"].data])
    slots = np.array([p.material_index for p in obj.data.polygons])
    picked = [controls[1], controls[0], controls[2], controls[3]]
    for i, control in enumerate(picked):
        assert set(slots[shape == i]) <= {materials.index(control.data.materials[0])}
    other = add_primitive("icosphere", "Other")
    other.data.materials.append(bpy.data.materials.new("New"))
    settings.controls[2].shape = other  # a shape whose material the PIP lacks: its slot is appended
    assert obj.data.materials[-1].name == "New" and settings.controls[2].material_offset == 4


def box_object(name, rotation, location):
    """A 1 × 2 × 3 box mesh object (its own data, not applied: the transform is the object's)."""
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=location, rotation=rotation)
    obj = bpy.context.active_object
    obj.name = name
    obj.scale = (1.0, 2.0, 3.0)
    return obj


def corner_set(vertices):
    """The vertices as a sorted array, rounded to float32 noise (1e-4 on coordinates of a few units)."""
    return np.array(sorted(map(tuple, np.round(vertices, 4))))


@pytest.mark.parametrize("kind", ["BEZIER", "PATCH"])
def test_aligned_extended_pip_moves_from_the_first_shape_in_place_to_the_last(frames, kind):
    """Copies of one box, turned and moved: with Principal Axes every shape is aligned onto the first, so the
    family is that box at every parameter (volume 6), and the motion puts it where each end shape is."""
    turns = [(0.0, 0.0, 0.0), (0.0, 0.0, 0.7), (0.5, 0.0, 0.2), (0.2, 0.9, -0.3)][:3 if kind == "BEZIER" else 4]
    shapes = [box_object(f"Box{i}", turn, (4.0 * i, 1.0, 0.5 * i)) for i, turn in enumerate(turns)]
    select(shapes, shapes[-1])
    operator = bpy.ops.pip.bezier if kind == "BEZIER" else bpy.ops.pip.patch
    assert operator('EXEC_DEFAULT', True, alignment="PRINCIPAL", motion="RIGID") == {'FINISHED'}
    obj = bpy.context.active_object
    assert obj.pip.alignment == "PRINCIPAL" and obj.pip.motion == "RIGID"
    first, last = FRAMES
    for frame, shape in ((first, shapes[0]), (last, shapes[-1])):
        frames.frame_set(frame)
        vertices, polygons = world_mesh(obj)
        assert abs(signed_volume(vertices, polygons) - 6.0) < 6.0 * 1e-5  # float32 vertices, one box
        expected = world_mesh(shape)[0]
        assert np.abs(corner_set(vertices) - corner_set(expected)).max() < 2e-4  # the shape in its own place
    frames.frame_set((first + last) // 2)
    vertices, polygons = world_mesh(obj)
    assert abs(signed_volume(vertices, polygons) - 6.0) < 6.0 * 1e-5
    unaligned = obj.pip
    unaligned.alignment = "NONE"  # live update rebuilds on the next timer; rebuild now
    assert bpy.ops.pip.rebuild('EXEC_DEFAULT', True) == {'FINISHED'}
    frames.frame_set((first + last) // 2)
    assert signed_volume(*world_mesh(obj)) > 6.5  # turned boxes summed: larger than one box
    assert obj.animation_data is None or not [fc for fc in compat().fcurves_of(obj.animation_data)
                                             if fc.data_path == "location"]


def test_bezier_of_multi_part_shapes_pairs_their_parts(frames):
    """P0 and P2 are two cubes each (joined), P1 one cube near the first: a Bézier PIP pairs the parts, so it
    starts as P0 and ends as P2 exactly (both parts), and at t = ½ the far part has shrunk to half its size."""
    def two_cubes(name):
        near = add_primitive("cube", f"{name}a", location=(0, 0, 0))
        far = add_primitive("cube", f"{name}b", location=(12, 0, 0))
        return join([near, far], name)

    p0 = two_cubes("Q0")
    p1 = add_primitive("cube", "Q1", location=(0.5, 0, 0), scale=(2.0, 2.0, 2.0))
    p2 = two_cubes("Q2")
    select([p0, p1, p2], p2)
    assert bpy.ops.pip.bezier('EXEC_DEFAULT', True) == {'FINISHED'}
    obj = bpy.context.active_object
    assert tuple(obj.pip.stat_parts) == (2, 2) and obj.pip.stat_exact
    first, last = FRAMES
    for frame, shape in ((first, p0), (last, p2)):
        frames.frame_set(frame)
        assert abs(signed_volume(*world_mesh(obj)) - 16.0) < 16.0 * 1e-5  # two cubes of edge 2
    frames.frame_set((first + last) // 2)
    # near: ¼·2 + ½·4 + ¼·2 = edge 3; far: ¼·2 + ½·0 + ¼·2 = edge 1 (the middle control is a point for it)
    assert abs(signed_volume(*world_mesh(obj)) - (27.0 + 1.0)) < 28.0 * 1e-5
