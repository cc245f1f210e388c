"""What differs between the Blenders this add-on runs on (3.4 to 5.x), decided by feature detection.

Every bpy difference the add-on, its examples and its tests meet lives here, and each one asks Blender whether
it has a thing (an enum item, an operator, an RNA property) rather than comparing version numbers, so a Blender
that backports or renames something takes the right branch by itself:

- Render engines: Eevee is ``BLENDER_EEVEE`` on 3.x and 5.x, ``BLENDER_EEVEE_NEXT`` on 4.2 to 4.5.
- Colour management: 4.0 made AgX the default view transform, whose looks are not Filmic's.
- STL import: ``import_mesh.stl`` (a Python add-on) on 3.x, the C++ ``wm.stl_import`` from 4.0 on (3.6 had both).
- Animation: 4.4 made actions layered ("slotted"): an action's F-curves belong to a slot of a strip of a layer,
  and 5.0 removed the flat ``Action.fcurves``; an action assigned to a new datablock needs its slot too.
- glTF export: options that some exporter versions lack are left out by name, never silently renamed.
- Tessellation: 3.x fills ``Mesh.loop_triangles`` only on ``calc_loop_triangles()``; later versions keep it
  up to date and may drop the call.
- Index arrays: ``foreach_set`` copies an array at once only when its dtype is the property's own; Blender 3.4
  stores loop vertices, loop starts and totals and material indices unsigned (uint32 is 100× faster there),
  later ones may not: ``index_dtype`` asks the RNA property.
- Extensions: from 4.2 an add-on installed as an extension is the module ``bl_ext.<repository>.pip_addon``,
  so nothing may hard-code ``pip_addon``; ``__package__`` is always the right name.
- Edge flags: 4.0 keeps sharp edges in the boolean edge attribute ``sharp_edge``, which ``foreach_set`` copies at
  once, while ``MeshEdge.use_edge_sharp`` is set edge by edge; 3.x keeps the flag in the edges themselves.
- Normals: 4.1 removed auto smooth and ``calc_normals_split``; corner normals are ``Mesh.corner_normals``, and
  custom split normals no longer need ``use_auto_smooth``.
- Ctrl-C in background mode: Blender (3.4 and 4.3 alike) puts its own C handler on SIGINT, which sets its
  break flag (the render stops after the frame) but never reaches Python; ``interrupts_to`` puts a Python one
  in front of it for a while, where the C library's ``signal`` can be reached through ctypes (POSIX, Windows).
- The status bar's text: ``WorkSpace.status_text_set`` reads the window from the context, so a timer (which has
  none) sets it under ``Context.temp_override``.

Imports bpy lazily so the package's bpy-free parts stay importable outside Blender.
"""

from contextlib import contextmanager

#: The Eevee engine identifiers, newest first.
EEVEE_ENGINES = ("BLENDER_EEVEE_NEXT", "BLENDER_EEVEE")


def set_eevee(scene):
    """Make Eevee the scene's render engine; returns the identifier this Blender calls it by."""
    for engine in EEVEE_ENGINES:
        if _try_set(scene.render, "engine", engine):
            return engine
    raise RuntimeError(f"this Blender has none of the Eevee engines {EEVEE_ENGINES}")


def set_filmic_look(scene, look="Medium High Contrast"):
    """Filmic view transform with ``look``, the colour the figures were made with on every version.

    Blender 4.x keeps Filmic beside its default AgX; a look is named "<look>" or "<transform> - <look>"
    depending on the version. Returns True when both were set; False leaves the scene's own defaults.
    """
    settings = scene.view_settings
    if not _try_set(settings, "view_transform", "Filmic"):
        return False
    return any(_try_set(settings, "look", name) for name in (look, f"Filmic - {look}"))


def _try_set(owner, attribute, value):
    """Set owner.attribute = value; False when this Blender has no such enum item."""
    try:
        setattr(owner, attribute, value)
    except TypeError:  # bpy's error for an enum identifier it does not know
        return False
    return True


def calc_loop_triangles(mesh):
    """Make sure ``mesh.loop_triangles`` holds the mesh's current tessellation."""
    calc = getattr(mesh, "calc_loop_triangles", None)
    if calc is not None:
        calc()


