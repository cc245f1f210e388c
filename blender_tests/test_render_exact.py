"""Exact Solid in Renders (#12): final renders show a convex PIP's exact solid at each frame, and put it back
(non-convex PIPs: test_render_general.py).

What a render draws is read in a render_post handler put before the add-on's (so the solid is still there), and
checked against independent references: every edge in exactly two faces, once each way (a closed oriented
manifold), and the volume and corner count of scipy's hull of the sources' world vertices at that t. After each
render the PIP's mesh, shape keys and keyframes must be what they were, with no mesh left over.
"""
import bpy
import numpy as np
import pytest
from mathutils import Vector

from helpers import (add_primitive, addon_part, compat, directed_edges, hull_of_sums, render_rgba, signed_volume,
                     world_mesh)

VOLUME_RTOL = 1e-6  # float32 vertex storage (test_geometry's module docstring)
WIDTH, HEIGHT = 64, 48


@pytest.fixture
def api():
    return addon_part("api")


@pytest.fixture
def render_module():
    return addon_part("render")


def add_camera(scene):
    bpy.ops.object.camera_add(location=(0.5, -9.0, 3.0))
    camera = bpy.context.active_object
    camera.rotation_euler = (Vector((0.5, 0.0, 0.3)) - camera.location).to_track_quat('-Z', 'Y').to_euler()
    scene.camera = camera


@pytest.fixture
def scene(empty_scene, tmp_path):
    """Workbench at 64×48 with a camera; frames 1..101 (t = (frame - 1) / 100); output into tmp_path."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    add_camera(empty_scene)
    render = empty_scene.render
    render.engine = 'BLENDER_WORKBENCH'
    render.resolution_x, render.resolution_y, render.resolution_percentage = WIDTH, HEIGHT, 100
    render.image_settings.file_format = 'PNG'
    render.filepath = str(tmp_path / "frame_")
    return empty_scene


@pytest.fixture
def cube_to_sphere(api, scene):
    """A rotated cube → UV sphere PIP (convex), and the sources' world vertices before the PIP hides them."""
    a = add_primitive("cube", "A", location=(-1, 0, 0), rotation=(0.3, 0.2, 0.1), scale=(1.0, 0.7, 1.2))
    b = add_primitive("uvsphere", "B", location=(2, 0, 0.5))
    bpy.context.view_layer.update()
    ends = world_mesh(a)[0], world_mesh(b)[0]
    return api.create_pip(a, b), ends


def t_of(frame):
    return (frame - 1) / 100.0


class Rendered:
    """Records, for every frame rendered, what the PIP ``obj`` had as its mesh: read in a render_post handler
    that runs before the add-on's, so a swapped-in solid is still there."""

    def __init__(self, obj):
        self.obj, self.frames = obj, []

    def __call__(self, scene, depsgraph=None):
        mesh = self.obj.data
        vertices = np.array([v.co[:] for v in mesh.vertices], dtype=np.float64)
        self.frames.append({"frame": scene.frame_current, "mesh": mesh.name, "vertices": vertices,
                            "polygons": [tuple(p.vertices) for p in mesh.polygons], "meshes": len(bpy.data.meshes)})

    def __enter__(self):
        bpy.app.handlers.render_post.insert(0, self)
        return self

    def __exit__(self, *exc):
        bpy.app.handlers.render_post.remove(self)


def state(obj):
    """Everything a render must leave as it was: the object's mesh (which one, its vertices and faces), its shape
    keys (values, mutes, positions), their keyframes, and the file's meshes."""
    mesh = obj.data
    keys = mesh.shape_keys
    curves = compat().fcurves_of(keys.animation_data)
    return {
        "mesh": (mesh.name, mesh.as_pointer(), mesh.use_fake_user, mesh.users),
        "vertices": [v.co[:] for v in mesh.vertices], "polygons": [tuple(p.vertices) for p in mesh.polygons],
        "keys": [(b.name, b.value, b.mute, b.relative_key.name, [d.co[:] for d in b.data]) for b in keys.key_blocks],
        "curves": [(c.data_path, c.array_index, [(k.co[:], k.handle_left[:], k.handle_right[:], k.interpolation)
                                                 for k in c.keyframe_points]) for c in curves],
        "meshes": sorted(m.name for m in bpy.data.meshes),
        "active key": obj.active_shape_key_index,
    }


