"""Benchmark in a real Blender window: latency of Live Update from an Edit Mode edit of a source to the rebuilt
PIP and to the next redraw (issue #13). Background Blender runs no timers, so this needs a display (Xvfb):

    Xvfb :92 -screen 0 1600x1000x24 &
    DISPLAY=:92 PIP_ADDON_PATH=$PWD/python PIPCORE_PATH=$PWD/build/cpp blender --factory-startup \
        --python cpp/bench/bench_live_latency.py -- [--rows 0,1,2,3] [--steps 10] [--out TABLE.md] [--hold 0]

For each pair (A = the first shape, B = the second, placed apart; a PIP by api.create_pip with the sources
left visible) it enters Edit Mode on A with its topmost vertex selected and then, from a timer, runs Move
(bpy.ops.transform.translate, as G does, in the 3D View) on that vertex, --steps times, 0.02 up each time,
and measures with the add-on's own handler, timer and debounce doing the work:

- edit → PIP: from just before the Move to the moment live update has written the PIP's new mesh;
- edit → drawn: to the first redraw of the 3D View after that (a POST_PIXEL draw handler);
- rebuild: the rebuild's own wall time (live.last_build_seconds), which decides the debounce;
- of it CPU: the CPU time of Blender's main thread in that flush (time.thread_time), which leaves out the time
  other processes and the software renderer's threads take the cores from it (this machine is shared);
- mesh kept: how many counted steps kept the PIP's mesh (mesh_io.keeps_topology: only positions and changed
  looks written) rather than writing a new one.

Each step checks that the PIP's Basis (t = 0, which is A) reaches exactly as high as the dragged vertex, so a
latency is only counted for a PIP that really has the new geometry. It prints the median and the maximum of
each; --out also writes the table. --hold S leaves the last pair in Edit Mode for S seconds before quitting
(to drag a vertex by hand or with xdotool and take a screenshot).
"""
import argparse
import statistics
import sys
import time
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import common  # noqa: E402  examples/common.py: enables the add-on as a legacy add-on or an extension

#: (label, A's primitive and arguments, B's primitive and arguments).
ROWS = (
    ("cube ⊕ cone 32", ("cube", {}), ("cone", {"vertices": 32})),
    ("icosphere(3) ⊕ UV sphere 32×16", ("ico_sphere", {"subdivisions": 3}),
     ("uv_sphere", {"segments": 32, "ring_count": 16})),
    ("icosphere(4) ⊕ UV sphere 40×50", ("ico_sphere", {"subdivisions": 4}),
     ("uv_sphere", {"segments": 40, "ring_count": 50})),
    ("icosphere(5) ⊕ UV sphere 64×32", ("ico_sphere", {"subdivisions": 5}),
     ("uv_sphere", {"segments": 64, "ring_count": 32})),
)
STEP = 0.02        # how far each Move lifts the vertex
SETTLE = 0.15      # quiet time after a step's redraw before the next step, seconds
TIMEOUT = 10.0     # a step that has not rebuilt by then is reported as failed


def arguments():
    """Parsed arguments after '--'."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--rows", default="0,1,2,3", help="rows of the table, comma separated")
    parser.add_argument("--steps", type=int, default=10, help="edits per pair")
    parser.add_argument("--out", default=None, help="also write the table to this Markdown file")
    parser.add_argument("--hold", type=float, default=0.0, help="seconds to stay in Edit Mode at the end")
    parser.add_argument("--trace", action="store_true", help="print what happened when, per step")
    parser.add_argument("--full", action="store_true", help="the 3D View alone in the window (less to redraw)")
    parser.add_argument("--no-overlays", action="store_true", help="turn the 3D View's overlays off")
    return parser.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])


def addon(dotted):
    """The enabled add-on's module ``dotted`` under its real name."""
    import importlib
    return importlib.import_module(f"{common.addon_module_name()}.{dotted}")


def view3d():
    """(window, area, region) of the first 3D View's main region."""
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == 'VIEW_3D')
    return window, area, next(r for r in area.regions if r.type == 'WINDOW')


def override():
    """A context override onto the 3D View, for operators run from a timer."""
    window, area, region = view3d()
    return bpy.context.temp_override(window=window, area=area, region=region)