def has_operator(idname):
    """True when the operator ``idname`` ("module.name", as in bpy.ops) exists in this Blender."""
    import bpy
    module, name = idname.split(".")
    try:
        getattr(getattr(bpy.ops, module), name).get_rna_type()
    except Exception:  # a missing operator raises KeyError or AttributeError depending on the version
        return False
    return True


def import_stl(filepath, forward="Y", up="Z", scale=1.0):
    """Import the STL file at ``filepath`` with the given axes; returns the operator's result set."""
    import bpy
    if has_operator("wm.stl_import"):
        return bpy.ops.wm.stl_import(filepath=str(filepath), forward_axis=forward, up_axis=up,
                                     global_scale=scale)
    return bpy.ops.import_mesh.stl(filepath=str(filepath), axis_forward=forward, axis_up=up, global_scale=scale)


def use_nodes(material):
    """Give ``material`` its node tree (5.0 always has one, and deprecated Material.use_nodes)."""
    if material.node_tree is None:
        material.use_nodes = True
    return material.node_tree


def mix_colour_node(nodes):
    """A colour Mix node in ``nodes``: returns (node, factor, a, b, result) sockets.

    ShaderNodeMix (3.4+) replaced the legacy MixRGB; its sockets share names across data types, so they are
    picked by identifier.
    """
    mix = nodes.new("ShaderNodeMix")
    mix.data_type = 'RGBA'
    inputs = {socket.identifier: socket for socket in mix.inputs}
    result = next(socket for socket in mix.outputs if socket.identifier == "Result_Color")
    return mix, inputs["Factor_Float"], inputs["A_Color"], inputs["B_Color"], result


def set_world_colour(world, rgb):
    """The world's background colour, in the colour it lights with: world.color, and the Background node's
    colour where the world has nodes (always on 5.0)."""
    world.color = rgb
    background = world.node_tree.nodes.get("Background") if world.node_tree else None
    if background is not None:
        background.inputs["Color"].default_value = (*rgb, 1.0)


#: glTF exporter options that some supported versions do not have; the others must exist.
GLTF_OPTIONAL = frozenset({"export_morph_normal", "export_force_sampling", "export_animation_mode",
                           "export_morph_animation", "export_try_sparse_sk", "export_apply"})


def export_gltf(filepath, **options):
    """bpy.ops.export_scene.gltf(filepath=..., **options), leaving out the GLTF_OPTIONAL ones it lacks."""
    import bpy
    known = bpy.ops.export_scene.gltf.get_rna_type().properties.keys()
    kept = {name: value for name, value in options.items() if name in known or name not in GLTF_OPTIONAL}
    return bpy.ops.export_scene.gltf(filepath=str(filepath), **kept)


# --- Animation: flat actions (3.4 to 4.3), slotted actions (4.4+; 5.0 removed the flat view) ---------------
# On 4.4 and 4.5 Action.fcurves still exists but shows only the action's first slot, which need not be the one
# a datablock plays (keyframe_insert may share one action between an object and its data), so every look-up
# goes through the slot the animation data has assigned, and the flat list is used only where there are no slots.

def _slot(animation_data):
    """The action slot ``animation_data`` plays (4.4+), or None."""
    return getattr(animation_data, "action_slot", None) if animation_data else None


def _channelbag(action, slot, ensure=False):
    """The channel bag of ``slot`` in ``action`` (made, with its layer and strip, when ``ensure``), or None."""
    if not ensure:
        from bpy_extras import anim_utils
        if hasattr(anim_utils, "action_get_channelbag_for_slot"):
            return anim_utils.action_get_channelbag_for_slot(action, slot)
    layer = action.layers[0] if action.layers else (action.layers.new("Layer") if ensure else None)
    if layer is None:
        return None
    strip = layer.strips[0] if layer.strips else (layer.strips.new(type='KEYFRAME') if ensure else None)
    if strip is None:
        return None
    return strip.channelbag(slot, ensure=True) if ensure else strip.channelbag(slot)


def _curves(animation_data):
    """The F-curve collection ``animation_data`` plays (find, remove, iterate), or None."""
    action = animation_data.action if animation_data else None
    if action is None:
        return None
    slot = _slot(animation_data)
    if slot is not None:
        bag = _channelbag(action, slot)
        return bag.fcurves if bag else None
    return getattr(action, "fcurves", None)


