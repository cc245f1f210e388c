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
    fac = next(node for node in material.node_tree.nodes if node.bl_idname == "ShaderNodeMixRGB").inputs["Fac"]
    assert fac.default_value == pytest.approx(0.5)
