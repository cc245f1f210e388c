"""Exact Solid in Renders (#12): a render says how far each non-convex exact solid is, and a stop request (what
Ctrl-C feeds in background renders) stops the solid being made and puts everything back.

The PIP is a 24×12 torus → cube (the kernel cuts its solid: many progress reports at any t). What is rendered is
read by test_render_exact.Rendered; the PIP's state before and after by test_render_exact.state. The count of
pieces a finished solid tested comes from the add-on's own reports, but every check against it is an order
(a stopped solid tested fewer), never a stored value; nothing is timed.
"""
import os
import signal
import subprocess
import sys
import time

import bpy
import pytest

from helpers import add_primitive, addon_part
from test_render_exact import Rendered, scene, state  # noqa: F401  (scene: a fixture)

EVERY = 4096  # pipcore reports progress (and looks at its cancel token) every this many units (pipcore.pyi)


@pytest.fixture
def render_module(monkeypatch):
    """The add-on's render module with every kernel progress report kept (REPORT_EVERY 0) and no time of earlier
    solids: each test starts as a first render."""
    module = addon_part("render")
    monkeypatch.setattr(module, "REPORT_EVERY", 0.0)
    monkeypatch.setattr(module, "_seconds", {})
    return module


@pytest.fixture
def torus_to_cube(scene):
    """A 24×12 torus → cube plain PIP (non-convex) with Exact Solid in Renders on, frames 26 and 76 to render."""
    bpy.ops.mesh.primitive_torus_add(major_segments=24, minor_segments=12)
    a = bpy.context.active_object
    b = add_primitive("cube", "Cube", location=(3, 0, 0))
    obj = addon_part("api").create_pip(a, b)
    assert not obj.pip.stat_exact
    obj.pip.exact_in_renders = True
    scene.frame_start, scene.frame_end, scene.frame_step = 26, 76, 50
    scene.frame_set(1)
    return obj


def by_frame(reports):
    """{frame: [Progress, ...]} in the order they came."""
    frames = {}
    for report in reports:
        frames.setdefault(report.frame, []).append(report)
    return frames


def test_each_frames_solid_reports_its_progress_in_order_up_to_100_percent(torus_to_cube, scene, render_module,
                                                                          capfd):
    obj = torus_to_cube
    assert bpy.ops.render.render(animation=True) == {'FINISHED'}
    frames = by_frame(render_module.progress_reports())
    assert sorted(frames) == [26, 76]
    for frame, reports in frames.items():
        assert {r.name for r in reports} == {obj.name}
        assert reports[0].fraction == 0.0 and reports[-1].fraction == 1.0
        assert len(reports) >= 3  # start, at least one kernel report, done
        units = [r.units for r in reports]
        assert units[1:] == sorted(units[1:]) and units[-1] > 0
        seconds = [r.seconds for r in reports]
        assert seconds == sorted(seconds)
    # The first solid has no time to measure against: it says how many pieces it tested. The second measures
    # against the first's time: fractions that grow, below 100% until it is done.
    assert all(r.fraction is None for r in frames[26][1:-1])
    middle = [r.fraction for r in frames[76][1:-1]]
    assert middle == sorted(middle) and all(0.0 < f < 1.0 for f in middle)
    printed = capfd.readouterr().out
    for report in render_module.progress_reports():
        assert report.text() in printed
    assert f"PIP: exact solid of '{obj.name}' at frame 76: 100%" in printed


def test_a_convex_pip_reports_nothing(scene, render_module):
    a = add_primitive("cube", "A", location=(-1, 0, 0))
    b = add_primitive("uvsphere", "B", location=(2, 0, 0.5))
    obj = addon_part("api").create_pip(a, b)
    obj.pip.exact_in_renders = True
    assert bpy.ops.render.render(write_still=True) == {'FINISHED'}
    assert render_module.progress_reports() == []


class StopAt:
    """Calls render.request_stop() (what Ctrl-C calls) at the kernel's ``at``-th progress report of the first solid,
    or sends this process SIGINT there (``interrupt``), or (``wait``) waits there, up to 30 s with the GIL let go,
    until something else has called it (the engine watch thread: the 24×12 torus ⊕ cube takes 22 ms, the watch
    polls every 10 ms, so without the wait the solid may end first); keeps the pieces tested at that moment."""

    def __init__(self, render_module, monkeypatch, at=2, interrupt=False, wait=False):
        self.calls, self.at, self.units = 0, at, None
        meter_call = render_module._Meter.__call__

        def call(meter, units):
            self.calls += 1
            if self.calls == self.at:
                self.units = meter.base + units
                if wait:
                    deadline = time.monotonic() + 30.0
                    while not render_module._stop["asked"] and time.monotonic() < deadline:
                        time.sleep(0.002)
                else:
                    os.kill(os.getpid(), signal.SIGINT) if interrupt else render_module.request_stop()
            return meter_call(meter, units)
        monkeypatch.setattr(render_module._Meter, "__call__", call)


