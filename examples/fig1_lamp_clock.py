"""Figure 1 of Kaul & Rossignac: a lamp turns into a clock; both are multi-part objects of convex primitives.

    blender -b --factory-startup --python-exit-code 1 --python examples/fig1_lamp_clock.py -- [OUT_DIR]

Lamp (A, 3 loose parts): a round base, a thin square stem, a truncated-cone shade. Clock (B, 5 loose parts):
a round body facing the camera, an hour and a minute hand, two feet. One Create PIP on the two joined
objects: the add-on pairs the loose parts (nearest centroids and sizes), builds one convex PIP per pair and
lets the two clock parts left over grow from a point; the result is their union.
Writes OUT_DIR/fig1_lamp_clock.blend and OUT_DIR/fig1_lamp_clock.png (t = 0, 0.25, 0.5, 0.75, 1).
Default OUT_DIR: ./out/.
"""
import math
import sys
from pathlib import Path

import bpy
from mathutils import Vector

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402

NAME = "fig1_lamp_clock"
BRASS, CLOCK_BLUE = (0.50, 0.30, 0.05, 1.0), (0.05, 0.12, 0.50, 1.0)  # linear RGBA
PANEL_WIDTH, PANEL_HEIGHT = 240, 320
mesh = bpy.ops.mesh


def build_lamp():
    """Base disc, stem, shade (a cone cut at the top), joined into one object with 3 loose parts."""
    parts = [
        common.primitive(mesh.primitive_cylinder_add, "Lamp base", vertices=32, radius=0.8, depth=0.15,
                         location=(0.0, 0.0, 0.075)),
        common.primitive(mesh.primitive_cube_add, "Lamp stem", size=1.0, location=(0.0, 0.0, 1.05),
                         scale=(0.12, 0.12, 1.8)),
        common.primitive(mesh.primitive_cone_add, "Lamp shade", vertices=32, radius1=0.95, radius2=0.4,
                         depth=0.9, location=(0.0, 0.0, 2.2)),
    ]
    return common.join("Lamp", parts)


def build_clock():
    """Body disc facing -y, two hands in front of the dial, two feet: one object with 5 loose parts."""
    centre = Vector((0.0, 0.0, 1.45))
    front = -0.24  # y of the hands, just in front of the dial (the body spans y = ±0.2)
    parts = [
        common.primitive(mesh.primitive_cylinder_add, "Clock body", vertices=32, radius=1.05, depth=0.4,
                         location=centre, rotation=(math.pi / 2, 0.0, 0.0)),
        common.primitive(mesh.primitive_cube_add, "Hour hand", size=1.0,
                         location=centre + Vector((0.2, front, 0.2)), rotation=(0.0, math.radians(45), 0.0),
                         scale=(0.09, 0.04, 0.55)),
        common.primitive(mesh.primitive_cube_add, "Minute hand", size=1.0,
                         location=centre + Vector((-0.1, front, 0.36)), rotation=(0.0, math.radians(-15), 0.0),
                         scale=(0.06, 0.04, 0.8)),
    ]
    for x in (-0.55, 0.55):
        parts.append(common.primitive(mesh.primitive_cube_add, "Clock foot", size=1.0,
                                      location=(x, 0.0, 0.13), scale=(0.3, 0.3, 0.26)))
    return common.join("Clock", parts)


def main(out_dir):
    """Lamp, clock, their multi-part PIP, camera and light; the .blend and the strip."""
    scene = common.fresh_scene()
    common.set_up_render(scene, PANEL_WIDTH, PANEL_HEIGHT)
    pip = common.create_pip(build_lamp(), build_clock())
    print(f"parts (lamp, clock) = {tuple(pip.pip.stat_parts)}, pairs = "
          f"{[(p.part_a, p.part_b) for p in pip.pip.pairs]}")
    common.add_morph_material(pip, BRASS, CLOCK_BLUE)
    common.add_camera(scene, Vector((2.2, -7.0, 2.6)), Vector((0.0, 0.0, 1.3)), lens=50.0)
    common.add_light_and_world(scene)
    common.save_blend(out_dir / f"{NAME}.blend")
    common.render_strip(scene, out_dir / f"{NAME}.png")


if __name__ == "__main__":
    main(common.out_dir_from_argv())
