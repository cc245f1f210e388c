"""Smoke test: the examples run headless in a fresh Blender and write what they promise."""
import os
import subprocess
from pathlib import Path

import bpy
import numpy as np
import pytest

from helpers import foreground

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
PANELS = 5  # the strip shows t = 0, 0.25, 0.5, 0.75, 1
#: The interpreter Debian's Blender runs on: the glTF check script runs outside Blender, with PIL.
SYSTEM_PYTHON = "/usr/bin/python3"


def run_example(script, out_dir):
    """Run an example script in a second Blender (same environment, so it finds the same add-on)."""
    command = [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
               "--python", str(EXAMPLES / script), "--", str(out_dir)]
    return subprocess.run(command, env=os.environ.copy(), capture_output=True, text=True, timeout=600)


def test_fig5_writes_blend_and_strip(tmp_path):
    finished = run_example("fig5_block_to_cone.py", tmp_path)
    assert finished.returncode == 0, finished.stdout[-2000:] + finished.stderr[-2000:]
    blend, strip = tmp_path / "fig5_block_to_cone.blend", tmp_path / "fig5_block_to_cone.png"
    assert_strip_shows_morph(strip)
    assert_blend_plays_morph(blend)


def assert_strip_shows_morph(strip):
    """Five panels, each showing a shape, the first (block) unlike the last (cone)."""
    image = bpy.data.images.load(str(strip))
    width, height = image.size
    pixels = np.empty(len(image.pixels), dtype=np.float32)
    image.pixels.foreach_get(pixels)
    panels = np.split(pixels.reshape(height, width, 4), PANELS, axis=1)
    masks = [foreground(panel) for panel in panels]
    assert all(mask.mean() > 0.02 for mask in masks)  # every panel shows a shape, not just the background
    first, last = masks[0], masks[-1]
    assert np.logical_xor(first, last).sum() > 0.3 * np.logical_or(first, last).sum()  # block ≠ cone


