"""Figures 9 and 10 of Kaul & Rossignac: a long thin block into a long thin cone, without and with motion.

    blender -b --factory-startup --python-exit-code 1 --python examples/fig9_10_block_cone_motion.py -- [OUT_DIR]

The block lies along x, the cone along y (turned 90° from the block). Top row (figure 9): Create PIP with no
alignment: the intermediate shapes are much fatter than either operand. Bottom row (figure 10): Create PIP
with Alignment = Principal Axes and Motion = Rigid: the cone is turned onto the block, the sum is built, and
the object turns back to the cone's place while it deforms, so it stays long and thin. Both rows are the same
pair of shapes (the second copy is 30 units lower, filmed by its own camera).
Writes OUT_DIR/fig9_10_block_cone_motion.blend and OUT_DIR/fig9_10_block_cone_motion.png (5 columns
t = 0 … 1, two rows). Default OUT_DIR: ./out/.
"""
import math
import sys
from pathlib import Path

import bpy
from mathutils import Vector

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402

NAME = "fig9_10_block_cone_motion"
BLOCK_SIZE = (4.0, 0.6, 0.6)
CONE_RADIUS, CONE_LENGTH = 0.45, 4.4
ROW_OFFSET = Vector((0.0, 0.0, -30.0))  # where the second row is: far outside the first camera's view
CAMERA_FROM, CAMERA_AT = Vector((5.2, -6.8, 5.0)), Vector((0.0, 0.0, 0.0))
PANEL_WIDTH, PANEL_HEIGHT = 320, 240


def build_pair(suffix, origin):
    """A block along x and a cone along y (apex +y), both with their solid centroid at ``origin``."""
    block = common.primitive(bpy.ops.mesh.primitive_cube_add, f"Block{suffix}", size=1.0, location=origin,
                             scale=BLOCK_SIZE)
    # the cone's solid centroid is a quarter of its length above the base: shift so it sits on origin
    cone = common.primitive(bpy.ops.mesh.primitive_cone_add, f"Cone{suffix}", vertices=32, radius1=CONE_RADIUS,
                            depth=CONE_LENGTH, rotation=(-math.pi / 2, 0.0, 0.0),
                            location=origin + Vector((0.0, CONE_LENGTH / 4, 0.0)))
    return block, cone


def main(out_dir):
    """Both PIPs, their cameras, the .blend and the two-row strip."""
    scene = common.fresh_scene()
    common.set_up_render(scene, PANEL_WIDTH, PANEL_HEIGHT)
    still = common.create_pip(*build_pair("", Vector()), alignment='NONE')
    moving = common.create_pip(*build_pair(" moved", ROW_OFFSET), alignment='PRINCIPAL', motion='RIGID')
    for pip in (still, moving):
        common.add_morph_material(pip)
    cameras = [common.add_camera(scene, CAMERA_FROM + shift, CAMERA_AT + shift, lens=58.0)
               for shift in (Vector(), ROW_OFFSET)]
    common.add_light_and_world(scene)
    scene.camera = cameras[0]
    common.save_blend(out_dir / f"{NAME}.blend")
    common.render_strip(scene, out_dir / f"{NAME}.png", cameras=cameras)


if __name__ == "__main__":
    main(common.out_dir_from_argv())
