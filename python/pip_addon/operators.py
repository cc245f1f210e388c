"""Operators: Create PIP, Bézier PIP, PIP Patch, PIP Sequence, Rebuild PIP, Automatic Pairs, Bake / Unbake
Weights, Reset Timing, Show Sources, Apply PIP at Frame, the control list's Add / Remove / Move; their entries in
the Object menu.

Each is a thin wrapper over pip_addon.api (one code path for scripts and clicks): it reads the selection and
the active object, calls the API and turns its PipError into a report.
"""
import traceback

import bpy

from . import api, kinds, live, materials, objects, preferences, problems, properties
from .core import NativeModuleError
from .core.combine import PATCH_CORNERS
from .core.interpolate import FaceLimit, native, native_problem
from .guard import quiet
from .kinds import extended, plain

#: What Create PIP, Bézier PIP and PIP Patch say when the result is a superset (the general method).
NON_CONVEX_WARNING = ("Superset with inner faces (non-convex shapes): fine for opaque renders, not for glass, "
                      "Booleans or printing")

#: What a build may raise for bad input; anything else is a bug, reported with a pointer to the console.
EXPECTED_ERRORS = (ValueError, NativeModuleError)


def selection_problem(context):
    """Why Create PIP cannot run in ``context`` (one sentence), or None when it can."""
    native_error = native_problem()
    if native_error:
        return native_error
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
    native_error = native_problem()
    obj = context.active_object
    if native_error:
        return native_error
    if context.mode != 'OBJECT':
        return "Switch to Object Mode to rebuild a PIP"
    if obj is None or not obj.pip.is_pip:
        return "The active object is not a PIP (make one with Create PIP)"
    return api.pip_problem(obj)


#: Why the extended PIP ``obj`` cannot be built from its control list (one sentence), or None.
controls_problem = api.controls_problem


def extended_selection_problem(context, kind):
    """Why Bézier PIP (kind "BEZIER") or PIP Patch ("PATCH") cannot run in ``context``, or None."""
    native_error = native_problem()
    if native_error:
        return native_error
    if context.mode != 'OBJECT':
        return "Switch to Object Mode to create a PIP"
    selected = context.selected_objects
    if kind in ("BEZIER", "SEQUENCE") and len(selected) < 2:
        return f"Select at least two mesh objects, the active one being the last control ({len(selected)} selected)"
    if kind == "PATCH" and len(selected) != 4:
        return f"Select exactly four mesh objects for a patch ({len(selected)} selected)"
    for obj in selected:
        if obj.type != 'MESH':
            return f"'{obj.name}' is a {obj.type.lower()}, not a mesh: select mesh objects only"
    if context.active_object not in selected:
        return "Make one of the selected meshes active: it becomes the last control"
    return None


def extended_pip_problem(context, baked=None):
    """Why a weight operator cannot run on the active object (one sentence), or None.

    baked: True / False to require the object's weights to be baked / driven; None for either.
    """
    obj = context.active_object
    if context.mode != 'OBJECT':
        return "Switch to Object Mode"
    if obj is None or not obj.pip.is_pip or obj.pip.kind == "PIP":
        return "The active object is not a Bézier PIP or PIP patch"
    return api.extended_problem(obj, baked)


def operands(context):
    """(A, B): B is the active object, A the other selected one."""
    b = context.active_object
    a = next(obj for obj in context.selected_objects if obj != b)
    return a, b


def create_pip(context, method, **choices):
    """Build PIP(A, B) of the selection as a new object (api.create_pip), make it the only selected and the
    active object; returns it."""
    a, b = operands(context)
    obj = api.create_pip(a, b, method=method, **choices)
    objects.show_result(context, obj, (a, b))
    return obj


#: A build from the UI stops past this many times the larger of its estimate and the preferences' threshold:
#: non-convex shapes can make far more faces than an estimate says (before session 7, five tori side by side
#: made 2,032,299 faces where the convex estimate said 2,889), which would otherwise run for minutes and exhaust
#: memory without asking.
FACE_LIMIT_FACTOR = 4