def full_count(render_module, obj, scene):
    """Pieces the solid at frame 26 tests when nothing stops it (a still rendered first)."""
    scene.frame_set(26)
    assert bpy.ops.render.render(write_still=True) == {'FINISHED'}
    scene.frame_set(1)
    return render_module.progress_reports()[-1].units


def test_a_stop_request_stops_the_solid_renders_the_pip_as_it_is_and_puts_everything_back(
        torus_to_cube, scene, render_module, monkeypatch):
    obj = torus_to_cube
    full = full_count(render_module, obj, scene)
    before = state(obj)
    stop = StopAt(render_module, monkeypatch)
    earlier = len(render_module.reports())
    with Rendered(obj) as rendered:
        assert bpy.ops.render.render(animation=True) == {'FINISHED'}
    # The kernel stopped within one progress interval of the request, long before the solid was done.
    reports = render_module.progress_reports()
    assert stop.units is not None and reports[-1].units <= stop.units + EVERY < full
    assert all(r.fraction != 1.0 for r in reports) and {r.frame for r in reports} == {26}
    # Both frames render the PIP as it is (no solid is made after the request), one report says why.
    assert [r["frame"] for r in rendered.frames] == [26, 76]
    assert all(r["mesh"] == before["mesh"][0] for r in rendered.frames)
    stopped = [m for m in render_module.reports()[earlier:] if "asked to stop" in m]
    assert len(stopped) == 1 and f"'{obj.name}'" in stopped[0] and "frame 26" in stopped[0]
    assert state(obj) == before and render_module.swapped() == []
    # The next render makes solids again.
    monkeypatch.undo()
    monkeypatch.setattr(render_module, "REPORT_EVERY", 0.0)
    monkeypatch.setattr(render_module, "_seconds", {})
    assert bpy.ops.render.render(write_still=True) == {'FINISHED'}
    assert render_module.progress_reports()[-1].fraction == 1.0


CHILD = "PIP_RENDER_SIGINT_CHILD"


@pytest.mark.skipif(os.environ.get(CHILD) != "1", reason="runs in the Blender that the next test starts")
def test_child_ctrl_c_during_a_solid(torus_to_cube, scene, render_module, monkeypatch):
    """In a Blender of its own (a second Ctrl-C would end it): SIGINT in the middle of a solid."""
    obj = torus_to_cube
    before = state(obj)
    stop = StopAt(render_module, monkeypatch, interrupt=True)
    cancels = []
    def on_cancel(*args):
        cancels.append(render_module.swapped())
    bpy.app.handlers.render_cancel.insert(0, on_cancel)
    try:
        with Rendered(obj) as rendered:
            bpy.ops.render.render(animation=True)  # 3.4 says FINISHED, 4.3 CANCELLED
    finally:
        bpy.app.handlers.render_cancel.remove(on_cancel)
    reports = render_module.progress_reports()
    print(f"CHILD: cancels={cancels} frames={[r['frame'] for r in rendered.frames]} "
          f"stopped_at={stop.units} last={reports[-1].units} restored={state(obj) == before}")
    # Blender's own handler ran too: its break flag stopped the render before the frame was drawn.
    assert cancels == [[]] and rendered.frames == []
    assert reports[-1].units <= stop.units + EVERY and reports[-1].fraction != 1.0
    assert any("asked to stop" in m for m in render_module.reports())
    assert state(obj) == before and render_module.swapped() == []


def test_ctrl_c_in_a_background_render_stops_the_solid_and_the_render(tmp_path):
    """Today's Blender (3.4, 4.3) keeps Ctrl-C from Python in background mode: its handler only sets the break
    flag, seen after the frame. The add-on puts its own in front while a solid is made (compat.interrupts_to)."""
    here = os.path.dirname(os.path.abspath(__file__))
    env = dict(os.environ, **{CHILD: "1"})
    command = [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
               os.path.join(here, "run.py"), "--", "-q", "-s", "-p", "no:cacheprovider", "-k", "test_child_ctrl_c",
               f"--basetemp={tmp_path / 'child'}"]
    finished = subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
    output = finished.stdout + finished.stderr
    assert finished.returncode == 0, output[-3000:]
    assert "1 passed" in output and "CHILD: cancels=[[]] frames=[]" in output, output[-3000:]
    assert "Sent an internal break event" in output  # Blender's own handler, chained after the add-on's
    sys.stdout.write(output[-500:])