def scene_of(row):
    """(A, the PIP object, index of A's topmost vertex) of ``row`` in an emptied scene, A in Edit Mode."""
    with override():
        if bpy.context.object is not None and bpy.context.object.mode != 'OBJECT':
            bpy.ops.object.mode_set(mode='OBJECT')
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    _, (name_a, args_a), (name_b, args_b) = ROWS[row]
    getattr(bpy.ops.mesh, f"primitive_{name_a}_add")(**args_a, location=(-1.6, 0, 0))
    a = bpy.context.active_object
    getattr(bpy.ops.mesh, f"primitive_{name_b}_add")(**args_b, location=(1.6, 0, 0), rotation=(0.3, 0.2, 0))
    b = bpy.context.active_object
    obj = addon("api").create_pip(a, b, hide_sources=False)
    scene = bpy.context.scene
    scene.display.viewport_aa = 'OFF'  # no anti-aliasing samples: one draw per change (software GL is slow)
    scene.frame_set((scene.frame_start + scene.frame_end) // 2)  # the PIP half way, between A and B
    top = int(np.argmax([v.co.z for v in a.data.vertices]))
    for other in bpy.context.view_layer.objects:
        other.select_set(other == a)
    bpy.context.view_layer.objects.active = a
    with override():
        bpy.ops.view3d.view_all()
        bpy.ops.object.mode_set(mode='EDIT')
        bpy.ops.mesh.select_all(action='DESELECT')
    import bmesh
    edit = bmesh.from_edit_mesh(a.data)
    edit.verts.ensure_lookup_table()
    edit.verts[top].select = True
    edit.select_flush(True)
    bmesh.update_edit_mesh(a.data)
    with override():
        bpy.ops.ed.undo_push(message="Set up")  # what a script did is one undo step, as the UI's clicks are
    return a, obj, top


def pip_top(obj):
    """Highest world z of the PIP's Basis (its t = 0 shape)."""
    key = obj.data.shape_keys.key_blocks[0]
    positions = np.empty(3 * len(key.data), np.float32)
    key.data.foreach_get("co", positions)
    matrix = np.array(obj.matrix_world)
    return float((positions.reshape(-1, 3).astype(np.float64) @ matrix[:3, :3].T + matrix[:3, 3])[:, 2].max())


def edit_top(a, index):
    """World z of vertex ``index`` of A's edit mesh."""
    import bmesh
    edit = bmesh.from_edit_mesh(a.data)
    edit.verts.ensure_lookup_table()
    return (a.matrix_world @ edit.verts[index].co).z


class Run:
    """The state of the measurement, advanced by one timer (each step waits for the rebuild and a redraw)."""

    HEADER = ("| pair | A faces | B faces | PIP faces | edit → PIP | edit → drawn | of it Blender drawing | "
              "edit → PIP without drawing | rebuild | of it CPU | mesh kept | steps |")

    def __init__(self, args):
        self.args, self.rows = args, [int(r) for r in args.rows.split(",")]
        self.lines = [self.HEADER, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        self.draws, self.built = [], []
        self.live = addon("live")
        flush = self.live.flush

        def timed_flush():  # live._tick calls flush() by name: this records when the new mesh is in place
            begun, cpu = time.perf_counter(), time.thread_time()
            self.trace.append(("flush", begun))
            names = flush()
            self.built.append((time.perf_counter(), names, begun, time.thread_time() - cpu))
            return names
        self.live.flush = timed_flush
        schedule = self.live.schedule

        def traced_schedule(obj):
            self.trace.append(("schedule", time.perf_counter()))
            return schedule(obj)
        self.live.schedule = traced_schedule
        self.trace = []
        window, area, region = view3d()
        self.handle = bpy.types.SpaceView3D.draw_handler_add(
            lambda: self.draws.append(time.perf_counter()), (), 'WINDOW', 'POST_PIXEL')
        self.handle_pre = bpy.types.SpaceView3D.draw_handler_add(
            lambda: self.trace.append(("draw_pre", time.perf_counter())), (), 'WINDOW', 'PRE_VIEW')
        self.row_index, self.step, self.phase = -1, 0, "next_row"

    def tick(self):
        """Timer callback: one phase of the current step; returns the next interval (None when done)."""
        try:
            return getattr(self, f"_{self.phase}")()
        except Exception:
            import traceback
            traceback.print_exc()
            return self._quit()

    def _next_row(self):
        if self.row_index < 0 and self.args.full:
            with override():
                bpy.ops.screen.screen_full_area(use_hide_panels=True)
        if self.row_index < 0 and self.args.no_overlays:
            view3d()[1].spaces.active.overlay.show_overlays = False
        self.row_index += 1
        if self.row_index > 0:
            self._report()
        if self.row_index == len(self.rows):
            return self._finish()
        self.a, self.obj, self.top = scene_of(self.rows[self.row_index])
        self.samples, self.step, self.phase = [], -1, "edit"  # step -1: a warm-up, not counted
        return 0.5

    def _edit(self):
        self.built.clear()
        self.expected = edit_top(self.a, self.top) + STEP
        self.mesh = self.obj.data.as_pointer()
        self.started = time.perf_counter()
        with override():
            bpy.ops.transform.translate(value=(0.0, 0.0, STEP))
        self.phase = "wait"
        return 0.001

    def _wait(self):
        now = time.perf_counter()
        done = [(t, begun, cpu) for t, names, begun, cpu in self.built if self.obj.name in names]
        if not done:
            if now - self.started > TIMEOUT:
                print(f"step {self.step}: no rebuild within {TIMEOUT} s", flush=True)
                return self._next_step(None)
            return 0.001
        (done, begun, cpu), = done[:1]
        drawn = [t for t in self.draws if t > done]
        if not drawn:
            return 0.001
        # Blender draws the window between the handler and the timer: the time from the first draw that
        # started after the edit to the start of the rebuild is Blender's drawing (and its buffer swap)
        draws = [t for name, t in self.trace if name == "draw_pre" and self.started < t < begun]
        drawing = begun - draws[0] if draws else 0.0
        if self.args.trace:
            events = sorted(self.trace + [("draw_post", t) for t in self.draws], key=lambda e: e[1])
            print(" ".join(f"{n}@{(t - self.started) * 1000:.0f}" for n, t in events if t >= self.started - 0.01))
        self.trace.clear()
        self.draws.clear()
        correct = abs(pip_top(self.obj) - self.expected) < 1e-5
        if not correct:
            print(f"step {self.step}: the PIP's top is {pip_top(self.obj):.6f}, the vertex's {self.expected:.6f}")
        rebuild = self.live.last_build_seconds(self.obj.name)
        sample = (done - self.started, drawn[0] - self.started, drawing, done - self.started - drawing, rebuild,
                  cpu, self.obj.data.as_pointer() == self.mesh)
        return self._next_step(sample if correct else None)

    def _next_step(self, sample):
        if self.step >= 0 and sample is not None:
            self.samples.append(sample)
        self.step += 1
        self.phase = "edit" if self.step < self.args.steps else "next_row"
        return SETTLE

    def _report(self):
        row = self.rows[self.row_index - 1]
        b = next(o for o in bpy.data.objects if o not in (self.a, self.obj))
        cells = [ROWS[row][0], f"{len(self.a.data.polygons):,}", f"{len(b.data.polygons):,}",
                 f"{len(self.obj.data.polygons):,}"]
        for column in range(6):
            values = [sample[column] * 1000 for sample in self.samples]
            cells.append(f"{statistics.median(values):.0f} ms (max {max(values):.0f})" if values else "–")
        cells.append(f"{sum(sample[6] for sample in self.samples)} of {len(self.samples)}")
        cells.append(f"{len(self.samples)}/{self.args.steps}")
        self.lines.append("| " + " | ".join(cells) + " |")
        print(self.lines[-1], flush=True)

    def _finish(self):
        if self.args.out:
            Path(self.args.out).write_text("\n".join(self.lines) + "\n")
        if self.args.hold > 0:
            self.phase = "quit"
            print(f"holding Edit Mode for {self.args.hold} s", flush=True)
            return self.args.hold
        return self._quit()

    def _quit(self):
        bpy.types.SpaceView3D.draw_handler_remove(self.handle, 'WINDOW')
        bpy.ops.wm.quit_blender()
        return None


def main():
    """Enable the add-on and start the timer that runs the measurement."""
    args = arguments()
    common.enable_addon()
    print(f"Blender {bpy.app.version_string}, {args.steps} edits per pair; median (max) in ms\n"
          + Run.HEADER, flush=True)
    run = Run(args)
    bpy.app.timers.register(run.tick, first_interval=2.0)


main()
