"""Eevee renders of a PIP from a fixed camera: the morph is visible and its ends look exactly like A and B."""
import bpy
import numpy as np
import pytest
from mathutils import Vector

from helpers import compat
from helpers import PLACE_A, PLACE_B, add_primitive, foreground, pip_object, render_rgba, run_pip, \
    select_pair

WIDTH, HEIGHT = 160, 120
BACKGROUND = (0.02, 0.02, 0.03)  # dark linear world colour, far from the default grey material in sunlight


@pytest.fixture
def scene(empty_scene):
    """A cube → cone PIP, a camera looking at it, a sun, a flat world; Eevee at 160×120, 4 samples."""
    a = add_primitive("cube", "A", **PLACE_A)
    b = add_primitive("cone", "B", **PLACE_B)
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    add_camera(empty_scene, location=(0.0, -9.0, 3.0), target=(0.0, 0.0, 0.3))
    bpy.ops.object.light_add(type='SUN', rotation=(0.6, 0.2, 0.8))
    bpy.context.active_object.data.energy = 3.0
    empty_scene.world = bpy.data.worlds.new("Flat")
    empty_scene.world.color = BACKGROUND
    render = empty_scene.render
    compat().set_eevee(empty_scene)
    render.resolution_x, render.resolution_y, render.resolution_percentage = WIDTH, HEIGHT, 100
    render.image_settings.file_format = 'PNG'
    empty_scene.eevee.taa_render_samples = 4
    return empty_scene


def add_camera(scene, location, target):
    """A camera at location looking at target, made the scene camera."""
    bpy.ops.object.camera_add(location=location)
    camera = bpy.context.active_object
    camera.rotation_euler = (Vector(target) - Vector(location)).to_track_quat('-Z', 'Y').to_euler()
    scene.camera = camera


def test_render_of_middle_frame_shows_the_pip(scene, tmp_path):
    scene.frame_set((scene.frame_start + scene.frame_end) // 2)
    pixels = render_rgba(scene, tmp_path / "middle.png")
    assert pixels.shape == (HEIGHT, WIDTH, 4)
    covered = foreground(pixels).mean()
    assert 0.03 < covered < 0.6, covered  # visible, and framed: the border is background


@pytest.mark.parametrize("end", ["start", "end"])
def test_render_at_an_end_matches_the_source(scene, tmp_path, end):
    """At frame_start the PIP looks like A, at frame_end like B: silhouettes agree to the antialiased rim."""
    source = bpy.data.objects["A" if end == "start" else "B"]
    scene.frame_set(scene.frame_start if end == "start" else scene.frame_end)
    pip_mask = foreground(render_rgba(scene, tmp_path / "pip.png"))
    pip_object().hide_render = True
    source.hide_render = False
    for collection in source.users_collection:  # "PIP Sources", excluded from renders (#14)
        collection.hide_render = False
    source_mask = foreground(render_rgba(scene, tmp_path / "source.png"))
    union = np.logical_or(pip_mask, source_mask).sum()
    assert union > 0.03 * WIDTH * HEIGHT
    assert np.logical_xor(pip_mask, source_mask).sum() / union < 0.02  # a few rim pixels of antialiasing
