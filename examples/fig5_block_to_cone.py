"""Figure 5 of Kaul & Rossignac: a brown rectangular block deforms into a blue cone.

    blender -b --factory-startup --python-exit-code 1 --python examples/fig5_block_to_cone.py -- [OUT_DIR]

Needs pip_addon installed in Blender's user add-on folder, or PIP_ADDON_PATH / PIPCORE_PATH set as for
blender_tests/run.py. Writes OUT_DIR/fig5_block_to_cone.blend (frames 1-121 play the morph; the colour
follows t through a driver made of one variable, so it plays without Python and without the add-on) and
OUT_DIR/fig5_block_to_cone.png, five Eevee renders at t = 0, 0.25, 0.5, 0.75, 1 side by side.
Default OUT_DIR: ./out/.
"""
import sys
import tempfile
import time
from pathlib import Path

import bpy
import numpy as np
from mathutils import Vector

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import add_morph_material, api, compat, enable_addon, load_pixels, save_image  # noqa: E402  (shared)

NAME = "fig5_block_to_cone"
T_VALUES = (0.0, 0.25, 0.5, 0.75, 1.0)
FRAME_START, FRAME_END = 1, 121  # so that t = (frame - 1) / 120 and every T_VALUES entry is a whole frame
BROWN, BLUE = (0.30, 0.12, 0.04, 1.0), (0.04, 0.16, 0.65, 1.0)  # linear RGBA
WIDTH, HEIGHT, SAMPLES = 320, 240, 16


def build_operands():
    """A 2×1×0.6 block and a 32-sided cone, both on z = 0 around the origin; returns (block, cone)."""
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.0, 0.0, 0.3))
    block = bpy.context.active_object
    block.name = "Block"
    block.scale = (2.0, 1.0, 0.6)
    bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)
    bpy.ops.mesh.primitive_cone_add(vertices=32, radius1=0.75, depth=1.5, location=(0.0, 0.0, 0.75))
    cone = bpy.context.active_object
    cone.name = "Cone"
    return block, cone


def create_pip(block, cone):
    """The add-on's API: a PIP from the block (t = 0) to the cone (t = 1) over the scene's frames."""
    return api().create_pip(block, cone)


def add_camera_and_light(scene):
    """A camera looking down from the front right, a sun, a grey world and a contrasty Filmic look."""
    bpy.ops.object.camera_add(location=(3.6, -4.6, 2.9))
    camera = bpy.context.active_object
    camera.rotation_euler = (Vector((0.0, 0.0, 0.45)) - camera.location).to_track_quat('-Z', 'Y').to_euler()
    camera.data.lens = 65.0
    scene.camera = camera
    bpy.ops.object.light_add(type='SUN', rotation=(0.75, 0.15, 0.5))
    bpy.context.active_object.data.energy = 4.0
    scene.world = bpy.data.worlds.new("Paper")
    compat().set_world_colour(scene.world, (0.32, 0.32, 0.34))
    compat().set_filmic_look(scene, "Medium High Contrast")


def set_up_render(scene):
    """Eevee, WIDTH×HEIGHT PNG, SAMPLES samples, the morph's frame range."""
    scene.frame_start, scene.frame_end = FRAME_START, FRAME_END
    compat().set_eevee(scene)
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    scene.render.image_settings.color_mode = 'RGBA'
    scene.eevee.taa_render_samples = SAMPLES


def render_frames(scene, folder):
    """Render one PNG per T_VALUES entry into folder; returns the paths."""
    paths = []
    for t in T_VALUES:
        scene.frame_set(FRAME_START + round(t * (FRAME_END - FRAME_START)))
        scene.render.filepath = str(folder / f"t{t:.2f}.png")
        started = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        print(f"rendered t = {t:.2f} in {time.perf_counter() - started:.1f} s")
        paths.append(Path(scene.render.filepath))
    return paths


def save_strip(paths, target):
    """Put the images side by side, left to right, and save them as one PNG at target."""
    save_image(np.concatenate([load_pixels(path) for path in paths], axis=1), target)


def main(out_dir):
    """Build the scene, save the .blend, render the five stills and save the strip into out_dir."""
    out_dir.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    enable_addon()
    scene = bpy.context.scene
    set_up_render(scene)
    pip = create_pip(*build_operands())
    add_morph_material(pip, BROWN, BLUE)
    add_camera_and_light(scene)
    scene.frame_set(FRAME_START)
    bpy.ops.wm.save_as_mainfile(filepath=str(out_dir / f"{NAME}.blend"), copy=True)
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        save_strip(render_frames(scene, Path(folder)), out_dir / f"{NAME}.png")
    print(f"wrote {out_dir / NAME}.blend and .png; rendering took {time.perf_counter() - started:.1f} s")


if __name__ == "__main__":
    arguments = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    main(Path(arguments[0] if arguments else "out").resolve())