def prepare_build(operator, context, estimate):
    """invoke() helper: build modally (worker thread, Esc cancels) when there is a window to show progress in,
    and stop past FACE_LIMIT_FACTOR × max(estimate, threshold) faces."""
    operator.use_modal = not bpy.app.background and context.window is not None
    operator.face_limit = min(FACE_LIMIT_FACTOR * max(estimate, preferences.max_faces(context), 1), 2 ** 31 - 1)


def confirm_if_large(operator, context, event, estimate):
    """invoke() helper: ask before building ``estimate`` faces past the preferences' threshold."""
    prepare_build(operator, context, estimate)
    if estimate > preferences.max_faces(context):
        operator.estimate = estimate
        return ask_size(operator, context, event)
    return operator.execute(context)


def ask_size(operator, context, event):
    """The large-build dialog (execute() runs if the user accepts): draw() shows draw_estimate in it."""
    operator.asking = True  # the dialog shows the estimate, not the operator's settings
    return context.window_manager.invoke_props_dialog(operator, width=440)


#: Memory a PIP takes per face, measured on a Bézier PIP of five tori (2,032,299 faces then), 813 MB in Blender 3.4.
BYTES_PER_FACE = 400


def draw_estimate(layout, context, estimate):
    """The large-build dialog's text: the estimate in faces and memory, the limit it passes, that Esc cancels."""
    column = layout.column(align=True)
    column.label(text=f"About {estimate:,} faces, {estimate * BYTES_PER_FACE / 1e6:,.0f} MB in Blender:", icon='INFO')
    column.label(text=f"past the {preferences.max_faces(context):,} faces set in the add-on's preferences.")
    column.label(text="It builds with a progress bar in the status bar; Esc cancels it.")


def ask(operator, context, event):
    """The confirmation popup (execute() runs if the user accepts)."""
    return context.window_manager.invoke_confirm(operator, event)


#: How many ": "-separated parts of a message the popup keeps: what failed, and what is wrong with which object.
POPUP_PARTS = 2


def short_line(message):
    """The popup's one line of ``message``: its first POPUP_PARTS parts ("Cannot create a PIP from 'A' (A) to
    'B' (B): A is not a valid polyhedron"), and pipcore's reason after that ("the polyhedron is not closed");
    None when the message is that short already."""
    parts = message.split(": ")
    keep = POPUP_PARTS + (len(parts) > POPUP_PARTS and parts[POPUP_PARTS - 1].endswith("not a valid polyhedron"))
    if len(parts) <= keep:
        return None
    return ": ".join(parts[:keep]).split(". To fix")[0] + " (details: Info editor)"


def report_error(operator, message):
    """One short ERROR line for the popup; the whole message first as INFO, for the Info editor."""
    short = short_line(message)
    if short:
        operator.report({'INFO'}, message)
    operator.report({'ERROR'}, short or message)


def failure(operator, what, exc):
    """Report a failed build (report_error; a traceback on the console only if unexpected); CANCELLED.

    ``what`` names the action for errors the API did not word itself (its PipError messages already do)."""
    if not isinstance(exc, EXPECTED_ERRORS):
        traceback.print_exc()
        operator.report({'ERROR'}, f"PIP failed unexpectedly ({type(exc).__name__}: {exc}); see the console")
    else:
        message = str(exc) if isinstance(exc, api.PipError) else f"{what}: {exc}"
        if problems.last():
            message += ". Select Problem (PIP tab of the sidebar) selects it in Edit Mode"
        report_error(operator, message)
    return {'CANCELLED'}


def polled(cls, problem):
    """poll() helper: set the poll message and return whether there is no problem."""
    if problem:
        cls.poll_message_set(problem)
    return problem is None