def assert_blend_plays_morph(blend):
    """The saved file holds the PIP and its hidden sources; at the middle frame t = 0.5 and so is the colour."""
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    scene = bpy.context.scene
    pip = bpy.data.objects["PIP_Block_Cone"]
    assert bpy.data.objects["Block"].hide_render and bpy.data.objects["Cone"].hide_render
    scene.frame_set((scene.frame_start + scene.frame_end) // 2)
    assert pip.data.shape_keys.key_blocks["PIP"].value == pytest.approx(0.5)
    material = pip.data.materials[0]
    driver = material.node_tree.animation_data.drivers[0].driver
    assert driver.is_simple_expression  # evaluated without Python: plays with auto-run off
    mix = next(node for node in material.node_tree.nodes if node.bl_idname == "ShaderNodeMix")
    fac = next(socket for socket in mix.inputs if socket.identifier == "Factor_Float")
    assert fac.default_value == pytest.approx(0.5)


def run_figure(script, tmp_path):
    """Run examples/<script>.py into tmp_path, check its strip; returns the path of its .blend."""
    finished = run_example(f"{script}.py", tmp_path)
    assert finished.returncode == 0, finished.stdout[-2000:] + finished.stderr[-2000:]
    assert_strip_shows_morph(tmp_path / f"{script}.png")
    return tmp_path / f"{script}.blend"


def open_at_half(blend):
    """Open the saved example at its middle frame (t = 0.5); returns the scene."""
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    scene = bpy.context.scene
    scene.frame_set((scene.frame_start + scene.frame_end) // 2)
    return scene


def strip_rows(strip, rows=2):
    """The strip's foreground masks as rows[r][panel] (row 0 at the top)."""
    image = bpy.data.images.load(str(strip))
    width, height = image.size
    pixels = np.empty(len(image.pixels), dtype=np.float32)
    image.pixels.foreach_get(pixels)
    bands = np.split(pixels.reshape(height, width, 4), rows, axis=0)[::-1]  # Blender's rows run bottom-up
    return [[foreground(panel) for panel in np.split(band, PANELS, axis=1)] for band in bands]


def test_fig2_minkowski_row_differs_from_union_row(tmp_path):
    blend = run_figure("fig2_square_triangle", tmp_path)
    pip_row, union_row = strip_rows(tmp_path / "fig2_square_triangle.png")
    middle_pip, middle_union = pip_row[2], union_row[2]
    # at t = 0.5 the sum is a big pentagon, the union a small square under a small triangle: far apart
    assert middle_pip.sum() > 2.0 * middle_union.sum()
    scene = open_at_half(blend)
    assert bpy.data.objects["PIP_Square_Triangle"].data.shape_keys.key_blocks["PIP"].value == pytest.approx(0.5)
    for name in ("Union square", "Union triangle"):
        assert tuple(bpy.data.objects[name].scale)[:2] == pytest.approx((0.5, 0.5))
    assert scene.camera.data.type == 'ORTHO'


def test_fig9_10_motion_keeps_the_middle_thin(tmp_path):
    blend = run_figure("fig9_10_block_cone_motion", tmp_path)
    open_at_half(blend)
    still, moving = bpy.data.objects["PIP_Block_Cone"], bpy.data.objects["PIP_Block moved_Cone moved"]
    assert moving.pip.alignment == 'PRINCIPAL' and still.pip.alignment == 'NONE'
    assert moving.pip.stat_mid_volume < 0.7 * still.pip.stat_mid_volume  # measured 0.53: figure 10 is thinner
    np.testing.assert_allclose(np.array(still.matrix_world), np.eye(4))
    assert not np.allclose(np.array(moving.matrix_world)[:3, :3], np.eye(3), atol=1e-3)  # turning at t = 0.5


def test_sec51_rounded_block_has_the_ball_faces(tmp_path):
    blend = run_figure("sec51_rounded_block", tmp_path)
    open_at_half(blend)
    pip = bpy.data.objects["PIP_Block_Ball"]
    assert pip.pip.stat_faces > len(bpy.data.objects["Ball"].data.polygons)  # every ball face, plus the block's


def test_fig1_pairs_the_parts_of_lamp_and_clock(tmp_path):
    blend = run_figure("fig1_lamp_clock", tmp_path)
    open_at_half(blend)
    pip = bpy.data.objects["PIP_Lamp_Clock"]
    assert tuple(pip.pip.stat_parts) == (3, 5)
    assert len(pip.pip.pairs) == 5 and sum(1 for p in pip.pip.pairs if p.part_a == -1) == 2


def test_fig7_tori(tmp_path):
    blend = run_figure("fig7_tori", tmp_path)
    open_at_half(blend)
    assert not bpy.data.objects["PIP_Torus A_Torus B"].pip.stat_exact  # general method: a superset of faces


def test_bezier_torus_is_a_general_bezier_pip(tmp_path):
    blend = run_figure("bezier_torus", tmp_path)
    open_at_half(blend)
    obj = bpy.data.objects["PIP_Bezier_P0 Block_P1 Torus_P2 Cone"]
    assert obj.pip.kind == "BEZIER" and not obj.pip.stat_exact
    keys = obj.data.shape_keys.key_blocks
    assert [k.name for k in keys] == ["Basis", "P1", "P2"]
    assert (keys[1].value, keys[2].value) == (pytest.approx(0.5), pytest.approx(0.25))  # 2t(1-t), t² at ½


def test_xray_exact_shows_the_inner_faces_only_before(tmp_path):
    """The torus → cube strip (docs/gallery.md): in Solid the PIP and its exact solid look alike (the inner faces
    are hidden by depth), in X-ray they differ (the PIP's inner faces show, the solid's are gone), and no panel
    has a black pixel (the solid's X-ray had a 5 × 5 px black spot, Blender's zero-area triangles of n-gons with
    straight corners, until the add-on wrote those as convex pieces: exact_solid.in_convex_pieces)."""
    finished = run_example("xray_exact.py", tmp_path)
    assert finished.returncode == 0, finished.stdout[-2000:] + finished.stderr[-2000:]
    image = bpy.data.images.load(str(tmp_path / "xray_exact.png"))
    width, height = image.size
    pixels = np.empty(len(image.pixels), dtype=np.float32)
    image.pixels.foreach_get(pixels)
    rows = pixels.reshape(height, width, 4)[::-1, :, :3]  # Blender's rows run bottom up
    header, band = 30, 28  # the labels above the columns and above each row (examples/xray_exact.py)
    panel = (height - header) // 2 - band
    before, after = (rows[header + r * (band + panel) + band:][:panel] for r in (0, 1))
    changed = [(np.abs(b - a).max(axis=2) > 8 / 255).mean()
               for b, a in zip(np.split(before, 3, axis=1), np.split(after, 3, axis=1))]
    assert changed[0] < 0.02 and changed[1] > 0.1, changed
    black = [int((panel_pixels.max(axis=2) < 12 / 255).sum()) for row in (before, after)
             for panel_pixels in np.split(row, 3, axis=1)]
    assert black == [0] * 6, black


def test_gltf_export_plays_in_a_browser(tmp_path):
    command = [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
               "--python", str(EXAMPLES / "gltf_viewer" / "export_glb.py"), "--", str(tmp_path)]
    finished = subprocess.run(command, env=os.environ.copy(), capture_output=True, text=True, timeout=600)
    assert finished.returncode == 0, finished.stdout[-2000:] + finished.stderr[-2000:]
    check = [SYSTEM_PYTHON, str(EXAMPLES / "gltf_viewer" / "check_viewer.py"), str(tmp_path / "pip.glb"),
             str(tmp_path / "screenshot.png")]
    finished = subprocess.run(check, capture_output=True, text=True, timeout=600)
    if finished.returncode == 77:
        pytest.skip(finished.stdout.strip())
    assert finished.returncode == 0, finished.stdout[-2000:] + finished.stderr[-2000:]
