"""Figure 7 of Kaul & Rossignac: the PIP of two tori (non-convex shapes: the general method of section 4.1).

    blender -b --factory-startup --python-exit-code 1 --python examples/fig7_tori.py -- [OUT_DIR]

A = a torus lying flat, B = a thinner torus standing up (turned 90° about x). Create PIP with the automatic
method picks the general method, whose faces are a superset of the boundary of C(t); the extra faces lie
inside C(t), so a depth buffer (Eevee) draws the right image.
Writes OUT_DIR/fig7_tori.blend and OUT_DIR/fig7_tori.png (t = 0, 0.25, 0.5, 0.75, 1).
Default OUT_DIR: ./out/.
"""
import math
import sys
from pathlib import Path

import bpy
from mathutils import Vector

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402

NAME = "fig7_tori"
GOLD, RED = (0.45, 0.25, 0.04, 1.0), (0.45, 0.04, 0.05, 1.0)  # linear RGBA
PANEL_WIDTH, PANEL_HEIGHT = 320, 240


def build_tori():
    """A flat torus (A) and a thinner standing one (B), both centred on (0, 0, 1.3)."""
    flat = common.primitive(bpy.ops.mesh.primitive_torus_add, "Torus A", major_segments=24, minor_segments=12,
                            major_radius=1.0, minor_radius=0.35, location=(0.0, 0.0, 1.3))
    standing = common.primitive(bpy.ops.mesh.primitive_torus_add, "Torus B", major_segments=24,
                                minor_segments=12, major_radius=1.0, minor_radius=0.2, location=(0.0, 0.0, 1.3),
                                rotation=(math.pi / 2, 0.0, 0.0))
    return flat, standing


def main(out_dir):
    """The two tori, their PIP, camera and light; the .blend and the strip."""
    scene = common.fresh_scene()
    common.set_up_render(scene, PANEL_WIDTH, PANEL_HEIGHT)
    pip = common.create_pip(*build_tori())
    common.add_morph_material(pip, GOLD, RED)
    common.add_camera(scene, Vector((3.6, -5.6, 3.6)), Vector((0.0, 0.0, 1.3)), lens=50.0)
    common.add_light_and_world(scene)
    common.save_blend(out_dir / f"{NAME}.blend")
    common.render_strip(scene, out_dir / f"{NAME}.png")


if __name__ == "__main__":
    main(common.out_dir_from_argv())