def fcurves_of(animation_data):
    """The F-curves that ``animation_data`` (of any ID, or None) plays, as a list."""
    curves = _curves(animation_data)
    return list(curves) if curves is not None else []


def find_fcurve(animation_data, data_path, index=0):
    """The F-curve data_path[index] that ``animation_data`` plays, or None."""
    curves = _curves(animation_data)
    return curves.find(data_path, index=index) if curves is not None else None


def remove_fcurve(animation_data, fcurve):
    """Delete ``fcurve`` from the curves ``animation_data`` plays."""
    _curves(animation_data).remove(fcurve)


def new_fcurve(datablock, data_path, index=0, group=""):
    """A new F-curve data_path[index] in the action ``datablock`` plays, in the F-curve group ``group``.

    The datablock must already play an action (new_action or assign_action).
    """
    animation_data = datablock.animation_data
    action, slot = animation_data.action, _slot(animation_data)
    if slot is None:
        return action.fcurves.new(data_path, index=index, action_group=group)
    bag = _channelbag(action, slot, ensure=True)
    parameters = bag.fcurves.bl_rna.functions["new"].parameters
    if "group_name" in parameters:  # 5.0+
        return bag.fcurves.new(data_path, index=index, group_name=group)
    fcurve = bag.fcurves.new(data_path, index=index)
    if group:
        fcurve.group = bag.groups.get(group) or bag.groups.new(group)
    return fcurve


def action_binding(animation_data):
    """(action, slot) that ``animation_data`` plays, for assign_action after its ID was replaced; slot is None
    before 4.4."""
    if animation_data is None or animation_data.action is None:
        return None, None
    return animation_data.action, _slot(animation_data)


def assign_action(datablock, action, slot=None):
    """Make ``datablock`` play ``action`` (in ``slot`` where actions have slots); creates its animation data.

    A new datablock given an existing action (a rebuilt mesh's shape keys, with another name) gets no slot by
    itself on 4.4+ and would play nothing.
    """
    animation_data = datablock.animation_data_create()
    animation_data.action = action
    if slot is not None and _slot(animation_data) != slot:
        animation_data.action_slot = slot
    return animation_data


def _has_slots():
    """True on 4.4+, where an action's curves belong to slots (4.3's experimental slots are not this API)."""
    import bpy
    slot_type = getattr(bpy.types, "ActionSlot", None)
    return slot_type is not None and "target_id_type" in slot_type.bl_rna.properties


def new_action(datablock, name):
    """The action ``datablock`` plays, or a new one named ``name`` assigned to it (with a slot on 4.4+)."""
    import bpy
    animation_data = datablock.animation_data_create()
    if animation_data.action is None:
        animation_data.action = bpy.data.actions.new(name)
        if _has_slots() and animation_data.action_slot is None:
            slot = animation_data.action.slots.new(id_type=datablock.id_type, name=datablock.name)
            animation_data.action_slot = slot
    return animation_data.action


def corner_normals(mesh):
    """(L,3) float32 normal of every face corner of ``mesh`` as Blender shades it (smooth and flat faces, sharp
    edges, auto smooth, custom split normals): ``Mesh.corner_normals`` on 4.1+, ``calc_normals_split`` before."""
    import numpy as np
    values = np.empty(3 * len(mesh.loops), dtype=np.float32)
    if hasattr(mesh, "corner_normals"):
        mesh.corner_normals.foreach_get("vector", values)
    else:
        mesh.calc_normals_split()
        mesh.loops.foreach_get("normal", values)
    return values.reshape(-1, 3)


def set_custom_normals(mesh, normals):
    """Make the (L,3) ``normals`` the custom split normals of ``mesh``'s corners (with auto smooth at 180° where
    this Blender still has it, so that only sharp edges and the normals themselves split the smooth fans)."""
    import math
    import numpy as np
    if hasattr(mesh, "use_auto_smooth"):
        mesh.use_auto_smooth = True
        mesh.auto_smooth_angle = math.pi
    mesh.normals_split_custom_set(np.asarray(normals, dtype=np.float64).reshape(-1, 3).tolist())