def test_the_engine_drawing_the_frame_is_found_and_says_whether_to_stop(scene, render_module):
    """What Esc detection in a window rests on: in frame_change_post of a render with a Python engine (Cycles) the
    engine drawing the frame is a Python object with a working test_break() (False: nobody asked to stop), and a
    Workbench render has none."""
    found = {}

    def look(scene, depsgraph=None):
        if depsgraph is not None and depsgraph.mode == 'RENDER':
            engines = render_module._python_engines(scene)
            found[scene.render.engine] = [(e.bl_idname, e.test_break(), e.is_animation) for e in engines]
    bpy.app.handlers.frame_change_post.append(look)
    try:
        assert bpy.ops.render.render(write_still=True) == {'FINISHED'}  # Workbench
        scene.render.engine = 'CYCLES'
        scene.cycles.samples, scene.cycles.use_denoising = 1, False
        scene.render.resolution_x, scene.render.resolution_y = 8, 6
        scene.frame_start = scene.frame_end = 1
        assert bpy.ops.render.render(animation=True) == {'FINISHED'}
    finally:
        bpy.app.handlers.frame_change_post.remove(look)
    assert found == {'BLENDER_WORKBENCH': [], 'CYCLES': [('CYCLES', False, True)]}


class Engine:
    """Stands in for a render engine: test_break() says True once ``ready()`` does (counting the calls after)."""

    def __init__(self, ready):
        self.ready, self.after = ready, None

    def test_break(self):
        if self.after is not None:
            self.after += 1
        elif self.ready():
            self.after = 0
        return self.after is not None


def test_an_engine_that_asks_to_stop_stops_the_solid_and_everything_is_put_back(torus_to_cube, scene,
                                                                                 render_module, monkeypatch):
    """Esc in a window under Cycles: the engine's test_break() turns True while the solid is made (while the
    kernel waits at its 2nd progress report, so the solid cannot end first under load); the watch thread (which
    polls while the kernel runs without the GIL) calls request_stop."""
    obj = torus_to_cube
    full = full_count(render_module, obj, scene)
    before = state(obj)
    wait = StopAt(render_module, monkeypatch, wait=True)
    engine = Engine(ready=lambda: wait.units is not None)  # Esc while the kernel is at its 2nd report
    monkeypatch.setattr(render_module, "_python_engines", lambda scene, exclude=None: [engine])
    monkeypatch.setattr(render_module._EngineWatch, "POLL", 0.01)
    earlier = len(render_module.reports())
    with Rendered(obj) as rendered:
        assert bpy.ops.render.render(animation=True) == {'FINISHED'}
    reports = render_module.progress_reports()
    assert engine.after == 0  # it stopped asking once it was told
    assert all(r.fraction != 1.0 for r in reports) and reports[-1].units <= wait.units + EVERY < full
    assert all(r["mesh"] == before["mesh"][0] for r in rendered.frames) and len(rendered.frames) == 2
    assert sum("asked to stop at frame 26" in m for m in render_module.reports()[earlier:]) == 1
    assert state(obj) == before and render_module.swapped() == []


def test_the_status_timer_shows_the_running_solid_and_then_blenders_own_text(render_module, monkeypatch):
    """status_timer (a window's timer; callable anywhere) reads the meter of the solid being made and hands its
    text to every window, then None once no solid is made; background mode has no windows to show it in."""
    class Meter:
        def now(self):
            return render_module.Progress("PIP", 3.0, 0.25, 4096, 1.5)
    monkeypatch.setattr(render_module, "_live", [Meter()])
    monkeypatch.setattr(render_module, "_shown", [None])
    render_module.status_timer()
    assert render_module._shown[0] == "PIP: exact solid of 'PIP' at frame 3: 25% (1.5 s)"
    render_module._live[0] = None
    assert render_module.status_timer() > 0
    assert render_module._shown[0] is None


def test_removed_datablocks_do_not_keep_the_engines_from_being_looked_for(scene, render_module):
    """The garbage collector's list holds wrappers of removed datablocks, which on Blender 3.4 raise ReferenceError
    when asked for their class (isinstance; 4.3 answers): the search must pass them by (on 3.4 a whole suite's
    leftovers broke every solid)."""
    mesh = bpy.data.meshes.new("Removed")
    wrapper = mesh  # noqa: F841  (kept: it stays in gc's list, removed)
    bpy.data.meshes.remove(mesh)
    assert render_module._python_engines(scene) == []