class ModalBuild:
    """What the building operators share: invoked from the UI they build on a worker thread, modal, with the
    progress bar, and Esc cancels, leaving the file as it was (the sources are read before the build, and
    the file is written only after it, by build_now run again on the finished result: objects.Replay). Run
    from a script (EXEC_DEFAULT) or in background mode, execute() builds at once.

    A subclass puts its work in build_now(context) -> the operator's return set.
    """
    asking = False  # set on the instance while the large-build dialog is open
    status_text = "PIP: building, {units:,} faces so far (Esc cancels)"  # the status bar while it runs

    def draw(self, context):
        """The large-build dialog (draw_estimate), or the operator's settings as the redo panel shows them."""
        if self.asking:
            draw_estimate(self.layout, context, self.estimate)
            return
        self.layout.use_property_split = True
        for name, prop in self.bl_rna.properties.items():
            if name != "rna_type" and not prop.is_hidden:
                self.layout.prop(self, name)

    use_modal: bpy.props.BoolProperty(name="Modal", options={'HIDDEN', 'SKIP_SAVE'},
                                      description="Build on a worker thread that Esc cancels (set by invoke)")
    face_limit: bpy.props.IntProperty(name="Face Limit", options={'HIDDEN', 'SKIP_SAVE'}, min=0,
                                      description="Stop a modal build past this many faces (0: no limit)")

    def execute(self, context):
        if not self.use_modal:
            return self.build_now(context)
        capture = objects.Capture()
        try:
            with objects.builds_run_by(capture):
                return self.build_now(context)  # it stopped before building (a bad source): reported
        except objects.Deferred:
            pass
        self._job = objects.BuildThread(capture.build, limit=self.face_limit or None)
        manager = context.window_manager
        self._timer = manager.event_timer_add(0.1, window=context.window)
        manager.progress_begin(0.0, 1.0)
        manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        job = self._job
        if event.type == 'ESC':
            job.token.cancel()
        if not job.done:
            context.window_manager.progress_update(job.fraction)
            context.workspace.status_text_set(self.status_text.format(units=job.units))
            return {'RUNNING_MODAL'}  # every event is taken: the sources cannot change under the build
        self._end(context)
        if isinstance(job.error, native().Cancelled):
            self.report({'WARNING'}, "PIP build cancelled: nothing was changed")
            return {'CANCELLED'}
        if isinstance(job.error, FaceLimit):
            self.report({'ERROR'}, f"PIP: {job.error}; nothing was changed. To build it anyway, raise Max Faces "
                                   f"Without Asking in the add-on's preferences (the limit is "
                                   f"{FACE_LIMIT_FACTOR} × that or the estimate), or run it from a script")
            return {'CANCELLED'}
        with objects.builds_run_by(objects.Replay(job.result, job.error)):
            return self.build_now(context)

    def _end(self, context):
        manager = context.window_manager
        manager.event_timer_remove(self._timer)
        manager.progress_end()
        context.workspace.status_text_set(None)


class PIP_OT_interpolate(ModalBuild, bpy.types.Operator):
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
        try:
            guess = plain.estimate_objects(operands(context), context.evaluated_depsgraph_get())
        except Exception as exc:  # noqa: BLE001 — a failed estimate must not block; execute() reports
            print(f"PIP: no size estimate ({exc})")
            guess = 0
        return confirm_if_large(self, context, event, guess)

    def build_now(self, context):
        a, b = operands(context)
        try:
            obj = create_pip(context, self.method, alignment=self.alignment, motion=self.motion,
                             easing=self.easing)
        except Exception as exc:  # Blender must never show a traceback for a user action
            return failure(self, f"Cannot create a PIP from '{a.name}' (A) to '{b.name}' (B)", exc)
        method = "convex" if obj.pip.stat_exact else "general"
        self.report({'INFO'}, f"Created '{obj.name}': {obj.pip.stat_vertices} vertices, "
                              f"{obj.pip.stat_faces} faces ({method} method)")
        if not obj.pip.stat_exact:
            self.report({'WARNING'}, NON_CONVEX_WARNING + "; Apply PIP at Frame makes its exact solid at a frame")
        return {'FINISHED'}


class PIP_OT_rebuild(ModalBuild, bpy.types.Operator):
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
            guess = kinds.estimate(context.active_object.pip, context.evaluated_depsgraph_get())
        except Exception:  # noqa: BLE001 — execute() reports the real problem
            guess = 0
        return confirm_if_large(self, context, event, guess)

    def build_now(self, context):
        obj = context.active_object
        try:
            api.rebuild(obj)
        except Exception as exc:
            with quiet():
                obj.pip.status = f"Rebuild failed: {exc}"
            return failure(self, f"Cannot rebuild '{obj.name}'", exc)
        self.report({'INFO'}, f"Rebuilt '{obj.name}': {obj.pip.stat_faces} faces "
                              f"in {obj.pip.stat_build_ms:.0f} ms")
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
        obj = context.active_object
        try:
            api.auto_pairs(obj)
        except Exception as exc:
            return failure(self, f"Cannot rebuild '{obj.name}'", exc)
        return {'FINISHED'}


