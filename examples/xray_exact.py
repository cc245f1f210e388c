"""A torus → cube PIP at t = ½ with Shade Smooth, before and after Apply PIP at Frame (issue #12), seen in Solid,
X-ray and a glass-like material.

    blender -b --factory-startup --python-exit-code 1 --python examples/xray_exact.py -- [OUT_DIR]

Needs pip_addon as for blender_tests/run.py. Writes OUT_DIR/xray_exact.png: a 2 × 3 strip from one camera. Top
row, "before": the animated PIP mesh at frame 61 (t = ½), the superset of the boundary with its inner faces;
bottom row, "after": api.apply_at_frame's exact solid at that frame. Columns: Workbench Solid, Workbench X-ray
(alpha 0.5), Eevee with a see-through glossy material (standing in for Material Preview). The labels are drawn
with PIL when Blender's Python has it, else the panels are stitched without them. Default OUT_DIR: ./out/.
"""
import sys
import tempfile
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import (add_camera, add_light_and_world, api, compat, create_pip, fresh_scene,  # noqa: E402
                    frame_of, load_pixels, out_dir_from_argv, primitive, save_image, set_up_render)

NAME = "xray_exact"
T = 0.5
PANEL = (400, 300)  # width, height of each render: three columns make the strip 1200 px wide
GLASS = (0.35, 0.62, 0.85, 1.0)  # linear RGBA
ROWS = ("before: the animated PIP mesh (with its inner faces)", "after: Apply PIP at Frame (the exact solid)")
COLUMNS = ("Workbench Solid", "Workbench X-ray (alpha 0.5)", "Eevee, see-through glossy material")


def build_sources():
    """Blender's 24 × 12 torus, Shade Smooth, and a flat cube small enough that the hole stays open at t = ½."""
    torus = primitive(bpy.ops.mesh.primitive_torus_add, "Torus", major_segments=24, minor_segments=12,
                      major_radius=1.0, minor_radius=0.3)
    bpy.ops.object.shade_smooth()
    cube = primitive(bpy.ops.mesh.primitive_cube_add, "Cube", size=0.7, rotation=(0.0, 0.0, 0.4))
    return torus, cube


def glass_material():
    """A glossy Principled material of alpha 0.45, every face drawn (no back-face culling), hashed: Eevee's
    order-independent transparency, so every layer of faces a ray crosses shows as a glass or transparency shader
    sees it; the Workbench panels use its viewport colour."""
    material = bpy.data.materials.new("Glass")
    bsdf = compat().use_nodes(material).nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = GLASS
    bsdf.inputs["Roughness"].default_value = 0.15
    bsdf.inputs["Alpha"].default_value = 0.45
    material.diffuse_color = GLASS
    material.use_backface_culling = False
    material.blend_method = 'HASHED'  # Blender 4.2+ reads it as surface_render_method 'DITHERED'
    return material


def set_engine(scene, column):
    """Column 0: Workbench Solid; 1: Workbench X-ray at alpha 0.5; 2: Eevee. Workbench colours faces by their
    material's viewport colour under studio light."""
    if column == 2:
        compat().set_eevee(scene)
        return
    scene.render.engine = 'BLENDER_WORKBENCH'
    shading = scene.display.shading
    shading.light, shading.color_type = 'STUDIO', 'MATERIAL'
    shading.show_xray, shading.xray_alpha = column == 1, 0.5


def render_panels(scene, shown_in_rows, folder):
    """Render every (row object, column engine) pair at t = ½ into folder; returns the paths as rows[r][c]."""
    scene.frame_set(frame_of(T))
    paths = []
    for row, shown in enumerate(shown_in_rows):
        for obj in shown_in_rows:
            obj.hide_render = obj is not shown
        paths.append([])
        for column in range(len(COLUMNS)):
            set_engine(scene, column)
            scene.render.filepath = str(Path(folder) / f"r{row}c{column}.png")
            bpy.ops.render.render(write_still=True)
            paths[-1].append(scene.render.filepath)
    return paths


def compose(paths, target):
    """The panels as one labelled PNG at target (PIL), or stitched without labels when PIL is missing."""
    try:
        from PIL import Image, ImageDraw, ImageFont
    except ImportError:
        print("PIL is not available in this Blender's Python: the strip has no labels")
        rows = [np.concatenate([load_pixels(path) for path in row], axis=1) for row in paths]
        save_image(np.concatenate(rows[::-1], axis=0), target)  # pixel rows run bottom-up
        return
    font = ImageFont.load_default()
    for candidate in ("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "DejaVuSans.ttf"):
        try:
            font = ImageFont.truetype(candidate, 17)
            break
        except OSError:
            continue
    width, height = PANEL
    header, band = 30, 28
    sheet = Image.new("RGB", (width * len(COLUMNS), header + len(ROWS) * (band + height)), "white")
    draw = ImageDraw.Draw(sheet)
    for column, label in enumerate(COLUMNS):
        draw.text((column * width + width // 2, header // 2), label, fill="black", font=font, anchor="mm")
    for row, label in enumerate(ROWS):
        top = header + row * (band + height)
        draw.text((8, top + band // 2), label, fill="black", font=font, anchor="lm")
        for column, path in enumerate(paths[row]):
            with Image.open(path) as panel:
                sheet.paste(panel.convert("RGB"), (column * width, top + band))
    sheet.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(target, optimize=True)


def main(out_dir):
    """Build the PIP, apply it at t = ½, render both in the three columns and save the labelled strip."""
    scene = fresh_scene()
    set_up_render(scene, *PANEL, samples=128)
    scene.render.image_settings.color_mode = 'RGB'
    scene.display.render_aa = '16'
    material = glass_material()
    torus, cube = build_sources()
    for obj in (torus, cube):
        obj.data.materials.append(material)
    pip = create_pip(torus, cube)
    try:
        solid = api().apply_at_frame(pip, frame_of(T), name="Exact solid")
    except api().PipError as exc:
        sys.exit(f"apply_at_frame: {exc}")
    add_camera(scene, location=(2.4, -3.1, 3.4), target=(0.0, 0.0, -0.05), lens=85.0)
    add_light_and_world(scene)
    with tempfile.TemporaryDirectory() as folder:
        compose(render_panels(scene, (pip, solid), folder), out_dir / f"{NAME}.png")
    print(f"wrote {out_dir / NAME}.png: {len(pip.data.polygons)} faces before, {len(solid.data.polygons)} after")


if __name__ == "__main__":
    main(out_dir_from_argv())
