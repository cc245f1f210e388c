"""Exact Solid in Renders (issue #12): a final render gives each opted-in PIP its exact solid at the frame being
rendered, and afterwards puts everything back as it was. A convex PIP's solid takes milliseconds; a non-convex
one's is cut by the kernel at each frame (a Bézier PIP's, patch's or sequence's folded from pair sums; api.
exact_solid_maker serves every kind: seconds per frame on large pairs). A frame whose solid cannot be made
(pipcore.GeometryError) renders the PIP as it is, with one report naming the PIP, its kind, the frame and why.

How Blender calls the render handlers, measured with ``blender -b -f`` / ``-a`` on 3.4 and 4.3 alike (each gets
(scene, depsgraph), the depsgraph None except where said): render_init once; then for each frame render_pre,
frame_change_pre, frame_change_post with the render's own depsgraph (mode 'RENDER') evaluated at that frame, the
engine's render, render_post; render_complete or render_cancel once at the end. The render depsgraph does not
write its animation back to the file's datablocks (a shape key's value reads what the viewport last set), so the
weights are read from the Key evaluated in that depsgraph, and a mesh given to the object in frame_change_post
is evaluated again before the engine draws it (checked on both Blenders with Workbench renders). The viewport's
depsgraph has mode 'VIEWPORT' and viewport drawing calls no render handler, so nothing happens there.

The swap is ``obj.data = solid`` (a new mesh made by api.exact_solid_maker): the PIP's own mesh, with its shape
keys and their keyframes, is never written; while it has no user it keeps a fake user, so nothing can free it.
It is put back at render_post (the next frame makes its own solid), render_cancel and render_complete, around
every file save (the solid has no user then, so no file holds it), and at the first frame change outside a
render (a render that failed without telling). In a window, F12 runs these handlers on the render thread: Blender's
documentation asks for Render > Lock Interface when handlers change data, and turning the option on sets it.

Progress and stopping (what Blender 3.4 and 4.3 allow a render handler; both alike). A non-convex solid reports
its progress (Progress, progress_reports()): printed to the console at its start, at most every REPORT_EVERY
seconds while the kernel reports, and at 100%; as a share of the time this PIP's last solid took (the first one
says the pieces tested so far). In a window the handler's thread must not touch the UI, and RenderEngine.
update_stats / update_progress belong to the engine drawing the frame, which is a Python object only for Python
engines (Cycles). But Blender runs bpy.app.timers on the main thread during F12, interface locked or not, so
status_timer shows the same text in every window's status bar and in the Render Result's header. request_stop()
stops the solid being made through its pipcore.CancelToken (at the kernel's next progress report, or between two
vertex groups of exact_solid.welded_as_stored) and makes no more in this render: the PIPs render as they are,
with one report. Who calls it:
- Ctrl-C in background mode (``blender -b -a``): the handlers run on the main thread, and Blender's own SIGINT
  handler only sets its break flag, which the render reads after the frame, so before this the solid ran to its
  end first (16 s on a 10,000-face pair). While a solid is made compat.interrupts_to puts a Python handler in
  front that calls request_stop and then Blender's (the render stops, render_cancel restores): 0.2-0.6 s from the
  Ctrl-C to render_cancel at any moment of an 8 s solid (cpp/bench/bench_render_stop.py).
- Esc in a window, with a Python render engine (Cycles): that engine exists during frame_change_post and its
  test_break() reads Blender's break flag and the render job's stop flag; _EngineWatch polls it from a thread
  while the solid is made (0.09 s from Esc to render_cancel, interface locked, Blender 3.4 and 4.3 under Xvfb).
- Esc in a window with Workbench or Eevee: not possible. Their engines have no Python object, Python can read
  neither flag otherwise (no bpy attribute; bpy.app.is_job_running('RENDER') stays True until the handler
  returns), and with the interface locked Blender calls no Python operator, modal or keymap
  (wm_handler_operator_call skips them: a modal operator saw no Esc while a timer ran 27 times). Esc then stops
  the render once the solid is made, as before, and everything is put back (render_cancel).
"""
import time
import traceback
from contextlib import nullcontext
from dataclasses import dataclass