def create_extended(operator, context, kind):
    """execute() of Bézier PIP and PIP Patch: api.create_bezier_pip / create_patch of the ordered selection."""
    shapes = extended.ordered_selection(context)
    choices = {"easing": operator.easing, "method": operator.method, "alignment": operator.alignment,
               "motion": operator.motion}
    try:
        if kind == "BEZIER":
            obj = api.create_bezier_pip(shapes, **choices)
        else:
            corners = extended.corners_by_position(shapes, view_rotation(context))
            shapes = [corners[u][v] for u, v in PATCH_CORNERS]
            obj = api.create_patch(corners, **choices)
    except Exception as exc:  # Blender must never show a traceback for a user action
        names = ", ".join(f"'{o.name}'" for o in shapes)
        return failure(operator, f"Cannot create a {operator.bl_label} of {names}", exc)
    objects.show_result(context, obj, shapes)
    operator.report({'INFO'}, f"Created '{obj.name}': {obj.pip.stat_vertices} vertices, "
                              f"{obj.pip.stat_faces} faces from {len(shapes)} shapes")
    if not obj.pip.stat_exact:
        operator.report({'WARNING'}, NON_CONVEX_WARNING)
    return {'FINISHED'}


def view_rotation(context):
    """The 3×3 world → view rotation of the 3D view the operator runs in (its main region's, also from the
    sidebar), or None outside a 3D view (a script, background mode)."""
    space = context.space_data
    if space is None or space.type != 'VIEW_3D' or space.region_3d is None:
        return None
    return [list(row) for row in space.region_3d.view_matrix.to_3x3()]


def invoke_extended(operator, context, event, kind="BEZIER"):
    """invoke() of Bézier PIP, PIP Patch and PIP Sequence: confirm first when the estimate is large."""
    try:
        guess = extended.estimate_objects(context.selected_objects, context.evaluated_depsgraph_get(), kind)
    except Exception as exc:  # noqa: BLE001 — a failed estimate must not block; execute() reports
        print(f"PIP: no size estimate ({exc})")
        guess = 0
    return confirm_if_large(operator, context, event, guess)


class _ExtendedPipOperator(ModalBuild):
    """What the Bézier PIP and PIP Patch operators share; `kind` says which one a subclass makes."""
    bl_options = {'REGISTER', 'UNDO'}
    kind = ""

    estimate: bpy.props.IntProperty(name="Estimated Faces", options={'HIDDEN', 'SKIP_SAVE'},
                                    description="Face count estimated by invoke (for the confirmation)")
    method: bpy.props.EnumProperty(name="Method", description="How the interpolating polyhedra are computed",
                                   items=properties.METHODS, default="auto")
    alignment: bpy.props.EnumProperty(name="Alignment", description="How each shape is placed onto the first "
                                                                    "before the sum", items=properties.ALIGNMENTS,
                                      default="NONE")
    motion: bpy.props.EnumProperty(name="Motion", description="How the object moves between the shapes' places",
                                   items=properties.MOTIONS, default="RIGID")

    @classmethod
    def poll(cls, context):
        return polled(cls, extended_selection_problem(context, cls.kind))

    def invoke(self, context, event):
        return invoke_extended(self, context, event)

    def build_now(self, context):
        return create_extended(self, context, self.kind)


class PIP_OT_bezier(_ExtendedPipOperator, bpy.types.Operator):
    """Create a Bézier PIP of the selected meshes: controls ordered by name, the active one last; \
reorder them in the PIP panel. Key values are driven by the object's property t"""
    bl_idname = "pip.bezier"
    bl_label = "Bézier PIP"
    kind = "BEZIER"

    easing: bpy.props.EnumProperty(name="Easing", description="How t follows the frame",
                                   items=properties.EASINGS, default="LINEAR")


