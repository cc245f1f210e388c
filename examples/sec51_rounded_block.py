"""Section 5.1 of Kaul & Rossignac: a block ⊕ a finely tessellated ball is a rounded block.

    blender -b --factory-startup --python-exit-code 1 --python examples/sec51_rounded_block.py -- [OUT_DIR]

A = a 2.4×1.4×0.8 block, B = a Blender icosphere of 3 subdivisions (320 triangles, radius 0.8), one Create PIP.
C(t) = (1-t)·block ⊕ t·ball is the block scaled by 1-t with every edge and corner rounded by radius 0.8·t:
the rounding grows with t until the block has shrunk to a point and only the ball is left.
Writes OUT_DIR/sec51_rounded_block.blend and OUT_DIR/sec51_rounded_block.png (t = 0, 0.25, 0.5, 0.75, 1).
Default OUT_DIR: ./out/.
"""
import sys
from pathlib import Path

import bpy
from mathutils import Vector

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402

NAME = "sec51_rounded_block"
BLOCK_SIZE = (2.4, 1.4, 0.8)
BALL_RADIUS, BALL_SUBDIVISIONS = 0.8, 3
GOLD, TEAL = (0.45, 0.25, 0.04, 1.0), (0.03, 0.30, 0.28, 1.0)  # linear RGBA
PANEL_WIDTH, PANEL_HEIGHT = 320, 240


def main(out_dir):
    """Block, ball, their PIP, camera and light; the .blend and the strip."""
    scene = common.fresh_scene()
    common.set_up_render(scene, PANEL_WIDTH, PANEL_HEIGHT)
    block = common.primitive(bpy.ops.mesh.primitive_cube_add, "Block", size=1.0, location=(0.0, 0.0, 0.4),
                             scale=BLOCK_SIZE)
    ball = common.primitive(bpy.ops.mesh.primitive_ico_sphere_add, "Ball", subdivisions=BALL_SUBDIVISIONS,
                            radius=BALL_RADIUS, location=(0.0, 0.0, BALL_RADIUS))
    pip = common.create_pip(block, ball)
    common.add_morph_material(pip, GOLD, TEAL)
    common.add_camera(scene, Vector((3.6, -4.6, 3.1)), Vector((0.0, 0.0, 0.45)), lens=60.0)
    common.add_light_and_world(scene)
    common.save_blend(out_dir / f"{NAME}.blend")
    common.render_strip(scene, out_dir / f"{NAME}.png")


if __name__ == "__main__":
    main(common.out_dir_from_argv())
