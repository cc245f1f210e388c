"""A Bézier PIP of degree 2 through non-convex shapes: a block, a torus and a cone (paper section 5.1).

    blender -b --factory-startup --python-exit-code 1 --python examples/bezier_torus.py -- [OUT_DIR]

Object > Bézier PIP on three shapes in list order: P0 a block, P1 a torus (non-convex, so the general method
is taken), P2 a cone. The result is the direct sum C(t) = (1-t)²·block ⊕ 2t(1-t)·torus ⊕ t²·cone: one mesh
whose Basis is the block and whose keys P1 and P2 are driven by the Bernstein weights of the object's
property t, keyframed 0 → 1 over the frames. Its faces are the locally supporting faces of the sum; the extra
ones lie inside, so Eevee draws the right picture: the torus's hole opens and closes again. Each face has the
colour of the first shape that gives it a face (block brown, torus gold, cone blue).
Writes OUT_DIR/bezier_torus.blend and OUT_DIR/bezier_torus.png (t = 0, 0.25, 0.5, 0.75, 1).
Default OUT_DIR: ./out/.
"""
import sys
from pathlib import Path

import bpy
from mathutils import Vector

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402

NAME = "bezier_torus"
COLOURS = {"P0 Block": (0.30, 0.12, 0.04, 1.0), "P1 Torus": (0.45, 0.25, 0.04, 1.0),
           "P2 Cone": (0.04, 0.16, 0.65, 1.0)}  # linear RGBA
PANEL_WIDTH, PANEL_HEIGHT = 320, 260


def build_controls():
    """The three controls, centred on (0, 0, 1), in Bézier order, each with its COLOURS material."""
    block = common.primitive(bpy.ops.mesh.primitive_cube_add, "P0 Block", size=1.0, location=(0.0, 0.0, 1.0),
                             scale=(2.2, 1.2, 0.8))
    torus = common.primitive(bpy.ops.mesh.primitive_torus_add, "P1 Torus", major_segments=24, minor_segments=12,
                             major_radius=1.1, minor_radius=0.3, location=(0.0, 0.0, 1.0),
                             rotation=(1.2, 0.0, 0.3))
    cone = common.primitive(bpy.ops.mesh.primitive_cone_add, "P2 Cone", vertices=32, radius1=0.9, depth=1.8,
                            location=(0.0, 0.0, 1.0))
    controls = [block, torus, cone]
    for obj in controls:
        obj.data.materials.append(common.solid_material(obj.name, COLOURS[obj.name]))
    return controls


def create_bezier(controls):
    """The add-on's API: a Bézier PIP through the controls in order (P0, P1, P2)."""
    return common.api().create_bezier_pip(controls)


def main(out_dir):
    scene = common.fresh_scene()
    common.set_up_render(scene, PANEL_WIDTH, PANEL_HEIGHT)
    bezier = create_bezier(build_controls())
    print(f"{bezier.name}: {len(bezier.data.vertices)} vertices, {len(bezier.data.polygons)} faces, "
          f"exact {bezier.pip.stat_exact}")
    common.add_camera(scene, Vector((4.2, -6.4, 4.4)), Vector((0.0, 0.0, 1.0)), lens=50.0)
    common.add_light_and_world(scene)
    common.save_blend(out_dir / f"{NAME}.blend")
    common.render_strip(scene, out_dir / f"{NAME}.png")


if __name__ == "__main__":
    main(common.out_dir_from_argv())