class PIP_OT_patch(_ExtendedPipOperator, bpy.types.Operator):
    """Create a PIP patch of four selected meshes, their corners by where they are in the view: u from left \
to right, v from bottom to top; rearrange them in the PIP panel. Key values are driven by the properties u and v"""
    bl_idname = "pip.patch"
    bl_label = "PIP Patch"
    kind = "PATCH"

    easing: bpy.props.EnumProperty(name="Easing", description="How u and v follow the frame",
                                   items=properties.EASINGS, default="LINEAR")


class PIP_OT_sequence(ModalBuild, bpy.types.Operator):
    """Create one object that morphs through the selected meshes, one after another, each reached at a \
keyframe: ordered by name, the active one last; reorder them and move their frames in the PIP panel"""
    bl_idname = "pip.sequence"
    bl_label = "PIP Sequence"
    bl_options = {'REGISTER', 'UNDO'}

    estimate: bpy.props.IntProperty(name="Estimated Faces", options={'HIDDEN', 'SKIP_SAVE'},
                                    description="Face count estimated by invoke (for the confirmation)")
    easing: bpy.props.EnumProperty(name="Easing", description="How each shape turns into the next (ease: sine)",
                                   items=properties.EASINGS, default="LINEAR")

    @classmethod
    def poll(cls, context):
        return polled(cls, extended_selection_problem(context, "SEQUENCE"))

    def invoke(self, context, event):
        return invoke_extended(self, context, event, "SEQUENCE")

    def build_now(self, context):
        shapes = extended.ordered_selection(context)
        try:
            obj = api.create_sequence(shapes, easing=self.easing)
        except Exception as exc:  # Blender must never show a traceback for a user action
            names = ", ".join(f"'{o.name}'" for o in shapes)
            return failure(self, f"Cannot create a PIP Sequence of {names}", exc)
        objects.show_result(context, obj, shapes)
        self.report({'INFO'}, f"Created '{obj.name}': {obj.pip.stat_vertices} vertices, "
                              f"{obj.pip.stat_faces} faces through {len(shapes)} shapes")
        return {'FINISHED'}


class PIP_OT_bake_weights(bpy.types.Operator):
    """Turn the driven shape-key values into keyframes at every frame (for glTF export), removing the drivers"""
    bl_idname = "pip.bake_weights"
    bl_label = "Bake Weights"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return polled(cls, extended_pip_problem(context, baked=False))

    def execute(self, context):
        obj = api.bake(context.active_object)
        frames = extended.bake_frames(obj)
        self.report({'INFO'}, f"Baked the weights of '{obj.name}' at frames {frames[0]}-{frames[-1]}")
        return {'FINISHED'}


class PIP_OT_unbake_weights(bpy.types.Operator):
    """Remove the baked shape-key keyframes and drive the values by t (or u and v) again"""
    bl_idname = "pip.unbake_weights"
    bl_label = "Unbake Weights"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return polled(cls, extended_pip_problem(context, baked=True))

    def execute(self, context):
        api.unbake(context.active_object)
        return {'FINISHED'}


def active_pip_problem(context):
    """Why an operator on the active PIP cannot run (one sentence), or None."""
    obj = context.active_object
    if context.mode != 'OBJECT':
        return "Switch to Object Mode"
    if obj is None or not obj.pip.is_pip:
        return "The active object is not a PIP (make one with Create PIP)"
    return None


class PIP_OT_reset_timing(bpy.types.Operator):
    """Replace the keys that time the active PIP (t, or u and v) by a 0 → 1 ramp over Start / End with the \
chosen easing. Your own keys are lost: Start, End and Easing never replace them"""
    bl_idname = "pip.reset_timing"
    bl_label = "Reset Timing"
    bl_options = {'REGISTER', 'UNDO'}

    easing: bpy.props.EnumProperty(name="Easing", description="How t follows the frame after the reset",
                                   items=properties.EASINGS, default="LINEAR")

    @classmethod
    def poll(cls, context):
        return polled(cls, active_pip_problem(context))

    def invoke(self, context, event):
        return ask(self, context, event)

    def execute(self, context):
        obj = context.active_object
        try:
            api.reset_timing(obj, easing=self.easing)
        except api.PipError as exc:
            return failure(self, f"Cannot reset the timing of '{obj.name}'", exc)
        self.report({'INFO'}, f"'{obj.name}': keys replaced by a ramp over frames "
                              f"{obj.pip.frame_start}-{obj.pip.frame_end}")
        return {'FINISHED'}


