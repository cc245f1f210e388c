"""Figure 11 of Kaul & Rossignac: the PIP patch of a tetrahedron, a block, a pentagonal prism and a cylinder.

    blender -b --factory-startup --python-exit-code 1 --python examples/fig11_patch.py -- [OUT_DIR]

Needs pip_addon installed in Blender's user add-on folder, or PIP_ADDON_PATH / PIPCORE_PATH set as for
blender_tests/run.py. S(0,0) = tetrahedron, S(0,1) = block, S(1,0) = pentagonal prism, S(1,1) = cylinder,
as in the paper. Writes OUT_DIR/fig11_patch.blend, whose animation visits the nine (u, v) of the figure in a
serpentine (cell j at frame 1 + 10·j, linear in between; the key values are driven by u and v with plain
arithmetic, so it plays without Python and without the add-on), and OUT_DIR/fig11_patch.png, nine Eevee
renders as a 3 × 3 grid: rows u = 0, 0.5, 1 from the top, columns v = 0, 0.5, 1 from the left, so the
corners are the four shapes. Each face has the colour of the shape that gives it: tetrahedron red, block
yellow, prism green, cylinder blue. A face given by several shapes at once (parallel faces: the tops and
bottoms of all four, the front of the block and of the prism) takes the colour of the first of them in
control order, the add-on's fixed per-face rule; so the prism's and the cylinder's tops are yellow (the
block's) even at their own corners. Default OUT_DIR: ./out/.
"""
import math
import sys
import tempfile
import time
from pathlib import Path

import bpy
import numpy as np
from mathutils import Vector

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import api, compat, enable_addon, load_pixels, save_image, set_linear  # noqa: E402  (shared helpers)

NAME = "fig11_patch"
VALUES = (0.0, 0.5, 1.0)
#: (u, v) of every cell in the order the animation visits them (a serpentine, so neighbours are adjacent).
TOUR = [(u, v) for row, u in enumerate(VALUES) for v in (VALUES if row % 2 == 0 else VALUES[::-1])]
FRAME_STEP = 10
CELL, SAMPLES, BORDER = 200, 16, 2
COLOURS = {"Tetrahedron": (0.70, 0.08, 0.06, 1.0), "Block": (0.80, 0.55, 0.08, 1.0),
           "Prism": (0.10, 0.45, 0.12, 1.0), "Cylinder": (0.06, 0.20, 0.70, 1.0)}  # linear RGBA
BACKGROUND, GRID_LINES = (0.30, 0.30, 0.32), (0.12, 0.12, 0.13)


def named(name):
    """Name the active object, give it its COLOURS material and return it."""
    obj = bpy.context.active_object
    obj.name = obj.data.name = name
    material = bpy.data.materials.new(name)
    material.diffuse_color = COLOURS[name]
    bsdf = compat().use_nodes(material).nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = COLOURS[name]
    bsdf.inputs["Roughness"].default_value = 0.55
    obj.data.materials.append(material)
    return obj


def build_shapes():
    """The four shapes, all standing on z = 0 around the origin, about 2 units across; in patch order."""
    bpy.ops.mesh.primitive_cone_add(vertices=3, radius1=1.1, depth=1.1 * math.sqrt(2.0),
                                    location=(0.0, 0.0, 0.55 * math.sqrt(2.0)))  # regular tetrahedron
    tetrahedron = named("Tetrahedron")
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.0, 0.0, 0.4), scale=(2.0, 1.0, 0.8))
    block = named("Block")
    bpy.ops.mesh.primitive_cylinder_add(vertices=5, radius=1.0, depth=1.0, location=(0.0, 0.0, 0.5))
    prism = named("Prism")
    bpy.ops.mesh.primitive_cylinder_add(vertices=32, radius=0.7, depth=1.8, location=(0.0, 0.0, 0.9))
    cylinder = named("Cylinder")
    return [tetrahedron, block, prism, cylinder]


def create_patch(shapes):
    """The add-on's API: the patch over the four shapes in the paper's grid, S(0,0), S(0,1), S(1,0), S(1,1)."""
    tetrahedron, block, prism, cylinder = shapes
    return api().create_patch([[tetrahedron, block], [prism, cylinder]])