def assert_closed_manifold(polygons):
    """Every directed edge once, and its reverse once: a closed, consistently oriented 2-manifold."""
    edges = directed_edges(polygons)
    assert len(set(edges)) == len(edges)
    assert set(edges) == {(v, u) for u, v in edges}


def assert_is_the_solid_at(record, ends, t):
    """The rendered mesh is C(t): closed manifold, and scipy's hull of the sums at t has its volume and corners.
    Volumes and corner counts do not change under the PIP's rigid motion, so the mesh's own coordinates do."""
    hull = hull_of_sums(*ends, t)
    assert_closed_manifold(record["polygons"])
    assert signed_volume(record["vertices"], record["polygons"]) == pytest.approx(hull.volume, rel=VOLUME_RTOL)
    assert len(record["vertices"]) == len(hull.vertices)


def test_a_still_renders_the_exact_solid_and_puts_everything_back(cube_to_sphere, scene):
    obj, ends = cube_to_sphere
    obj.pip.exact_in_renders = True
    scene.frame_set(51)
    before = state(obj)
    with Rendered(obj) as rendered:
        bpy.ops.render.render(write_still=True)
    assert [r["frame"] for r in rendered.frames] == [51]
    record = rendered.frames[0]
    assert record["mesh"] != before["mesh"][0]  # the solid stood in for the PIP's mesh
    assert_is_the_solid_at(record, ends, t_of(51))
    assert state(obj) == before


def test_at_the_first_frame_the_collapsed_faces_are_gone(cube_to_sphere, scene):
    """At t = 0 the PIP's faces from B's features have no area; the render gets A's solid without them."""
    obj, ends = cube_to_sphere
    obj.pip.exact_in_renders = True
    scene.frame_set(1)
    before = state(obj)
    with Rendered(obj) as rendered:
        bpy.ops.render.render(write_still=True)
    record = rendered.frames[0]
    assert len(record["vertices"]) == len(ends[0]) < len(before["vertices"])
    assert_is_the_solid_at(record, ends, 0.0)
    assert state(obj) == before


def test_an_animation_renders_each_frames_own_solid(cube_to_sphere, scene):
    obj, ends = cube_to_sphere
    obj.pip.exact_in_renders = True
    scene.frame_set(1)
    scene.frame_start, scene.frame_end, scene.frame_step = 26, 76, 25
    before = state(obj)
    with Rendered(obj) as rendered:
        bpy.ops.render.render(animation=True)
    assert [r["frame"] for r in rendered.frames] == [26, 51, 76]
    for record in rendered.frames:
        assert_is_the_solid_at(record, ends, t_of(record["frame"]))
    volumes = [signed_volume(r["vertices"], r["polygons"]) for r in rendered.frames]
    assert len(set(np.round(volumes, 6))) == 3  # three different solids, not one reused
    assert max(r["meshes"] for r in rendered.frames) == len(before["meshes"]) + 1  # one solid at a time
    assert state(obj) == before


def test_linked_duplicates_share_their_mesh_again_afterwards(cube_to_sphere, scene):
    """Two PIP objects on one mesh (Alt+D): each renders its solid, and the shared mesh comes back as it was."""
    obj, ends = cube_to_sphere
    twin = obj.copy()
    scene.collection.objects.link(twin)
    twin.location.x += 5.0
    obj.pip.exact_in_renders = twin.pip.exact_in_renders = True
    scene.frame_set(51)
    before = state(obj)
    with Rendered(obj) as rendered, Rendered(twin) as twin_rendered:
        bpy.ops.render.render(write_still=True)
    assert rendered.frames[0]["mesh"] != twin_rendered.frames[0]["mesh"] != before["mesh"][0]
    assert_is_the_solid_at(twin_rendered.frames[0], ends, t_of(51))
    assert state(obj) == state(twin) == before


def test_a_pip_whose_solid_cannot_be_made_renders_as_it_is_and_the_others_still_swap(cube_to_sphere, scene,
                                                                                      render_module):
    obj, ends = cube_to_sphere
    broken = obj.copy()
    broken.data = obj.data.copy()
    broken.data.attributes.remove(broken.data.attributes["pip_dim_0"])  # as a mesh from an older version
    scene.collection.objects.link(broken)
    obj.pip.exact_in_renders = broken.pip.exact_in_renders = True
    scene.frame_set(51)
    before, broken_before = state(obj), state(broken)
    count = len(render_module.reports())
    with Rendered(obj) as rendered, Rendered(broken) as broken_rendered:
        bpy.ops.render.render(write_still=True)
    assert broken_rendered.frames[0]["mesh"] == broken_before["mesh"][0]
    assert_is_the_solid_at(rendered.frames[0], ends, t_of(51))
    new = render_module.reports()[count:]
    assert len(new) == 1 and f"'{broken.name}' is rendered as it is" in new[0] and "rebuild it" in new[0]
    assert state(obj) == before and state(broken) == broken_before