import bpy

from . import api, compat, mesh_io
from .core.interpolate import monitored, native

_rendering = [False]  # between render_init and render_complete / render_cancel
_makers = {}          # PIP object name → api.exact_solid_maker for this render (None: it failed, reported)
_reported = set()     # (PIP object name, message) reported during this render
_reports = []         # every report made, oldest first (read by reports())
_swaps = {}           # PIP object name → _Swap, while its exact solid stands in for its mesh
_set_aside = []       # the swaps undone for a file save, done again after it
_progress = []        # the Progress reports of this render, oldest first (read by progress_reports())
_seconds = {}         # PIP object name → seconds its last exact solid took: the next one's 100% (kept across renders)
_stop = {"asked": False, "token": None, "at": None}  # request_stop() was called in this render; the running
#                                                   solid's CancelToken; the frame whose solid it stopped
_engines_before = set()  # ids of the Python render engines there at render_init (viewports'): never asked
_live = [None]        # the _Meter of the solid being made (the status bars show its progress)
_shown = [None]       # the text the status bars show now (None: Blender's own)
REPORT_EVERY = 1.0    # seconds between two progress reports of one solid (tests set 0: every kernel report)


@dataclass
class _Swap:
    obj: bpy.types.Object
    mesh: bpy.types.Mesh   # the PIP's own mesh, untouched
    solid: bpy.types.Mesh  # the exact solid rendered in its place
    fake_user: bool        # mesh.use_fake_user before the swap


@dataclass(frozen=True)
class Progress:
    """How far an exact solid being made is: ``seconds`` since it began, ``units`` the pieces the kernel tested so
    far, and ``fraction`` in [0, 1) the share of the time this PIP's last solid took (None before its first: the
    pieces then say how far it is); 1.0 when the solid is done. Time, not pieces: nothing reports while the pieces
    are joined and welded (a 48×24 torus ⊕ UV sphere at frame 50: pieces counted in the first 2 of 12 s)."""
    name: str
    frame: float
    fraction: object
    units: int
    seconds: float

    def text(self):
        """The report as the console and the status bar show it."""
        head = f"PIP: exact solid of '{self.name}' at frame {self.frame:g}"
        if self.fraction is None:
            return f"{head}: {self.units:,} pieces tested ({self.seconds:.1f} s)"
        return f"{head}: {100 * self.fraction:.0f}% ({self.seconds:.1f} s)"


class _Meter:
    """The kernel's progress callback for one solid (core.interpolate.monitored): it adds up the pieces tested
    (a Bézier PIP's or patch's solid is several kernel calls, each counting from 0) and reports (prints and keeps)
    at the start, at kernel reports at most every REPORT_EVERY seconds, and at the end (report_end)."""

    def __init__(self, obj, frame):
        self.name, self.frame, self.expected = obj.name, frame, _seconds.get(obj.name)
        self.start, self.base, self.last, self.reported = time.monotonic(), 0, 0, None
        self.report(self.now(0.0))

    def now(self, fraction=None):
        """The Progress at this moment (``fraction`` given: that one)."""
        seconds = time.monotonic() - self.start
        if fraction is None and self.expected:
            fraction = min(seconds / self.expected, 0.99)
        return Progress(self.name, self.frame, fraction, self.base + self.last, seconds)

    def __call__(self, units):
        if units < self.last:  # a new kernel call
            self.base += self.last
        self.last = units
        if time.monotonic() - self.reported >= REPORT_EVERY:
            self.report(self.now())

    def report(self, entry):
        self.reported = time.monotonic()
        _progress.append(entry)
        print(entry.text(), flush=True)

    def report_end(self):
        """The solid is made: 100%, and its time is the next solid's measure."""
        done = self.now(1.0)
        _seconds[self.name] = max(done.seconds, 1e-6)
        self.report(done)


