"""Operators: Create PIP, Rebuild PIP, Automatic Pairs; their entries in the 3D viewport's Object menu."""
import traceback

import bpy

from . import pipobject, preferences, properties
from .core import NativeModuleError

#: What a build may raise for bad input; anything else is a bug, reported with a pointer to the console.
EXPECTED_ERRORS = (ValueError, NotImplementedError, NativeModuleError)


def selection_problem(context):
    """Why Create PIP cannot run in ``context`` (one sentence), or None when it can."""
    from . import NATIVE_ERROR
    if NATIVE_ERROR:
        return NATIVE_ERROR
    if context.mode != 'OBJECT':
        return "Switch to Object Mode to create a PIP"
    selected = context.selected_objects
    if len(selected) != 2:
        return (f"Select exactly two mesh objects, the active one being the end shape "
                f"({len(selected)} selected)")
    for obj in selected:
        if obj.type != 'MESH':
            return f"'{obj.name}' is a {obj.type.lower()}, not a mesh: select two mesh objects"
    if context.active_object not in selected:
        return "Make one of the two selected meshes active: it becomes the end shape"
    return None


def rebuild_problem(context):
    """Why Rebuild PIP cannot run (one sentence), or None."""
    from . import NATIVE_ERROR
    obj = context.active_object
    if NATIVE_ERROR:
        return NATIVE_ERROR
    if context.mode != 'OBJECT':
        return "Switch to Object Mode to rebuild a PIP"
    if obj is None or not obj.pip.is_pip:
        return "The active object is not a PIP (make one with Create PIP)"
    for label, source in (("A", obj.pip.source_a), ("B", obj.pip.source_b)):
        if source is None:
            return f"PIP '{obj.name}' has no source {label}: choose one in the PIP panel"
    return None


def operands(context):
    """(A, B): B is the active object, A the other selected one."""
    b = context.active_object
    a = next(obj for obj in context.selected_objects if obj != b)
    return a, b


def create_pip(context, method, **choices):
    """Build PIP(A, B) of the selection as a new object, hide A and B, make the PIP active; (obj, result)."""
    a, b = operands(context)
    obj, result = pipobject.create(context, a, b, method=method, **choices)
    for source in (a, b):
        source.hide_set(True)
        source.hide_render = True
    for selected in context.selected_objects:
        selected.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj
    return obj, result


def keyframe_linear(key_block, frame_start, frame_end):
    """Keyframe the shape key's value 0 at frame_start and 1 at frame_end, linearly interpolated."""
    pipobject.keyframe_value(key_block, frame_start, frame_end, "LINEAR")


def confirm_if_large(operator, context, event, estimate):
    """invoke() helper: ask before building ``estimate`` faces past the preferences' threshold."""
    if estimate > preferences.max_faces(context):
        operator.estimate = estimate
        return ask(operator, context, event)
    return operator.execute(context)


def ask(operator, context, event):
    """The confirmation popup (execute() runs if the user accepts)."""
    return context.window_manager.invoke_confirm(operator, event)


def failure(operator, what, exc):
    """Report a failed build (one ERROR line, a traceback on the console only if unexpected); CANCELLED."""
    if not isinstance(exc, EXPECTED_ERRORS):
        traceback.print_exc()
        operator.report({'ERROR'}, f"PIP failed unexpectedly ({type(exc).__name__}: {exc}); see the console")
    else:
        operator.report({'ERROR'}, f"{what}: {exc}")
    return {'CANCELLED'}


def polled(cls, problem):
    """poll() helper: set the poll message and return whether there is no problem."""
    if problem:
        cls.poll_message_set(problem)
    return problem is None


