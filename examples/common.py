"""What the figure examples share: enable the add-on, its API (create_pip), materials, camera, light, Eevee strips.

Each example is a headless Blender script (``blender -b --factory-startup --python-exit-code 1 --python
examples/<name>.py -- [OUT_DIR]``) that imports this module from its own folder. The morph of every example
plays over frames FRAME_START..FRAME_END, so that t = (frame - 1) / 120 and every T_VALUES entry is a whole frame.
"""
import importlib
import os
import sys
import tempfile
import time
from pathlib import Path

import addon_utils
import bpy
import numpy as np
from mathutils import Vector

T_VALUES = (0.0, 0.25, 0.5, 0.75, 1.0)
FRAME_START, FRAME_END = 1, 121
BROWN, BLUE = (0.30, 0.12, 0.04, 1.0), (0.04, 0.16, 0.65, 1.0)  # linear RGBA, as in fig5_block_to_cone.py


def out_dir_from_argv():
    """OUT_DIR from the arguments after '--' (default ./out), absolute and created."""
    arguments = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    folder = Path(arguments[0] if arguments else "out").resolve()
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def fresh_scene():
    """An empty factory-startup scene with the add-on enabled and the examples' frame range; returns it."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    enable_addon()
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = FRAME_START, FRAME_END
    return scene


#: The add-on's id, its module name as a legacy add-on and the last part of it as an extension.
ADDON_ID = "pip_addon"


def addon_module_name():
    """The module name of the add-on to enable.

    $PIP_ADDON_MODULE when set (blender_tests/run.py sets it for the Blenders it starts); "pip_addon" from
    PIP_ADDON_PATH (a checkout); else an installed extension, "bl_ext.<repository>.pip_addon" (Blender 4.2+);
    else the legacy add-on in the user's scripts/addons folder.
    """
    if os.environ.get("PIP_ADDON_MODULE"):
        return os.environ["PIP_ADDON_MODULE"]
    if os.environ.get("PIP_ADDON_PATH"):
        return ADDON_ID
    extensions = sorted(m.__name__ for m in addon_utils.modules()
                        if m.__name__.startswith("bl_ext.") and m.__name__.endswith("." + ADDON_ID))
    return extensions[0] if extensions else ADDON_ID


def enable_addon():
    """Enable the add-on (from PIP_ADDON_PATH when set) and fail with its message if pipcore is missing."""
    if os.environ.get("PIP_ADDON_PATH") and os.environ["PIP_ADDON_PATH"] not in sys.path:
        sys.path.insert(0, os.environ["PIP_ADDON_PATH"])
    name = addon_module_name()
    module = addon_utils.enable(name, default_set=True)
    if module is None or module.NATIVE_ERROR:
        sys.exit(module.NATIVE_ERROR if module else f"{name} is not installed (see blender_tests/run.py)")
    os.environ["PIP_ADDON_MODULE"] = name
    return module


def compat():
    """The enabled add-on's compatibility module: Eevee, colour management and F-curves on every Blender."""
    return sys.modules[addon_module_name()].compat


def set_linear(obj):
    """Make every keyframe of obj's animation LINEAR."""
    for fcurve in compat().fcurves_of(obj.animation_data):
        for point in fcurve.keyframe_points:
            point.interpolation = 'LINEAR'


def frame_of(t):
    """The whole frame at which the morph is at parameter t."""
    return FRAME_START + round(t * (FRAME_END - FRAME_START))


def mesh_object(name, vertices, faces, location=(0.0, 0.0, 0.0)):
    """A new mesh object ``name`` from vertex tuples and polygons (outward, CCW from outside)."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(v) for v in vertices], [], [tuple(f) for f in faces])
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    obj.location = location
    bpy.context.scene.collection.objects.link(obj)
    return obj


def prism(name, polygon, z_bottom, z_top, location=(0.0, 0.0, 0.0)):
    """A right prism over the CCW 2D ``polygon`` [(x, y)] from z_bottom to z_top, as a mesh object."""
    n = len(polygon)
    vertices = [(x, y, z_bottom) for x, y in polygon] + [(x, y, z_top) for x, y in polygon]
    faces = [tuple(range(n - 1, -1, -1)), tuple(range(n, 2 * n))]
    faces += [(i, (i + 1) % n, n + (i + 1) % n, n + i) for i in range(n)]
    return mesh_object(name, vertices, faces, location)


def primitive(operator, name, apply_transform=True, **arguments):
    """Add a Blender primitive (``operator``, e.g. bpy.ops.mesh.primitive_cube_add) named ``name``.

    ``scale`` in arguments is applied to the mesh data when apply_transform, like location and rotation.
    """
    scale = arguments.pop("scale", (1.0, 1.0, 1.0))
    operator(**arguments)
    obj = bpy.context.active_object
    obj.name = obj.data.name = name
    obj.scale = scale
    if apply_transform:
        bpy.ops.object.transform_apply(location=True, rotation=True, scale=True)
    return obj


def join(name, parts):
    """Join the objects ``parts`` into one multi-part mesh object named ``name`` (loose parts stay loose)."""
    bpy.ops.object.select_all(action='DESELECT')
    for part in parts:
        part.select_set(True)
    bpy.context.view_layer.objects.active = parts[0]
    bpy.ops.object.join()
    obj = bpy.context.active_object
    obj.name = obj.data.name = name
    return obj


def api():
    """The enabled add-on's scripting API (pip_addon.api): no selection or active object needed."""
    return importlib.import_module(f"{addon_module_name()}.api")