def test_option_off_swaps_nothing(cube_to_sphere, scene):
    obj, _ = cube_to_sphere
    assert not obj.pip.exact_in_renders  # off by default
    scene.frame_set(51)
    before = state(obj)
    with Rendered(obj) as rendered:
        bpy.ops.render.render(write_still=True)
    assert [(r["mesh"], r["meshes"]) for r in rendered.frames] == [(before["mesh"][0], len(before["meshes"]))]
    assert state(obj) == before


def test_the_viewport_never_gets_the_solid(cube_to_sphere, scene):
    """Frame changes outside a render (playback, scrubbing) leave the PIP's animated mesh alone."""
    obj, _ = cube_to_sphere
    obj.pip.exact_in_renders = True
    scene.frame_set(51)
    before = state(obj)
    for frame in (26, 76, 1, 51):
        scene.frame_set(frame)
        assert obj.data.name == before["mesh"][0]
    assert state(obj) == before


def call_handlers(name, scene):
    """Call what Blender calls at the event ``name`` (render_cancel: Esc during a render), as it calls them."""
    for handler in list(getattr(bpy.app.handlers, name)):
        handler(scene, None)


def test_a_cancelled_render_puts_everything_back(cube_to_sphere, scene, render_module):
    """Blender calls render_cancel (and no render_post) when a render is stopped; the cancel comes here in the
    middle of the frame, after the solid was swapped in, which is the hardest moment."""
    obj, _ = cube_to_sphere
    obj.pip.exact_in_renders = True
    scene.frame_set(51)
    before = state(obj)
    seen = []

    def cancel_now(scene, depsgraph=None):
        seen.append(render_module.swapped())
        call_handlers("render_cancel", scene)
        seen.append(render_module.swapped())
        seen.append(state(obj) == before)
    bpy.app.handlers.frame_change_post.append(cancel_now)
    try:
        with Rendered(obj) as rendered:
            bpy.ops.render.render(write_still=True)
    finally:
        bpy.app.handlers.frame_change_post.remove(cancel_now)
    assert seen[:3] == [[obj.name], [], True]
    assert rendered.frames[0]["mesh"] == before["mesh"][0]
    assert state(obj) == before


def test_a_render_that_ends_without_telling_is_undone_at_the_next_frame_change(cube_to_sphere, scene,
                                                                               render_module):
    """A render that fails may call neither render_post nor render_cancel; the next frame change puts back."""
    obj, _ = cube_to_sphere
    obj.pip.exact_in_renders = True
    scene.frame_set(51)
    before = state(obj)
    post = [h for h in bpy.app.handlers.render_post if h is render_module.on_render_post]
    ends = [h for h in bpy.app.handlers.render_complete if h is render_module.on_render_end]
    for handler in post:
        bpy.app.handlers.render_post.remove(handler)
    for handler in ends:
        bpy.app.handlers.render_complete.remove(handler)
    try:
        bpy.ops.render.render(write_still=True)
        assert render_module.swapped() == [obj.name]  # what a failed render leaves behind
        render_module._rendering[0] = False  # what render_complete would have cleared
    finally:
        bpy.app.handlers.render_post.extend(post)
        bpy.app.handlers.render_complete.extend(ends)
    scene.frame_set(52)
    scene.frame_set(51)
    assert render_module.swapped() == []
    assert state(obj) == before


def test_a_file_saved_during_a_render_holds_the_pips_own_mesh(cube_to_sphere, scene, tmp_path, render_module):
    obj, _ = cube_to_sphere
    obj.pip.exact_in_renders = True
    scene.frame_set(51)
    before = state(obj)
    path = tmp_path / "during.blend"

    def save_now(scene, depsgraph=None):
        if render_module.swapped():
            bpy.ops.wm.save_as_mainfile(filepath=str(path), copy=True, check_existing=False)
    bpy.app.handlers.frame_change_post.append(save_now)
    try:
        with Rendered(obj) as rendered:
            bpy.ops.render.render(write_still=True)
    finally:
        bpy.app.handlers.frame_change_post.remove(save_now)
    assert rendered.frames[0]["mesh"] != before["mesh"][0]  # the render still got the solid after the save
    assert state(obj) == before
    with bpy.data.libraries.load(str(path)) as (data_from, data_to):
        saved_meshes = list(data_from.meshes)
        data_to.objects = [obj.name]
    saved = data_to.objects[0]
    assert sorted(saved_meshes) == before["meshes"]  # the file's own meshes, no solid
    assert len(saved.data.vertices) == len(before["vertices"]) and saved.data.shape_keys is not None


