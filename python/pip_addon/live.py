"""Live update: rebuild the PIPs whose sources changed, debounced by their own speed, never recursing, never
raising.

A depsgraph_update_post handler collects the objects whose geometry (mesh edits, also in Edit Mode while a
vertex is dragged, modifiers) or transform changed; PIPs with live_update that use one of them are queued, and a
bpy.app.timers callback rebuilds the queue once no new change came for the queue's debounce. The debounce
adapts to each PIP's last live rebuild (issue #13): a fast PIP is rebuilt at the next turn of Blender's event
loop, so it follows a drag event by event; a slow one waits as long as it took, so a drag is not blocked by a
rebuild per mouse move and the PIP follows when the drag pauses.

In Edit Mode the evaluated mesh of a source is its edit mesh as it is now (on Blender 3.4 and 4.3 alike), so
mesh_io reads it unchanged; an Edit Mode undo step restores the edit mesh, which is again a geometry update,
so Ctrl+Z brings the PIP back too. Frame changes are not followed here (they do not always reach
depsgraph_update_post).
"""
import time
import traceback

import bpy

from . import kinds, mesh_io
from .core.interpolate import forget_polyhedra, reusing_polyhedra
from .guard import quiet

#: Quiet time before the first live rebuild of a PIP, whose rebuild time is not known yet.
DEBOUNCE_SECONDS = 0.2

#: A PIP whose last rebuild took less than this is rebuilt without waiting: a rebuild per drag event still
#: leaves Blender drawing above 30 frames a second.
FAST_SECONDS = 0.03

#: The longest quiet time for a slow PIP (which otherwise waits as long as its last rebuild took): half a
#: second still feels like following an edit once the drag pauses.
MAX_DEBOUNCE_SECONDS = 0.5

_pending = set()       # names of PIP objects waiting for a rebuild
_last_change = [0.0]   # time.monotonic() of the latest change
_building = [False]    # True while flush() rebuilds: its own depsgraph updates are ignored
_build_seconds = {}    # PIP object name → wall time of its last live rebuild, seconds


def users_of(changed_names):
    """PIP objects with live update one of whose sources (A, B or a control shape) is in ``changed_names``."""
    def uses(obj):
        return any(src is not None and src.name in changed_names for src in kinds.sources(obj.pip))

    return [obj for obj in bpy.data.objects if obj.pip.is_pip and obj.pip.live_update and uses(obj)]


@bpy.app.handlers.persistent
def on_depsgraph_update(scene, depsgraph):
    """depsgraph_update_post handler: queue the PIPs whose sources changed (never raises)."""
    try:
        mesh_io.forget_changed(depsgraph)  # first, even for the updates of flush's own rebuilds
    except Exception:
        traceback.print_exc()
    if _building[0]:
        return
    try:
        changed = {u.id.original.name for u in depsgraph.updates
                   if isinstance(u.id, bpy.types.Object) and (u.is_updated_geometry or u.is_updated_transform)}
        for obj in users_of(changed) if changed else ():
            schedule(obj)
    except Exception:  # a handler that raises would print on every update; this one must stay silent
        traceback.print_exc()


def schedule(obj):
    """Queue ``obj`` for a rebuild after its debounce (restarting the wait) and make sure the timer runs."""
    _pending.add(obj.name)
    _last_change[0] = time.monotonic()
    if _building[0]:
        return  # queued from inside flush(): _tick runs again for it
    if bpy.app.timers.is_registered(_tick):  # it may sleep longer than this PIP's debounce
        bpy.app.timers.unregister(_tick)
    bpy.app.timers.register(_tick, first_interval=_wait())


def pending():
    """Names of the PIP objects waiting for a rebuild (a copy)."""
    return set(_pending)


def debounce(name):
    """Seconds of quiet that the PIP object ``name`` waits for before a live rebuild: none when its last
    rebuild took under FAST_SECONDS, else as long as that rebuild (at most MAX_DEBOUNCE_SECONDS);
    DEBOUNCE_SECONDS before its first."""
    last = _build_seconds.get(name)
    if last is None:
        return DEBOUNCE_SECONDS
    return 0.0 if last < FAST_SECONDS else min(last, MAX_DEBOUNCE_SECONDS)


def last_build_seconds(name):
    """Wall time of the last live rebuild of the PIP object ``name`` (None before its first)."""
    return _build_seconds.get(name)


def _wait():
    """Seconds from now until the queue is due: the latest change plus the longest debounce queued."""
    longest = max((debounce(name) for name in _pending), default=0.0)
    return max(0.0, _last_change[0] + longest - time.monotonic())


def _tick():
    """Timer callback: wait until the changes have settled, then rebuild; returns the next interval or None."""
    wait = _wait()
    if wait > 0:
        return wait
    flush()
    return _wait() if _pending else None


def flush():
    """Rebuild every queued PIP now; a failure becomes the PIP's status text. Returns the names rebuilt."""
    names = sorted(_pending)
    _pending.clear()
    _building[0] = True
    try:
        depsgraph = bpy.context.evaluated_depsgraph_get()
        with mesh_io.keeping_reads(), reusing_polyhedra():  # the sources that did not change are not read again
            rebuilt = [name for name in names if _rebuild_named(name, depsgraph)]
    finally:
        _building[0] = False
    return rebuilt


def _rebuild_named(name, depsgraph):
    """Rebuild the PIP object ``name`` if it is still one; True on success."""
    obj = bpy.data.objects.get(name)
    return obj is not None and obj.pip.is_pip and _rebuild_quietly(obj, depsgraph)


def _rebuild_quietly(obj, depsgraph):
    """kinds.rebuild, turning every error into obj.pip.status; True on success."""
    started = time.perf_counter()
    try:
        kinds.rebuild(obj, depsgraph)
        return True
    except Exception as exc:  # never raise from a timer: Blender would print it and drop the timer
        with quiet():
            obj.pip.status = f"Live update failed: {exc}"
        return False
    finally:
        _build_seconds[obj.name] = time.perf_counter() - started


@bpy.app.handlers.persistent
def on_load(*_):
    """load_post handler: another file's objects are other PIPs, whatever their names; forget the queue and the
    build times."""
    _pending.clear()
    _build_seconds.clear()
    mesh_io.forget_reads()
    forget_polyhedra()


@bpy.app.handlers.persistent
def on_undo(*_):
    """undo_post / redo_post handler: an undo step may restore a source without a depsgraph update of its own,
    so nothing read before it is reused."""
    mesh_io.forget_reads()


def register():
    """Install the depsgraph, load and undo handlers (persistent: they survive loading another file)."""
    if on_depsgraph_update not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(on_depsgraph_update)
    if on_load not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(on_load)
    for handlers in (bpy.app.handlers.undo_post, bpy.app.handlers.redo_post):
        if on_undo not in handlers:
            handlers.append(on_undo)


def unregister():
    """Remove the handlers and any pending timer."""
    if on_depsgraph_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(on_depsgraph_update)
    if on_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(on_load)
    for handlers in (bpy.app.handlers.undo_post, bpy.app.handlers.redo_post):
        if on_undo in handlers:
            handlers.remove(on_undo)
    if bpy.app.timers.is_registered(_tick):
        bpy.app.timers.unregister(_tick)
    _pending.clear()
    _build_seconds.clear()
    mesh_io.forget_reads()
    forget_polyhedra()
