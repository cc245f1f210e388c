"""Benchmark inside Blender: Apply PIP at Frame on non-convex plain PIPs (issue #12), and where it fails today.

    blender -b --factory-startup --python-exit-code 1 --python cpp/bench/bench_apply_general.py -- [--t 0.5]
        [--large]

For each pair (a Blender torus, major × minor segments, radii 1 and 0.35, at the origin; a Blender cube of side
``side`` at ``location`` turned by ``turn`` about z; with --large also tori 48×24 and 100×100 ⊕ Blender's UV
sphere at (3, 0, 0): bench_render_stop.py's pair, with these radii) it makes the general PIP with the add-on's
API and prints, at frame t·100 + 1 of 1..101: the PIP's faces; pipcore.general_family_boundary alone on the
family the mesh holds (the shapes rebuilt from it: core.exact_solid; CPU seconds, pieces it kept); the add-on's
solid after merging coplanar pieces of one PIP face and welding what float32 cannot tell apart (faces);
api.apply_at_frame in all (CPU seconds: the kernel, the merge, the weld, the looks, writing the mesh) and its
multiple of its own kernel call's time (two runs of one call differ by up to 20 % here); or the kernel's
GeometryError. Wall seconds and the wall multiple are in brackets: the kernel runs in threads (PIPCORE_THREADS,
default one per core), so its CPU seconds exceed its wall seconds and the two multiples differ. The last column
is the one-minute load average after the row. Each input is Blender's own float32 data.
"""
import importlib
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from kernel_timing import kernel_timed  # noqa: E402

#: (major, minor, cube side, cube location, cube turn about z); a side of None: the UV sphere instead
PAIRS = [(12, 8, 1.0, (0, 0, 0), 0.0), (12, 8, 0.3, (0, 0, 0), 0.0), (12, 8, 0.6, (0.2, -0.1, 0.15), 0.3),
         (12, 7, 0.6, (0.2, -0.1, 0.15), 0.0), (24, 12, 1.0, (0, 0, 0), 0.0), (24, 12, 0.6, (0.2, -0.1, 0.15), 0.3)]
LARGE = [(48, 24, None, (3, 0, 0), 0.0), (100, 100, None, (3, 0, 0), 0.0)]


def pair_pip(api, major, minor, side, location, turn):
    """A new scene's general PIP of the torus and the cube (or the UV sphere), frames 1..101."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = 1, 101
    bpy.ops.mesh.primitive_torus_add(major_segments=major, minor_segments=minor, major_radius=1.0, minor_radius=0.35)
    a = bpy.context.active_object
    if side is None:
        bpy.ops.mesh.primitive_uv_sphere_add(location=location)
    else:
        bpy.ops.mesh.primitive_cube_add(size=side, location=location, rotation=(0, 0, turn))
    return api.create_pip(a, bpy.context.active_object, method="general")


def row(addon, t, pair):
    """One printed line for ``pair`` at ``t``."""
    api, mesh_io = addon.api, addon.mesh_io
    X, native = addon.core.exact_solid, addon.core.interpolate.native
    obj = pair_pip(api, *pair)
    family = mesh_io.read_family(obj.data)
    other = "UV sphere" if pair[2] is None else f"cube {pair[2]:g}" + (f" at {pair[3]}" if any(pair[3]) else "")
    label = f"torus {pair[0]}×{pair[1]} ⊕ {other}" + (f" turned {pair[4]:g}" if pair[4] else "")
    ids = X.vertex_ids(family)
    a, b = X.shape_polyhedron(family, ids, 0), X.shape_polyhedron(family, ids, 1)
    started, wall = time.process_time(), time.perf_counter()
    try:
        found = native().general_family_boundary(a, b, family.controls, ids, family.face_sizes, family.face_indices,
                                                 family.face_dims.astype("int32"), t)
    except ValueError as exc:
        return f"| {label} | {len(obj.data.polygons):,} | fails after {time.process_time() - started:.1f} s: {exc} |"
    kernel, kernel_wall = time.process_time() - started, time.perf_counter() - wall
    spent, walls = [], []
    with kernel_timed(native(), spent, walls):
        started, wall = time.process_time(), time.perf_counter()
        copy = api.apply_at_frame(obj, round(100 * t) + 1)
        total, total_wall = time.process_time() - started, time.perf_counter() - wall
    return (f"| {label} | {len(obj.data.polygons):,} | {kernel:.3f} s ({kernel_wall:.3f} s), {found.num_faces:,} "
            f"pieces | {len(copy.data.polygons):,} faces, {total:.3f} s ({total_wall:.3f} s) | "
            f"{total / sum(spent):.2f}× ({total_wall / sum(walls):.2f}×) | {os.getloadavg()[0]:.1f} |")


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    t = float(argv[argv.index("--t") + 1]) if "--t" in argv else 0.5
    addon = common.enable_addon()
    for part in ("api", "mesh_io", "core.exact_solid", "core.interpolate"):
        importlib.import_module(f"{addon.__name__}.{part}")
    threads = os.environ.get("PIPCORE_THREADS", "unset: one per core")
    print(f"Apply PIP at Frame on non-convex PIPs at t = {t:g}, Blender {bpy.app.version_string} (CPU seconds, "
          f"wall in brackets; load {os.getloadavg()[0]:.1f}; PIPCORE_THREADS {threads})\n")
    print("| pair | PIP faces | general_family_boundary | apply_at_frame (merged solid) | apply / its kernel call "
          "| load after |")
    print("|---|---:|---:|---:|---:|---:|")
    for pair in PAIRS + (LARGE if "--large" in argv else []):
        print(row(addon, t, pair), flush=True)


main()
