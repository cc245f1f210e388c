"""Smoke test of examples/fig11_patch.py: the 3 × 3 grid of the patch and a .blend that plays its tour."""
import os
import subprocess
from pathlib import Path

import bpy
import numpy as np
import pytest

from helpers import foreground, signed_volume, world_mesh
from test_extended import VOLUME_RTOL, bilinear, hull_of_weighted_sums

SCRIPT = Path(__file__).resolve().parent.parent / "examples" / "fig11_patch.py"
CELL, BORDER = 200, 2  # the example's cell size and grid lines
CORNERS = {(0, 0): "Tetrahedron", (0, 2): "Block", (2, 0): "Prism", (2, 2): "Cylinder"}  # (row u, column v)


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """Run the example once in a second Blender; returns its output folder."""
    out = tmp_path_factory.mktemp("fig11")
    command = [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
               "--python", str(SCRIPT), "--", str(out)]
    finished = subprocess.run(command, env=os.environ.copy(), capture_output=True, text=True, timeout=600)
    assert finished.returncode == 0, finished.stdout[-2000:] + finished.stderr[-2000:]
    return out


def cell_masks(path):
    """Foreground masks of the nine cells as masks[row][column], row 0 (u = 0) at the top."""
    image = bpy.data.images.load(str(path))
    width, height = image.size
    assert (width, height) == (3 * CELL + 4 * BORDER,) * 2
    pixels = np.empty(len(image.pixels), dtype=np.float32)
    image.pixels.foreach_get(pixels)
    pixels = pixels.reshape(height, width, 4)[::-1]  # Blender's rows run bottom-up: put the top first
    starts = [BORDER + i * (CELL + BORDER) for i in range(3)]
    return [[foreground(pixels[r:r + CELL, c:c + CELL]) for c in starts] for r in starts]


def test_grid_shows_nine_shapes_with_four_distinct_corners(made):
    masks = cell_masks(made / "fig11_patch.png")
    assert all(0.03 < mask.mean() < 0.6 for row in masks for mask in row)  # a framed shape in every cell
    corners = [masks[r][c] for r, c in CORNERS]
    for i in range(4):
        for j in range(i):
            union = np.logical_or(corners[i], corners[j]).sum()
            assert np.logical_xor(corners[i], corners[j]).sum() > 0.15 * union  # four different silhouettes


def test_blend_tours_the_grid_and_corners_are_the_shapes(made):
    bpy.ops.wm.open_mainfile(filepath=str(made / "fig11_patch.blend"))
    scene = bpy.context.scene
    patch = next(obj for obj in bpy.data.objects if obj.pip.is_pip)
    assert patch.pip.kind == "PATCH"
    assert [c.shape.name for c in patch.pip.controls] == ["Tetrahedron", "Block", "Prism", "Cylinder"]
    shapes = [world_mesh(c.shape) for c in patch.pip.controls]
    tour = [(u, v) for row, u in enumerate((0.0, 0.5, 1.0))
            for v in ((0.0, 0.5, 1.0) if row % 2 == 0 else (1.0, 0.5, 0.0))]
    for j, (u, v) in enumerate(tour):
        scene.frame_set(1 + 10 * j)
        assert (patch["u"], patch["v"]) == (pytest.approx(u), pytest.approx(v))
        expected = hull_of_weighted_sums([m[0] for m in shapes], bilinear(u, v)).volume
        assert signed_volume(*world_mesh(patch)) == pytest.approx(expected, rel=VOLUME_RTOL)
    scene.frame_set(1 + 10 * 8)  # the tour ends at S(1,1): the cylinder itself
    assert signed_volume(*world_mesh(patch)) == pytest.approx(signed_volume(*shapes[3]), rel=VOLUME_RTOL)