class PIP_OT_show_sources(bpy.types.Operator):
    """Put the active PIP's sources back where they were: out of the "PIP Sources" collection into their own \
collections, visible and rendered"""
    bl_idname = "pip.show_sources"
    bl_label = "Show Sources"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return polled(cls, active_pip_problem(context))

    def execute(self, context):
        shown = api.show_sources(context.active_object)
        self.report({'INFO'}, f"Shown {len(shown)} sources: " + ", ".join(f"'{s.name}'" for s in shown))
        return {'FINISHED'}


class PIP_OT_apply_at_frame(ModalBuild, bpy.types.Operator):
    """Make a plain mesh of the active PIP as it is at the current frame, no shape keys or animation: its exact \
solid, to edit, export, 3D print or use in Booleans (a non-convex PIP's takes seconds; Esc cancels)"""
    bl_idname = "pip.apply_at_frame"
    bl_label = "Apply PIP at Frame"
    bl_options = {'REGISTER', 'UNDO'}
    status_text = "PIP: exact solid, {units:,} pieces classified (Esc cancels)"

    @classmethod
    def poll(cls, context):
        return polled(cls, active_pip_problem(context))

    def invoke(self, context, event):
        self.use_modal = not bpy.app.background and context.window is not None  # the kernel's, on a worker thread
        return self.execute(context)

    def build_now(self, context):
        obj, frame = context.active_object, context.scene.frame_current
        try:
            copy = api.apply_at_frame(obj, frame, window_manager=context.window_manager)
        except api.PipError as exc:
            return failure(self, f"Cannot apply '{obj.name}' at frame {frame}", exc)
        self.report({'INFO'}, f"Made '{copy.name}', the exact solid of '{obj.name}' at frame {frame}")
        return {'FINISHED'}


def bezier_list_problem(context):
    """Why the control list of the active object cannot be edited, or None."""
    obj = context.active_object
    if obj is None or not obj.pip.is_pip or obj.pip.kind not in ("BEZIER", "SEQUENCE"):
        return "The active object is not a Bézier PIP or PIP Sequence"
    return None


def controls_changed(obj):
    """After an edit of the control list: rebuild (debounced) when live update is on and the list is usable."""
    if obj.pip.live_update and controls_problem(obj) is None:
        live.schedule(obj)


class PIP_OT_control_add(bpy.types.Operator):
    """Add a control shape after the active one (a selected mesh not yet in the list, else an empty slot)"""
    bl_idname = "pip.control_add"
    bl_label = "Add Control"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return polled(cls, bezier_list_problem(context))

    def execute(self, context):
        obj = context.active_object
        settings = obj.pip
        used = {c.shape for c in settings.controls}
        candidates = sorted((o for o in context.selected_objects if o.type == 'MESH' and o != obj
                             and o not in used), key=lambda o: o.name)
        with quiet():
            control = settings.controls.add()
            control.shape = candidates[0] if candidates else None
            position = min(settings.control_index + 1, len(settings.controls) - 1)
            settings.controls.move(len(settings.controls) - 1, position)
            settings.control_index = position
        materials.adopt(obj, control)
        controls_changed(obj)
        return {'FINISHED'}


class PIP_OT_control_remove(bpy.types.Operator):
    """Remove the active control shape from the list"""
    bl_idname = "pip.control_remove"
    bl_label = "Remove Control"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        problem = bezier_list_problem(context)
        if problem is None and len(context.active_object.pip.controls) == 0:
            problem = "The control list is empty"
        return polled(cls, problem)

    def execute(self, context):
        obj = context.active_object
        settings = obj.pip
        with quiet():
            settings.controls.remove(min(settings.control_index, len(settings.controls) - 1))
            settings.control_index = max(0, min(settings.control_index, len(settings.controls) - 1))
        controls_changed(obj)
        return {'FINISHED'}


