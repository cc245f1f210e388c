"""Benchmark inside Blender: how soon Ctrl-C stops a background render that is making an exact solid (issue #12).

    blender -b --factory-startup --python-exit-code 1 --python cpp/bench/bench_render_stop.py -- [--major 48]
        [--minor 24] [--frame 50] [--after 0.5 3 6]

A Blender torus (major × minor segments) → UV sphere plain PIP (non-convex) with Exact Solid in Renders on is
rendered as a Workbench still at ``frame`` of 1..250 in a fresh Blender per run (Blender's own Ctrl-C handler
kills the process at the second Ctrl-C). It prints the solid's time and the add-on's progress reports with no
interrupt, then for each delay in ``--after`` it sends SIGINT that many seconds after the solid began and prints
how long the render took from the SIGINT to render_cancel, whether the solid was stopped (the add-on's report)
and whether the PIP got its own mesh back. The run with no interrupt also gives the render's CPU seconds as a
multiple of those of the kernel's call in it (pipcore.general_family_boundary: the rest is the add-on's and
Blender's own), and its wall seconds as a multiple of the kernel's wall seconds (the kernel runs in threads:
PIPCORE_THREADS, default one per core, is passed on to each run).
"""
import argparse
import importlib
import os
import signal
import subprocess
import sys
import threading
import time

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from kernel_timing import kernel_timed  # noqa: E402

CHILD = "PIP_BENCH_STOP_AFTER"


def options():
    parser = argparse.ArgumentParser()
    parser.add_argument("--major", type=int, default=48)
    parser.add_argument("--minor", type=int, default=24)
    parser.add_argument("--frame", type=int, default=50)
    parser.add_argument("--after", type=float, nargs="*", default=[0.5, 3.0, 6.0])
    return parser.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])


def scene_with_pip(addon, args):
    """The default scene's camera and light, Workbench 64 × 48, the torus → sphere PIP at ``args.frame``."""
    scene = bpy.context.scene
    for obj in [o for o in scene.objects if o.type == 'MESH']:
        bpy.data.objects.remove(obj)
    scene.render.engine = 'BLENDER_WORKBENCH'
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 64, 48, 100
    scene.render.filepath = "/tmp/pip_bench_render_stop_"
    bpy.ops.mesh.primitive_torus_add(major_segments=args.major, minor_segments=args.minor)
    a = bpy.context.active_object
    bpy.ops.mesh.primitive_uv_sphere_add(location=(3, 0, 0))
    obj = addon.api.create_pip(a, bpy.context.active_object)
    obj.pip.exact_in_renders = True
    scene.frame_set(args.frame)
    return scene, obj


def child(addon, args, after):
    """One render; with ``after`` >= 0, SIGINT that many seconds after the solid began (from a thread)."""
    render = importlib.import_module(addon.__name__ + ".render")
    scene, obj = scene_with_pip(addon, args)
    own = obj.data.name
    times = {}
    meter_init = render._Meter.__init__

    def began(meter, *a):
        meter_init(meter, *a)
        times["began"] = time.monotonic()
        if after >= 0:
            threading.Timer(after, lambda: (times.setdefault("sent", time.monotonic()),
                                            os.kill(os.getpid(), signal.SIGINT))).start()
    render._Meter.__init__ = began
    bpy.app.handlers.render_cancel.insert(0, lambda *x: times.setdefault("cancel", time.monotonic()))
    spent, walls = [], []
    pipcore = importlib.import_module(addon.__name__ + ".core.interpolate").native()
    with kernel_timed(pipcore, spent, walls):
        start, cpu = time.monotonic(), time.process_time()
        bpy.ops.render.render(write_still=True)
        end, cpu = time.monotonic(), time.process_time() - cpu
    stopped = any("asked to stop" in m for m in render.reports())
    last = render.progress_reports()[-1] if render.progress_reports() else None
    if after < 0:
        wall = end - start
        print(f"RESULT no interrupt: render {wall:.2f} s wall ({wall / sum(walls):.2f}× the kernel's "
              f"{sum(walls):.2f} s in it), {cpu:.2f} s CPU ({cpu / sum(spent):.2f}× the kernel's {sum(spent):.2f} s), "
              f"solid {last.seconds:.2f} s, {last.units:,} pieces tested, {len(render.progress_reports())} reports; "
              f"load {os.getloadavg()[0]:.1f}")
    else:
        latency = times.get("cancel", end) - times["sent"]
        print(f"RESULT SIGINT {after:.1f} s into the solid: render_cancel {latency:.2f} s after it "
              f"(solid stopped: {stopped}, pieces tested {last.units:,}); own mesh back: {obj.data.name == own}")


def main():
    args = options()
    addon = common.enable_addon()
    if os.environ.get(CHILD) is not None:
        child(addon, args, float(os.environ[CHILD]))
        return
    print(f"Blender {bpy.app.version_string}; torus {args.major}×{args.minor} → UV sphere, frame {args.frame} of "
          f"1..250; load {os.getloadavg()[0]:.1f}; PIPCORE_THREADS {os.environ.get('PIPCORE_THREADS', 'unset')}")
    for after in [-1.0] + args.after:
        command = [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                   os.path.abspath(__file__), "--"] + sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv \
            else [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                  os.path.abspath(__file__)]
        finished = subprocess.run(command, env=dict(os.environ, **{CHILD: str(after)}), capture_output=True,
                                  text=True, timeout=900)
        lines = [line for line in finished.stdout.splitlines() if line.startswith("RESULT")]
        print(lines[0][7:] if lines else f"no result (exit {finished.returncode}): {finished.stderr[-500:]}")


main()
