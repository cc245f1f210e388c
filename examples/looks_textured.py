"""A textured, flat-shaded cube morphs into a textured, smooth UV sphere: the PIP keeps the sources' UVs and
normals (issue #12), before and after.

    blender -b --factory-startup --python-exit-code 1 --python examples/looks_textured.py -- [OUT_DIR]

Needs pip_addon as for blender_tests/run.py. Writes OUT_DIR/looks_textured.png: two rows of five Eevee renders
at t = 0, 0.25, 0.5, 0.75, 1; the top row is the mesh as the add-on wrote it before it carried the sources'
looks (flat faces, no UV map), the bottom row the PIP as it is now. Then OUT_DIR/looks_smooth.png: a smooth
UV sphere into a flat cube at t = 0.5, before (left) and after (right). Default OUT_DIR: ./out/.
"""
import sys
import tempfile
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import (add_camera, add_light_and_world, create_pip, fresh_scene, load_pixels,  # noqa: E402
                    out_dir_from_argv, primitive, render_strip, save_image, set_up_render, solid_material, BROWN)

NAME = "looks_textured"


def checker_material():
    """A material showing Blender's generated colour grid through the object's UV map."""
    material = bpy.data.materials.new("Checker")
    material.use_nodes = True
    nodes = material.node_tree.nodes
    texture = nodes.new("ShaderNodeTexImage")
    texture.image = bpy.data.images.new("Grid", 512, 512)
    texture.image.generated_type = 'COLOR_GRID'
    material.node_tree.links.new(texture.outputs["Color"], nodes["Principled BSDF"].inputs["Base Color"])
    return material


def build_operands(material):
    """A flat cube at the origin and a smooth 32 × 16 UV sphere on it, both with ``material``."""
    cube = primitive(bpy.ops.mesh.primitive_cube_add, "Cube", size=1.6, rotation=(0.0, 0.0, 0.5))
    sphere = primitive(bpy.ops.mesh.primitive_uv_sphere_add, "Sphere", segments=32, ring_count=16, radius=1.0,
                       rotation=(0.3, 0.0, 0.0))
    bpy.ops.object.shade_smooth()
    for obj in (cube, sphere):
        obj.data.materials.append(material)
    return cube, sphere


def without_looks(pip):
    """A copy of the PIP as the add-on made it before (flat faces, no UV map, no custom normals)."""
    copy = pip.copy()
    copy.data = pip.data.copy()
    bpy.context.scene.collection.objects.link(copy)
    mesh = copy.data
    while mesh.uv_layers:
        mesh.uv_layers.remove(mesh.uv_layers[0])
    mesh.polygons.foreach_set("use_smooth", np.zeros(len(mesh.polygons), dtype=bool))
    bpy.context.view_layer.objects.active = copy
    bpy.ops.mesh.customdata_custom_splitnormals_clear()
    copy.hide_render = True
    return copy


def smooth_middle(out_dir):
    """A smooth sphere into a flat cube at t = 0.5, without and with the sources' looks, side by side."""
    scene = fresh_scene()
    set_up_render(scene, 320, 260)
    cube = primitive(bpy.ops.mesh.primitive_cube_add, "Cube", size=1.6, rotation=(0.0, 0.0, 0.5))
    sphere = primitive(bpy.ops.mesh.primitive_uv_sphere_add, "Sphere", segments=24, ring_count=12, radius=1.0,
                       rotation=(0.3, 0.0, 0.0))
    bpy.ops.object.shade_smooth()
    clay = solid_material("Clay", BROWN, roughness=0.4)
    for obj in (cube, sphere):
        obj.data.materials.append(clay)
    pip = create_pip(sphere, cube)
    before = without_looks(pip)
    add_camera(scene, location=(4.2, -5.4, 3.4), target=(0.0, 0.0, 0.0), lens=60.0)
    add_light_and_world(scene)
    panels = []
    with tempfile.TemporaryDirectory() as folder:
        for shown, hidden in ((before, pip), (pip, before)):
            shown.hide_render, hidden.hide_render = False, True
            panels.append(Path(folder) / f"{shown.name}.png")
            render_strip(scene, panels[-1], t_values=(0.5,))
        save_image(np.concatenate([load_pixels(panel) for panel in panels], axis=1), out_dir / "looks_smooth.png")


def main(out_dir):
    """Build the PIP and its old-style copy, render the two rows and save the strip into out_dir."""
    scene = fresh_scene()
    set_up_render(scene, 240, 200)
    pip = create_pip(*build_operands(checker_material()))
    before = without_looks(pip)
    add_camera(scene, location=(4.2, -5.4, 3.4), target=(0.0, 0.0, 0.0), lens=60.0)
    add_light_and_world(scene)
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for shown, hidden in ((before, pip), (pip, before)):
            shown.hide_render, hidden.hide_render = False, True
            rows.append(Path(folder) / f"{shown.name}.png")
            render_strip(scene, rows[-1])
        save_image(np.concatenate([load_pixels(row) for row in rows[::-1]], axis=0), out_dir / f"{NAME}.png")
    smooth_middle(out_dir)
    print(f"wrote {out_dir / NAME}.png and looks_smooth.png")  # pixel rows run bottom-up: "before" is on top


if __name__ == "__main__":
    main(out_dir_from_argv())
