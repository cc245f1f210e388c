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
"""
import traceback
from dataclasses import dataclass

import bpy

from . import api, mesh_io

_rendering = [False]  # between render_init and render_complete / render_cancel
_makers = {}          # PIP object name → api.exact_solid_maker for this render (None: it failed, reported)
_reported = set()     # (PIP object name, message) reported during this render
_reports = []         # every report made, oldest first (read by reports())
_swaps = {}           # PIP object name → _Swap, while its exact solid stands in for its mesh
_set_aside = []       # the swaps undone for a file save, done again after it


@dataclass
class _Swap:
    obj: bpy.types.Object
    mesh: bpy.types.Mesh   # the PIP's own mesh, untouched
    solid: bpy.types.Mesh  # the exact solid rendered in its place
    fake_user: bool        # mesh.use_fake_user before the swap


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
    try:
        solid = make(mesh_io.key_block_weights(key), f"{obj.name} exact solid (render)",
                     depsgraph.scene.frame_current + depsgraph.scene.frame_subframe)
    except api.PipError as exc:
        _report_once(obj, f"'{obj.name}' is rendered as it is, not as its exact solid: {exc}")
        return
    if old:  # a second evaluation of the same frame (motion blur steps): the newer solid replaces the older
        obj.data = solid
        bpy.data.meshes.remove(old.solid)
        old.solid = solid
        return
    _swaps[obj.name] = _Swap(obj, mesh, solid, mesh.use_fake_user)
    mesh.use_fake_user = True
    obj.data = solid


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


@bpy.app.handlers.persistent
def on_render_init(scene, depsgraph=None):
    """render_init: a final render starts (F12, blender -b -f / -a)."""
    _end()
    _rendering[0] = True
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


def register():
    """Add the handlers (once each)."""
    for name, handler in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if handler not in handlers:
            handlers.append(handler)


def unregister():
    """Put back any swapped mesh and remove the handlers."""
    _end()
    for name, handler in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if handler in handlers:
            handlers.remove(handler)