def shade_smooth_by_angle(obj, angle):
    """Smooth obj's mesh except across edges sharper than ``angle`` radians, as Shade Auto Smooth does: auto
    smooth on 3.x and 4.0, sharp edges from the angle (``Mesh.set_sharp_from_angle``) from 4.1."""
    mesh = obj.data
    if hasattr(mesh, "set_sharp_from_angle"):
        mesh.set_sharp_from_angle(angle=angle)
    else:
        mesh.use_auto_smooth = True
        mesh.auto_smooth_angle = angle


def sharp_edge_attribute(mesh):
    """"sharp_edge" when this Blender keeps edges' sharp flags in that boolean edge attribute (4.0+), else None.
    Asked once, of ``mesh``: it sets its first edge sharp, so the caller must write every edge's flag after."""
    if not _sharp_attribute:
        if not len(mesh.edges):
            return None
        mesh.edges[0].use_edge_sharp = True
        found = mesh.attributes.get("sharp_edge")
        _sharp_attribute.append("sharp_edge" if found is not None and found.domain == 'EDGE' else None)
    return _sharp_attribute[0]


_sharp_attribute = []


def index_dtype(struct, attribute):
    """numpy dtype for foreach_set of the integer ``attribute`` of bpy.types.``struct`` ("MeshLoop",
    "vertex_index"): uint32 where the RNA property is unsigned, which makes Blender copy the array at once
    instead of element by element (70 ms against 0.5 ms for 200,000 loops in 3.4), else int32."""
    found = _index_dtypes.get((struct, attribute))
    if found is None:  # asked of the RNA once per property (13 µs a time; a rebuild asks ~30 times, #13)
        import numpy as np
        found = _index_dtypes[(struct, attribute)] = np.uint32 if _is_unsigned(struct, attribute) else np.int32
    return found


_index_dtypes = {}


def _is_unsigned(struct, attribute):
    import bpy
    prop = getattr(bpy.types, struct).bl_rna.properties.get(attribute)
    return prop is not None and prop.subtype == 'UNSIGNED'


def _c_signal():
    """The C library's signal(int, handler) -> previous handler, through ctypes; None where it cannot be had."""
    try:
        import ctypes
        import sys
        library = ctypes.cdll.msvcrt if sys.platform == "win32" else ctypes.CDLL(None)
        c_signal = library.signal
    except (ImportError, OSError, AttributeError):
        return None
    c_signal.restype, c_signal.argtypes = ctypes.c_void_p, (ctypes.c_int, ctypes.c_void_p)
    return c_signal


@contextmanager
def interrupts_to(callback):
    """Within the block, Ctrl-C (SIGINT) calls ``callback()`` and then the handler Blender put there (in background
    mode it sets Blender's break flag: the render stops after the frame, as without the block). Python runs the
    callback on the main thread between two bytecodes: while a pipcore build runs, at its next progress report.
    Does nothing off the main thread, or where no C handler of Blender's is on SIGINT (a window's Blender: Ctrl-C
    in the terminal quits it, as before)."""
    import ctypes
    import signal
    import threading
    c_signal = _c_signal() if threading.current_thread() is threading.main_thread() else None
    blender = c_signal(signal.SIGINT, int(signal.SIG_IGN)) if c_signal else None  # read it (ignored a moment)
    if c_signal:
        c_signal(signal.SIGINT, blender)
    if not blender or blender == int(signal.SIG_IGN):
        yield
        return
    blender_handler = ctypes.CFUNCTYPE(None, ctypes.c_int)(blender)

    def on_interrupt(signum, frame):
        callback()
        blender_handler(signum)
    signal.signal(signal.SIGINT, on_interrupt)
    try:
        yield
    finally:
        c_signal(signal.SIGINT, blender)  # Blender's own handler again, as the block found it


def set_status_text(window, text):
    """Show ``text`` in the status bar of ``window`` (None: Blender's own again); False where it cannot be set."""
    import bpy
    workspace = window.workspace
    if workspace is None or not hasattr(workspace, "status_text_set") or not hasattr(bpy.context, "temp_override"):
        return False
    with bpy.context.temp_override(window=window):
        workspace.status_text_set(text)
    return True