@pytest.fixture
def torus_to_cube(api, scene):
    bpy.ops.mesh.primitive_torus_add(major_segments=12, minor_segments=6)
    a = bpy.context.active_object
    b = add_primitive("cube", "Cube", location=(3, 0, 0))
    return api.create_pip(a, b)


def test_turning_it_on_locks_the_interface(cube_to_sphere, scene):
    """Blender asks for Lock Interface when render handlers change data (bpy.app.handlers, "Note on Altering
    Data"); the option turns it on, through the UI's property update."""
    obj, _ = cube_to_sphere
    scene.render.use_lock_interface = False
    obj.pip.exact_in_renders = True
    assert scene.render.use_lock_interface


def xray_render(scene, path):
    """A Workbench X-ray render (see-through faces, so inner faces show) as (H, W, 3) floats."""
    scene.display.shading.show_xray = True
    scene.display.shading.xray_alpha = 0.5
    return render_rgba(scene, path)[..., :3]


def test_the_render_is_apply_at_frames_solid(api, cube_to_sphere, scene, tmp_path):
    """Seen through (X-ray), the option's render at the first frame equals Apply at Frame's mesh rendered alone:
    what the engine drew is the solid itself, drawn the same way (materials, normals)."""
    obj, _ = cube_to_sphere
    scene.frame_set(1)
    render_equals_applied(api, obj, scene, 1, tmp_path)


def render_equals_applied(api, obj, scene, frame, tmp_path):
    """With the option on, obj's X-ray render at ``frame`` equals its Apply at Frame mesh rendered alone (and
    shows something); returns that render."""
    obj.pip.exact_in_renders = True
    exact = xray_render(scene, tmp_path / "exact.png")
    api.apply_at_frame(obj, frame)
    obj.hide_render = True
    applied = xray_render(scene, tmp_path / "applied.png")
    assert (np.abs(exact - applied).max(axis=2) > 3 / 255).mean() == 0  # 8-bit PNG steps
    assert (np.abs(exact - exact[0, 0]).max(axis=2) > 3 / 255).mean() > 0.02  # and it drew something
    return exact


def draw_panel():
    """What the PIP tab shows for the active object (drawn into a recording stand-in for UILayout)."""
    from types import SimpleNamespace
    from test_settings import RecordingLayout
    shown = []
    panel = bpy.types.VIEW3D_PT_pip
    panel.draw(SimpleNamespace(layout=RecordingLayout(shown), draw_pairs=panel.draw_pairs,
                               draw_figures=panel.draw_figures), bpy.context)
    return shown


def test_the_panel_shows_the_option_and_warns_for_a_non_convex_pip(cube_to_sphere, torus_to_cube):
    convex, _ = cube_to_sphere
    for obj in (convex, torus_to_cube):
        obj.pip.exact_in_renders = True
    bpy.context.view_layer.objects.active = convex
    shown = draw_panel()
    assert "exact_in_renders" in shown and "Not convex: renders keep" not in shown
    bpy.context.view_layer.objects.active = torus_to_cube
    shown = draw_panel()
    assert "exact_in_renders" in shown and "Not convex: slower," in shown


def test_the_option_says_what_it_does_for_each_kind(api, cube_to_sphere, torus_to_cube):
    """A non-convex PIP of any kind gets its solid, slower (a Bézier PIP's too, since #12's k-shape solids)."""
    from test_settings import RecordingLayout
    bezier = api.create_bezier_pip([torus_to_cube.pip.source_a, torus_to_cube.pip.source_b])
    shown = {}
    for obj in (cube_to_sphere[0], torus_to_cube, bezier):
        obj.pip.exact_in_renders = True
        shown[obj.name] = []
        addon_part("panels").draw_render_option(RecordingLayout(shown[obj.name]), obj.pip)
    warnings = [[s for s in shown[obj.name] if s.startswith("Not convex")]
                for obj in (cube_to_sphere[0], torus_to_cube, bezier)]
    assert warnings == [[], ["Not convex: slower,"], ["Not convex: slower,"]]