def create_pip(a, b, **options):
    """api().create_pip(a, b, **options): the new PIP object; exits with the API's message if it refuses."""
    try:
        return api().create_pip(a, b, **options)
    except api().PipError as exc:
        sys.exit(f"create_pip({a.name} → {b.name}, {options}): {exc}")


def solid_material(name, colour, roughness=0.6):
    """A Principled BSDF material of one base colour (linear RGBA)."""
    material = bpy.data.materials.new(name)
    bsdf = compat().use_nodes(material).nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = colour
    bsdf.inputs["Roughness"].default_value = roughness
    material.diffuse_color = colour
    return material


def add_morph_material(obj, start=BROWN, end=BLUE):
    """Give obj a material whose colour mixes start → end by the PIP key's value (a one-variable driver).

    The driver's expression is the bare variable, which Blender evaluates without Python.
    """
    material = solid_material(f"{obj.name} colour", start)
    nodes = material.node_tree.nodes
    _, factor, a, b, result = compat().mix_colour_node(nodes)
    a.default_value, b.default_value = start, end
    material.node_tree.links.new(result, nodes["Principled BSDF"].inputs["Base Color"])
    driver = factor.driver_add("default_value").driver
    driver.type = 'SCRIPTED'
    variable = driver.variables.new()
    variable.name, variable.type = "t", 'SINGLE_PROP'
    variable.targets[0].id_type = 'KEY'
    variable.targets[0].id = obj.data.shape_keys
    variable.targets[0].data_path = 'key_blocks["PIP"].value'
    driver.expression = "t"
    obj.data.materials.clear()
    obj.data.materials.append(material)
    return material


def add_camera(scene, location, target, lens=50.0, ortho_scale=None):
    """A camera at ``location`` looking at ``target`` (orthographic when ortho_scale is given)."""
    bpy.ops.object.camera_add(location=location)
    camera = bpy.context.active_object
    direction = Vector(target) - Vector(location)
    camera.rotation_euler = direction.to_track_quat('-Z', 'Y').to_euler()
    if ortho_scale is None:
        camera.data.lens = lens
    else:
        camera.data.type, camera.data.ortho_scale = 'ORTHO', ortho_scale
    camera.data.clip_end = 1000.0
    scene.camera = camera
    return camera


def add_light_and_world(scene, sun_rotation=(0.75, 0.15, 0.5), energy=4.0):
    """A sun, a grey world and the contrasty Filmic look of the fig5 example."""
    bpy.ops.object.light_add(type='SUN', rotation=sun_rotation)
    bpy.context.active_object.data.energy = energy
    scene.world = bpy.data.worlds.new("Paper")
    compat().set_world_colour(scene.world, (0.32, 0.32, 0.34))
    compat().set_filmic_look(scene, "Medium High Contrast")


def set_up_render(scene, width, height, samples=16):
    """Eevee, width×height RGBA PNG, ``samples`` anti-aliasing samples."""
    compat().set_eevee(scene)
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    scene.render.image_settings.color_mode = 'RGBA'
    scene.eevee.taa_render_samples = samples


def save_blend(path):
    """Save the open file as a copy at ``path`` with the scene at the first frame."""
    bpy.context.scene.frame_set(FRAME_START)
    bpy.ops.wm.save_as_mainfile(filepath=str(path), copy=True)


def render_strip(scene, target, t_values=T_VALUES, cameras=None):
    """Render the scene at each t (its frame) and save the renders side by side, left to right, at target.

    With ``cameras`` (a list), every frame is rendered once per camera and the renders are stacked top to
    bottom in that order: one row of the strip per camera.
    """
    started = time.perf_counter()
    cameras = cameras or [scene.camera]
    with tempfile.TemporaryDirectory() as folder:
        columns = []
        for t in t_values:
            scene.frame_set(frame_of(t))
            rows = []
            for row, camera in enumerate(cameras):
                scene.camera = camera
                scene.render.filepath = str(Path(folder) / f"t{t:.2f}_{row}.png")
                bpy.ops.render.render(write_still=True)
                rows.append(load_pixels(scene.render.filepath))
            columns.append(np.concatenate(rows[::-1], axis=0))  # pixel rows run bottom-up
        save_image(np.concatenate(columns, axis=1), target)
    scene.camera = cameras[0]
    print(f"rendered {len(t_values)} frames × {len(cameras)} rows into {target} "
          f"in {time.perf_counter() - started:.1f} s")


def load_pixels(path):
    """The PNG at path as a (height, width, 4) float array (Blender's bottom-up row order)."""
    image = bpy.data.images.load(str(path))
    pixels = np.empty(len(image.pixels), dtype=np.float32)
    image.pixels.foreach_get(pixels)
    shape = (image.size[1], image.size[0], 4)
    bpy.data.images.remove(image)
    return pixels.reshape(shape)


def save_image(pixels, target):
    """Save a (height, width, 4) float array (bottom-up rows) as a PNG at target."""
    image = bpy.data.images.new(Path(target).stem, width=pixels.shape[1], height=pixels.shape[0], alpha=True)
    image.pixels.foreach_set(np.ascontiguousarray(pixels, dtype=np.float32).ravel())
    image.filepath_raw, image.file_format = str(target), 'PNG'
    image.save()
    bpy.data.images.remove(image)