def progress_reports():
    """The progress reports (Progress) of the exact solids made in this render or the last, oldest first."""
    return list(_progress)


def request_stop():
    """Stop the exact solid being made (within one kernel progress report) and make no more in this render: the
    PIPs render as they are, with one report each. What Ctrl-C calls in background renders (compat.interrupts_to);
    safe from any thread."""
    _stop["asked"] = True
    token = _stop["token"]
    if token is not None:
        token.cancel()


def reports():
    """The messages the render option printed (most recent last), for scripts and tests."""
    return list(_reports)


def swapped():
    """Names of the PIPs whose exact solid stands in for their mesh right now."""
    return sorted(_swaps)


def opted_in(scene):
    """The PIP objects of ``scene`` with Exact Solid in Renders on."""
    return [obj for obj in scene.objects if obj.type == 'MESH' and obj.pip.is_pip and obj.pip.exact_in_renders]


def _report_once(obj, message):
    """Print ``message`` about ``obj`` once per render (the console is where a render's messages go)."""
    if (obj.name, message) in _reported:
        return
    _reported.add((obj.name, message))
    _reports.append(message)
    print(f"PIP: {message}")


def _maker(obj):
    """The exact solid maker of ``obj`` for this render, made at its first frame; None when it cannot be made."""
    if obj.name not in _makers:
        try:
            _makers[obj.name] = api.exact_solid_maker(obj)
        except api.PipError as exc:
            _makers[obj.name] = None
            _report_once(obj, f"'{obj.name}' is rendered as it is, not as its exact solid: {exc}")
    return _makers[obj.name]


def _swap(obj, depsgraph):
    """Give ``obj`` its exact solid at the frame ``depsgraph`` (the render's) is evaluated at."""
    make = _maker(obj)
    if make is None:
        return
    old = _swaps.get(obj.name)
    mesh = old.mesh if old else obj.data
    key = depsgraph.id_eval_get(mesh.shape_keys)
    solid = _make(obj, make, mesh_io.key_block_weights(key), depsgraph.scene.frame_current +
                  depsgraph.scene.frame_subframe)
    if solid is None:
        return
    if old:  # a second evaluation of the same frame (motion blur steps): the newer solid replaces the older
        obj.data = solid
        bpy.data.meshes.remove(old.solid)
        old.solid = solid
        return
    _swaps[obj.name] = _Swap(obj, mesh, solid, mesh.use_fake_user)
    mesh.use_fake_user = True
    obj.data = solid


def _make(obj, make, weights, frame):
    """make(weights) for ``obj`` at ``frame``, the kernel's progress reported (_Meter) and stopped by request_stop
    (and Ctrl-C in background mode); None, reported once, when it fails or is stopped."""
    def stopped(at):
        _report_once(obj, f"'{obj.name}' is rendered as it is, not as its exact solid: the render was asked to "
                          f"stop" + (f" at frame {at:g}" if at is not None else ""))
    if _stop["asked"]:
        stopped(_stop["at"])
        return None
    convex = api.exact_solid_is_convex(obj)  # milliseconds: nothing to report
    _live[0] = meter = None if convex else _Meter(obj, frame)
    _stop["token"] = token = native().CancelToken()
    if _stop["asked"]:  # asked between the check above and the token
        token.cancel()
    interrupts = compat.interrupts_to(request_stop) if bpy.app.background else nullcontext()
    watch = nullcontext() if convex else _EngineWatch(_python_engines(bpy.context.scene))
    try:
        with monitored(progress=meter, cancel=token), interrupts, watch:
            solid = make(weights, f"{obj.name} exact solid (render)", frame)
    except native().Cancelled:
        _stop["at"] = frame
        stopped(frame)
        return None
    except api.PipError as exc:
        _report_once(obj, f"'{obj.name}' is rendered as it is, not as its exact solid: {exc}")
        return None
    finally:
        _stop["token"], _live[0] = None, None
    if meter is not None:
        meter.report_end()
    return solid