class PIP_OT_interpolate(bpy.types.Operator):
    """Create a new mesh that morphs the selected mesh into the active one over the scene's frame range"""
    bl_idname = "pip.interpolate"
    bl_label = "Create PIP"
    bl_options = {'REGISTER', 'UNDO'}

    method: bpy.props.EnumProperty(name="Method", description="How the interpolating polyhedron is computed",
                                   items=properties.METHODS, default="auto")
    alignment: bpy.props.EnumProperty(name="Alignment", description="How B is placed onto A before the sum",
                                      items=properties.ALIGNMENTS, default="NONE")
    motion: bpy.props.EnumProperty(name="Motion", description="How the object moves from A's place to B's",
                                   items=properties.MOTIONS, default="RIGID")
    easing: bpy.props.EnumProperty(name="Easing", description="How t follows the frame",
                                   items=properties.EASINGS, default="LINEAR")
    estimate: bpy.props.IntProperty(name="Estimated Faces", options={'HIDDEN', 'SKIP_SAVE'},
                                    description="Face count estimated by invoke (for the confirmation)")

    @classmethod
    def poll(cls, context):
        return polled(cls, selection_problem(context))

    def invoke(self, context, event):
        from .core.estimate import estimated_faces
        from . import mesh_io
        a, b = operands(context)
        try:
            depsgraph = context.evaluated_depsgraph_get()
            guess = estimated_faces(mesh_io.read_world_mesh(a, depsgraph), mesh_io.read_world_mesh(b, depsgraph))
        except Exception as exc:  # noqa: BLE001 — a failed estimate must not block; execute() reports
            print(f"PIP: no size estimate ({exc})")
            guess = 0
        return confirm_if_large(self, context, event, guess)

    def execute(self, context):
        a, b = operands(context)
        try:
            obj, result = create_pip(context, self.method, alignment=self.alignment, motion=self.motion,
                                     easing=self.easing)
        except Exception as exc:  # Blender must never show a traceback for a user action
            return failure(self, f"Cannot create a PIP from '{a.name}' (A) to '{b.name}' (B)", exc)
        self.report({'INFO'}, f"Created '{obj.name}': {len(result.pip.v0)} vertices, "
                              f"{len(result.pip.face_sizes)} faces ({result.pip.method} method)")
        if not result.pip.exact:
            self.report({'WARNING'}, "Non-convex PIP: it contains inner faces, which a depth buffer hides")
        return {'FINISHED'}


class PIP_OT_rebuild(bpy.types.Operator):
    """Rebuild the active PIP from its sources, keeping its keyframes, materials, modifiers and place"""
    bl_idname = "pip.rebuild"
    bl_label = "Rebuild PIP"
    bl_options = {'REGISTER', 'UNDO'}

    estimate: bpy.props.IntProperty(name="Estimated Faces", options={'HIDDEN', 'SKIP_SAVE'},
                                    description="Face count estimated by invoke (for the confirmation)")

    @classmethod
    def poll(cls, context):
        return polled(cls, rebuild_problem(context))

    def invoke(self, context, event):
        try:
            guess = pipobject.estimate(context.active_object.pip, context.evaluated_depsgraph_get())
        except Exception:  # noqa: BLE001 — execute() reports the real problem
            guess = 0
        return confirm_if_large(self, context, event, guess)

    def execute(self, context):
        obj = context.active_object
        try:
            result = pipobject.rebuild(obj, context.evaluated_depsgraph_get(), context.window_manager)
        except Exception as exc:
            with properties.quiet():
                obj.pip.status = f"Rebuild failed: {exc}"
            return failure(self, f"Cannot rebuild '{obj.name}'", exc)
        self.report({'INFO'}, f"Rebuilt '{obj.name}': {len(result.pip.face_sizes)} faces "
                              f"in {result.build_ms:.0f} ms")
        return {'FINISHED'}


class PIP_OT_auto_pairs(bpy.types.Operator):
    """Pair the loose parts of A and B automatically again (nearest centroids and sizes) and rebuild"""
    bl_idname = "pip.auto_pairs"
    bl_label = "Automatic Pairs"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return polled(cls, rebuild_problem(context))

    def execute(self, context):
        with properties.quiet():
            context.active_object.pip.custom_pairs = False
        return bpy.ops.pip.rebuild('EXEC_DEFAULT')


CLASSES = (PIP_OT_interpolate, PIP_OT_rebuild, PIP_OT_auto_pairs)


def menu_func(self, context):
    """Entries in View3D > Object (also found by F3 menu search)."""
    self.layout.separator()
    self.layout.operator(PIP_OT_interpolate.bl_idname, icon='SHAPEKEY_DATA')
    self.layout.operator(PIP_OT_rebuild.bl_idname, icon='FILE_REFRESH')


def register():
    """Register the operators and add the menu entries."""
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.VIEW3D_MT_object.append(menu_func)


def unregister():
    """Remove the menu entries and the operators."""
    bpy.types.VIEW3D_MT_object.remove(menu_func)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
