"""Benchmark inside Blender: what Exact Solid in Renders costs per frame on non-convex plain PIPs (issue #12).

    blender -b --factory-startup --python-exit-code 1 --python cpp/bench/bench_render_general.py -- [--t 0.5]

For each pair (shapes exact in float32: an L prism, comb prisms of n teeth, each ⊕ a cube or an octahedron; and a
Blender torus ⊕ cube, float32 data, which the kernel closes in its exact second pass) it makes the general PIP with the
add-on's API and prints, at frame t·100 + 1 of 1..101: the PIP's faces; a Workbench still (64 × 48) with the
option off and on (wall seconds, min of 3), their difference (the swap: api.exact_solid_maker's kernel call, the
looks, writing the mesh); the faces of the mesh the render drew; and what the option reported, if anything.
"""
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples"))
import common  # noqa: E402

REPEATS = 3


def prism(name, outline):
    """A prism of height 1 over the counter-clockwise ``outline`` [(x, y)] (one n-gon top and bottom)."""
    n = len(outline)
    vertices = [(x, y, 0.0) for x, y in outline] + [(x, y, 1.0) for x, y in outline]
    faces = [tuple(range(n - 1, -1, -1)), tuple(range(n, 2 * n))]
    faces += [(k, (k + 1) % n, (k + 1) % n + n, k + n) for k in range(n)]
    return mesh_object(name, vertices, faces)


def comb(teeth):
    """Outline of a comb: a bar 0.5 high under ``teeth`` teeth 0.5 wide, 1 tall, 0.5 apart (halves: exact)."""
    width = 2 * teeth - 1
    points = [(0, 0), (width, 0)]
    for i in reversed(range(teeth)):
        points += [(2 * i + 1, 3), (2 * i, 3)]
        if i > 0:
            points += [(2 * i, 1), (2 * i - 1, 1)]
    return [(0.5 * x, 0.5 * y) for x, y in points]


def octahedron(name):
    r = 0.5
    vertices = [(r, 0, 0), (-r, 0, 0), (0, r, 0), (0, -r, 0), (0, 0, r), (0, 0, -r)]
    faces = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    return mesh_object(name, vertices, faces)


def mesh_object(name, vertices, faces):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(vertices, [], faces)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def cube(name):
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    bpy.context.active_object.name = name
    return bpy.context.active_object


def torus(name):
    bpy.ops.mesh.primitive_torus_add(major_segments=24, minor_segments=12, major_radius=1.0, minor_radius=0.35)
    bpy.context.active_object.name = name
    return bpy.context.active_object


PAIRS = [("L prism", lambda: prism("L", [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]), cube),
         ("L prism", lambda: prism("L", [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]), octahedron),
         ("comb 4", lambda: prism("comb", comb(4)), octahedron),
         ("comb 16", lambda: prism("comb", comb(16)), octahedron),
         ("comb 16", lambda: prism("comb", comb(16)), cube),
         ("torus 24x12", lambda: torus("torus"), cube)]


def new_scene():
    """An empty scene, frames 1..101, a camera, Workbench at 64 × 48."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 101
    bpy.ops.object.camera_add(location=(6, -12, 8), rotation=(1.0, 0, 0.45))
    scene.camera = bpy.context.active_object
    scene.render.engine = 'BLENDER_WORKBENCH'
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 64, 48, 100
    return scene


def render_seconds(scene, obj, drawn):
    """Min wall seconds of REPEATS Workbench stills; ``drawn`` gets the faces of the mesh the render drew."""
    def record(scene, depsgraph=None):
        drawn.append(len(obj.data.polygons))
    bpy.app.handlers.render_post.insert(0, record)
    try:
        times = []
        for _ in range(REPEATS):
            start = time.perf_counter()
            bpy.ops.render.render(write_still=False)
            times.append(time.perf_counter() - start)
    finally:
        bpy.app.handlers.render_post.remove(record)
    return min(times)


def row(addon, t, label, make_a, make_b):
    """One printed line for the pair at ``t``."""
    scene = new_scene()
    a, b = make_a(), make_b(make_b.__name__)
    obj = addon.api.create_pip(a, b, method="general")
    scene.frame_set(round(t * 100) + 1)
    off_drawn, on_drawn = [], []
    off = render_seconds(scene, obj, off_drawn)
    obj.pip.exact_in_renders = True
    count = len(addon.render.reports())
    on = render_seconds(scene, obj, on_drawn)
    reports = addon.render.reports()[count:]
    print(f"{label + ' + ' + make_b.__name__:<24} {len(obj.data.polygons):>6} {off:>8.3f} {on:>8.3f} "
          f"{on - off:>8.3f} {on_drawn[-1]:>6}", flush=True)
    if reports:  # one per render, the same each time
        print(f"    report: {reports[0]}", flush=True)


def main():
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    t = float(args[args.index("--t") + 1]) if "--t" in args else 0.5
    addon = common.enable_addon()
    print(f"Exact Solid in Renders on non-convex plain PIPs, t = {t}, Blender {bpy.app.version_string}, "
          f"wall seconds, min of {REPEATS} (pair, PIP faces, still off, still on, swap, faces drawn)")
    for label, make_a, make_b in PAIRS:
        row(addon, t, label, make_a, make_b)


if __name__ == "__main__":  # Blender runs --python scripts as __main__; bench_apply_kshape imports the shapes
    main()