def _python_engines(scene, exclude=None):
    """The render engines of ``scene``'s engine type that are Python objects (Cycles, add-on engines; Workbench's
    and Eevee's are not) and were not there at render_init (``exclude``: ids, by default those): during
    frame_change_post the one drawing this frame (measured on 3.4 and 4.3: one CyclesRender, test_break()
    working, is_animation set), alive until the frame is drawn. Taken from the garbage collector's list, as
    Blender names no current engine; searched only when the scene's engine is a Python class (the list holds
    ~70,000 objects: 6-17 ms a search, twice a render)."""
    import gc
    classes = set(_subclasses(bpy.types.RenderEngine, scene.render.engine))
    if not classes:
        return []
    exclude = _engines_before if exclude is None else exclude
    engines = []
    for candidate in gc.get_objects():
        # type(), not isinstance(): the list holds wrappers of removed datablocks, whose __class__ raises
        if type(candidate) in classes and id(candidate) not in exclude:
            try:  # some are not (or no longer) bound to an engine of Blender's: they have no RNA functions
                if candidate.bl_idname == scene.render.engine and callable(candidate.test_break):
                    engines.append(candidate)
            except (AttributeError, ReferenceError):
                pass
    return engines


def _subclasses(cls, idname):
    """The classes under ``cls`` (at any depth) whose bl_idname is ``idname``."""
    for sub in cls.__subclasses__():
        if getattr(sub, "bl_idname", None) == idname:
            yield sub
        yield from _subclasses(sub, idname)


class _EngineWatch:
    """While the block runs (a solid being made), a thread asks the Python render engines (_python_engines)
    test_break() every POLL seconds, and calls request_stop() once one says the render is to stop: Esc in a window
    (Blender's break flag, the render job's stop flag), its status bar's cancel button, Ctrl-C in background
    mode. The kernel releases the GIL, so the thread runs while it cuts."""
    POLL = 0.1

    def __init__(self, engines):
        self.engines, self.done, self.thread = engines, None, None

    def __enter__(self):
        import threading
        if self.engines:
            self.done = threading.Event()
            self.thread = threading.Thread(target=self._watch, args=(self.done,), name="PIP render stop",
                                           daemon=True)
            self.thread.start()
        return self

    def _watch(self, done):
        while not done.wait(self.POLL):
            try:
                stop = any(engine.test_break() for engine in self.engines)
            except (AttributeError, ReferenceError):  # the engine is gone: the render is over
                return
            if stop:
                request_stop()
                return

    def __exit__(self, *exc):
        if self.thread is not None:  # the engines are alive until the frame is drawn: let go of them before
            self.done.set()
            self.thread.join()
        self.engines = []


def restore():
    """Put every PIP's own mesh back and delete the exact solids (safe to call at any time). Newest first: PIPs
    that share one mesh (linked duplicates) then leave its fake user as the first swap found it."""
    for swap in reversed(list(_swaps.values())):
        try:
            swap.obj.data = swap.mesh
            swap.mesh.use_fake_user = swap.fake_user
            bpy.data.meshes.remove(swap.solid)
        except ReferenceError:  # the file was replaced under the render: nothing of it is left to restore
            pass
    _swaps.clear()


def _end():
    """The render is over: restore, and forget what this render read and reported."""
    restore()
    _rendering[0] = False
    _makers.clear()
    _reported.clear()
    _stop["asked"], _stop["at"] = False, None


@bpy.app.handlers.persistent
def on_render_init(scene, depsgraph=None):
    """render_init: a final render starts (F12, blender -b -f / -a)."""
    _end()
    _progress.clear()
    _rendering[0] = True
    # Engines there before the render's first are the viewports' (the main thread may free them at any time).
    _engines_before.clear()
    if opted_in(scene):
        _engines_before.update(id(engine) for engine in _python_engines(scene, exclude=()))
    if not bpy.app.background and not scene.render.use_lock_interface:
        for obj in opted_in(scene):
            _report_once(obj, f"'{obj.name}' gets its exact solid during the render: turn on Render > Lock "
                              f"Interface, or Blender may crash if the file is edited while it renders")