def animate_tour(patch, scene):
    """Keyframe u and v so the animation visits TOUR, one cell every FRAME_STEP frames, linearly."""
    patch.animation_data_clear()
    for j, (u, v) in enumerate(TOUR):
        patch["u"], patch["v"] = u, v
        for name in ("u", "v"):
            patch.keyframe_insert(f'["{name}"]', frame=1 + FRAME_STEP * j)
    set_linear(patch)
    scene.frame_start, scene.frame_end = 1, 1 + FRAME_STEP * (len(TOUR) - 1)


def add_camera_and_light(scene):
    """An orthographic camera from the front right and above, a sun and a flat grey world."""
    bpy.ops.object.camera_add(location=(5.5, -7.0, 4.6))
    camera = bpy.context.active_object
    camera.rotation_euler = (Vector((0.0, 0.0, 0.75)) - camera.location).to_track_quat('-Z', 'Y').to_euler()
    camera.data.type, camera.data.ortho_scale = 'ORTHO', 3.7
    scene.camera = camera
    bpy.ops.object.light_add(type='SUN', rotation=(0.8, 0.2, 0.4))
    bpy.context.active_object.data.energy = 4.0
    scene.world = bpy.data.worlds.new("Paper")
    compat().set_world_colour(scene.world, BACKGROUND)
    compat().set_filmic_look(scene, "Medium High Contrast")


def set_up_render(scene):
    """Eevee, CELL × CELL PNG, SAMPLES samples."""
    compat().set_eevee(scene)
    scene.render.resolution_x = scene.render.resolution_y = CELL
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    scene.render.image_settings.color_mode = 'RGBA'
    scene.eevee.taa_render_samples = SAMPLES


def render_cells(scene, patch, folder):
    """Render every cell at its frame of the tour; returns {(u, v): path}."""
    paths = {}
    for j, (u, v) in enumerate(TOUR):
        scene.frame_set(1 + FRAME_STEP * j)
        assert abs(patch["u"] - u) < 1e-6 and abs(patch["v"] - v) < 1e-6, (patch["u"], patch["v"], u, v)
        scene.render.filepath = str(folder / f"u{u:.1f}_v{v:.1f}.png")
        started = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        print(f"rendered S({u:.1f}, {v:.1f}) in {time.perf_counter() - started:.1f} s")
        paths[(u, v)] = Path(scene.render.filepath)
    return paths


def save_grid(paths, target):
    """Lay the cells out as rows u = 0, 0.5, 1 (top to bottom), columns v = 0, 0.5, 1, with thin lines."""
    size = 3 * CELL + 4 * BORDER
    grid = np.ones((size, size, 4), dtype=np.float32)
    grid[..., :3] = GRID_LINES
    for row, u in enumerate(VALUES):
        for column, v in enumerate(VALUES):
            top = BORDER + row * (CELL + BORDER)
            left = BORDER + column * (CELL + BORDER)
            bottom = size - top - CELL  # pixel rows are stored bottom-up
            grid[bottom:bottom + CELL, left:left + CELL] = load_pixels(paths[(u, v)])
    save_image(grid, target)


def main(out_dir):
    """Build the patch and the scene, save the .blend, render the nine cells and save the grid into out_dir."""
    out_dir.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    enable_addon()
    scene = bpy.context.scene
    set_up_render(scene)
    patch = create_patch(build_shapes())
    animate_tour(patch, scene)
    add_camera_and_light(scene)
    scene.frame_set(1)
    bpy.ops.wm.save_as_mainfile(filepath=str(out_dir / f"{NAME}.blend"), copy=True)
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        save_grid(render_cells(scene, patch, Path(folder)), out_dir / f"{NAME}.png")
    print(f"wrote {out_dir / NAME}.blend and .png; rendering took {time.perf_counter() - started:.1f} s")


if __name__ == "__main__":
    arguments = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    main(Path(arguments[0] if arguments else "out").resolve())