class PIP_OT_control_move(bpy.types.Operator):
    """Move the active control shape up or down in the list (the order is the Bézier order)"""
    bl_idname = "pip.control_move"
    bl_label = "Move Control"
    bl_options = {'REGISTER', 'UNDO'}

    direction: bpy.props.EnumProperty(name="Direction", description="Where the active control moves",
                                      items=[("UP", "Up", "Towards P0"), ("DOWN", "Down", "Towards Pn")])

    @classmethod
    def poll(cls, context):
        return polled(cls, bezier_list_problem(context))

    def execute(self, context):
        obj = context.active_object
        settings = obj.pip
        index = settings.control_index
        target = index - 1 if self.direction == "UP" else index + 1
        if not (0 <= index < len(settings.controls) and 0 <= target < len(settings.controls)):
            return {'CANCELLED'}
        with quiet():
            settings.controls.move(index, target)
            settings.control_index = target
        controls_changed(obj)
        return {'FINISHED'}


class PIP_OT_select_problem(bpy.types.Operator):
    """Select the vertices, edges or faces of the source mesh that the last failed build named, in Edit Mode, \
so that Fill Holes, Merge by Distance or Recalculate Outside can act on them"""
    bl_idname = "pip.select_problem"
    bl_label = "Select Problem"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return polled(cls, None if problems.last() else "No mesh problem to select: the last build did not fail "
                                                        "on a source mesh")

    def execute(self, context):
        try:
            summary = api.select_problem()
        except api.PipError as exc:
            report_error(self, str(exc))
            return {'CANCELLED'}
        self.report({'INFO'}, summary)
        return {'FINISHED'}


CLASSES = (PIP_OT_interpolate, PIP_OT_bezier, PIP_OT_patch, PIP_OT_sequence, PIP_OT_rebuild, PIP_OT_auto_pairs,
           PIP_OT_bake_weights, PIP_OT_unbake_weights, PIP_OT_reset_timing, PIP_OT_show_sources,
           PIP_OT_apply_at_frame, PIP_OT_select_problem,
           PIP_OT_control_add, PIP_OT_control_remove, PIP_OT_control_move)


#: The Object menu's entries: operator, icon, why it cannot run now (None: it can), what it needs (shown after
#: its label while it cannot run).
MENU_ENTRIES = (
    (PIP_OT_interpolate, 'SHAPEKEY_DATA', selection_problem, "select 2 meshes"),
    (PIP_OT_bezier, 'IPO_BEZIER', lambda context: extended_selection_problem(context, "BEZIER"), "select 2+ meshes"),
    (PIP_OT_patch, 'MESH_GRID', lambda context: extended_selection_problem(context, "PATCH"), "select 4 meshes"),
    (PIP_OT_sequence, 'SEQUENCE', lambda context: extended_selection_problem(context, "SEQUENCE"),
     "select 2+ meshes"),
    (PIP_OT_rebuild, 'FILE_REFRESH', rebuild_problem, "pick a PIP"),
    (PIP_OT_apply_at_frame, 'MESH_DATA', active_pip_problem, "pick a PIP"),
)


def menu_label(context, operator, problem, needs):
    """An entry's label: its name while it can run, else followed by what it needs ("PIP Patch (select 4
    meshes)"). F3 menu search lists results of equal score shortest label first (seen in Blender 3.4 under Xvfb;
    Blender's string search sorts its best matches by length) and highlights the first, so the longer labels
    of entries that cannot run put the ones that can first; the tooltip gives the full reason."""
    if problem(context) is None:
        return operator.bl_label
    return f"{operator.bl_label} ({'Object Mode' if context.mode != 'OBJECT' else needs})"


def menu_func(self, context):
    """Entries in View3D > Object (also found by F3 menu search, those that can run first: menu_label)."""
    self.layout.separator()
    for operator, icon, problem, needs in MENU_ENTRIES:
        self.layout.operator(operator.bl_idname, icon=icon, text=menu_label(context, operator, problem, needs))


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