@bpy.app.handlers.persistent
def on_frame_change_post(scene, depsgraph=None):
    """frame_change_post: in a render's depsgraph, swap in the exact solids; outside a render, restore leftovers
    (never raises: Blender would print a traceback for every frame)."""
    if _rendering[0] and depsgraph is not None and depsgraph.mode == 'RENDER':
        for obj in opted_in(scene):
            try:
                _swap(obj, depsgraph)
            except Exception:  # one PIP's failure must not keep the others from their solids
                traceback.print_exc()
    elif not _rendering[0] and _swaps:
        try:
            restore()
        except Exception:
            traceback.print_exc()


@bpy.app.handlers.persistent
def on_render_post(scene, depsgraph=None):
    """render_post: one frame is rendered; its solids go (the next frame makes its own)."""
    restore()


@bpy.app.handlers.persistent
def on_render_end(scene, depsgraph=None):
    """render_complete and render_cancel: the render is over, finished or not."""
    _end()


@bpy.app.handlers.persistent
def on_save_pre(*args):
    """save_pre: no file may hold a swapped mesh; the PIPs get their own meshes back for the save (newest first,
    as in restore)."""
    for swap in reversed(list(_swaps.values())):
        swap.obj.data = swap.mesh
        swap.mesh.use_fake_user = swap.fake_user
    _set_aside.extend(_swaps.values())
    _swaps.clear()


@bpy.app.handlers.persistent
def on_save_post(*args):
    """save_post: a render still going on gets the solids back that on_save_pre took away."""
    for swap in _set_aside:
        _swaps[swap.obj.name] = swap
        swap.mesh.use_fake_user = True
        swap.obj.data = swap.solid
    _set_aside.clear()
    if not _rendering[0]:
        restore()


@bpy.app.handlers.persistent
def on_load_pre(*args):
    """load_pre: the file is replaced; put back what can be, forget the rest."""
    try:
        _end()
    except Exception:
        traceback.print_exc()


HANDLERS = (("render_init", on_render_init), ("frame_change_post", on_frame_change_post),
            ("render_post", on_render_post), ("render_complete", on_render_end), ("render_cancel", on_render_end),
            ("save_pre", on_save_pre), ("save_post", on_save_post), ("load_pre", on_load_pre))


def status_timer():
    """bpy.app.timers, in a window: the status bar of every window and the header of the Render Result show how
    far the exact solid being made is (the render thread must not touch the UI; Blender runs timers on the main
    thread during F12, interface locked or not), and Blender's own text again once no solid is being made."""
    meter = _live[0]
    text = meter.now().text() if meter is not None else None
    if text != _shown[0]:
        for window in bpy.context.window_manager.windows:
            compat.set_status_text(window, text)
            for area in window.screen.areas:  # the render window's header too: where F12 has the user look
                image = getattr(area.spaces.active, "image", None) if area.type == 'IMAGE_EDITOR' else None
                if image is not None and image.type == 'RENDER_RESULT':
                    area.header_text_set(text)
        _shown[0] = text
    return 0.25 if _rendering[0] else 1.0


def register():
    """Add the handlers (once each), and in a window the status bar's timer."""
    for name, handler in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if handler not in handlers:
            handlers.append(handler)
    if not bpy.app.background and not bpy.app.timers.is_registered(status_timer):
        bpy.app.timers.register(status_timer, first_interval=1.0, persistent=True)


def unregister():
    """Put back any swapped mesh and remove the handlers and the timer."""
    if bpy.app.timers.is_registered(status_timer):
        bpy.app.timers.unregister(status_timer)
    _end()
    for name, handler in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if handler in handlers:
            handlers.remove(handler)
