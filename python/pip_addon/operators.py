"""The Create PIP operator and its entry in the 3D viewport's Object menu."""
import traceback

import bpy

from . import mesh_io
from .core import NativeModuleError, build_pip

_METHODS = [
    ("auto", "Automatic", "Convex method when both shapes are convex, otherwise the general method"),
    ("convex", "Convex", "Exact PIP of two convex shapes; fails if either shape is not convex"),
    ("general", "General", "Locally supporting faces of the paper's section 4; works for non-convex shapes"),
]


def selection_problem(context):
    """Why the operator cannot run in ``context`` (one sentence), or None when it can."""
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


def operands(context):
    """(A, B): B is the active object, A the other selected one."""
    b = context.active_object
    a = next(obj for obj in context.selected_objects if obj != b)
    return a, b


def create_pip(context, method):
    """Build PIP(A, B) of the selection as a new object, hide A and B, and make the PIP active.

    Raises ValueError (pipcore.GeometryError included), NotImplementedError or NativeModuleError before
    anything is added to the file.
    """
    a, b = operands(context)
    depsgraph = context.evaluated_depsgraph_get()
    pip = build_pip(mesh_io.read_world_mesh(a, depsgraph), mesh_io.read_world_mesh(b, depsgraph), method)
    collection = context.collection or context.scene.collection
    obj = mesh_io.new_pip_object(f"PIP_{a.name}_{b.name}", collection, pip)
    scene = context.scene
    keyframe_linear(obj.data.shape_keys.key_blocks[mesh_io.PIP_KEY_NAME], scene.frame_start, scene.frame_end)
    for source in (a, b):
        source.hide_set(True)
        source.hide_render = True
    for selected in context.selected_objects:
        selected.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj
    return obj, pip


def keyframe_linear(key_block, frame_start, frame_end):
    """Keyframe the shape key's value 0 at frame_start and 1 at frame_end, linearly interpolated."""
    frame_end = max(frame_end, frame_start + 1)  # two keys on one frame would collapse into one
    for frame, value in ((frame_start, 0.0), (frame_end, 1.0)):
        key_block.value = value
        key_block.keyframe_insert("value", frame=frame)
    action = key_block.id_data.animation_data.action
    fcurve = action.fcurves.find(key_block.path_from_id("value"))
    for point in fcurve.keyframe_points:
        point.interpolation = 'LINEAR'
    key_block.value = 0.0


class PIP_OT_interpolate(bpy.types.Operator):
    """Create a new mesh that morphs the selected mesh into the active one over the scene's frame range"""
    bl_idname = "pip.interpolate"
    bl_label = "Create PIP"
    bl_options = {'REGISTER', 'UNDO'}

    method: bpy.props.EnumProperty(
        name="Method",
        description="How the interpolating polyhedron is computed",
        items=_METHODS,
        default="auto",
    )

    @classmethod
    def poll(cls, context):
        problem = selection_problem(context)
        if problem:
            cls.poll_message_set(problem)
        return problem is None

    def execute(self, context):
        a, b = operands(context)
        try:
            obj, pip = create_pip(context, self.method)
        except (ValueError, NotImplementedError, NativeModuleError) as exc:
            self.report({'ERROR'}, f"Cannot create a PIP from '{a.name}' (A) to '{b.name}' (B): {exc}")
            return {'CANCELLED'}
        except Exception as exc:  # Blender must never show a traceback for a user action
            traceback.print_exc()
            self.report({'ERROR'}, f"PIP failed unexpectedly ({type(exc).__name__}: {exc}); see the console")
            return {'CANCELLED'}
        self.report({'INFO'}, f"Created '{obj.name}': {len(pip.v0)} vertices, {len(pip.face_sizes)} faces "
                              f"({pip.method} method)")
        if not pip.exact:
            self.report({'WARNING'}, "Non-convex PIP: it contains inner faces, which a depth buffer hides")
        return {'FINISHED'}


def menu_func(self, context):
    """Entry in View3D > Object (also found by F3 menu search)."""
    self.layout.separator()
    self.layout.operator(PIP_OT_interpolate.bl_idname, icon='SHAPEKEY_DATA')


def register():
    """Register the operator and add the menu entry."""
    bpy.utils.register_class(PIP_OT_interpolate)
    bpy.types.VIEW3D_MT_object.append(menu_func)


def unregister():
    """Remove the menu entry and the operator."""
    bpy.types.VIEW3D_MT_object.remove(menu_func)
    bpy.utils.unregister_class(PIP_OT_interpolate)
