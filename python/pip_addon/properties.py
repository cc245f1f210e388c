"""What a PIP object remembers about how it was made (PIP_PG_settings on Object.pip) and its part pairs.

A plain PIP (kind "PIP") uses source_a and source_b; a Bézier PIP and a patch (kinds "BEZIER", "PATCH")
use the ordered list ``controls`` (a patch's four are S(0,0), S(0,1), S(1,0), S(1,1), drawn as a grid).
"""
import bpy

from . import kinds, live, materials
from .core.alignment import METHODS as ALIGNMENTS
from .core.motion import KINDS as MOTIONS
from .guard import is_quiet, quiet

METHODS = [
    ("auto", "Automatic", "Convex method when every shape is convex, otherwise the general method"),
    ("convex", "Convex", "Exact result for convex shapes; fails if a shape is not convex"),
    ("general", "General", "Locally supporting faces of the paper's section 4; works for non-convex shapes"),
]

EASINGS = [
    ("LINEAR", "Linear", "Constant speed: t grows linearly with the frame"),
    ("EASE_IN_OUT", "Ease In-Out", "Starts and ends slowly (Bézier with flat ends)"),
    ("EASE_IN", "Ease In", "Starts slowly (sine)"),
    ("EASE_OUT", "Ease Out", "Ends slowly (sine)"),
]

#: The settings' Easing: the choices plus what the curves are once the user reshaped them (read only).
TIMING_EASINGS = EASINGS + [("CUSTOM", "Custom", "Custom timing: the keys were edited in the Graph Editor; "
                                                  "Start and End stretch them, Reset Timing replaces them")]

KINDS = [
    ("PIP", "PIP", "(1-t)·A ⊕ t·B of two shapes, key value keyframed"),
    ("BEZIER", "Bézier PIP", "Σ Bernstein weight · control shape, key values driven by the property t"),
    ("PATCH", "PIP Patch", "Bilinear patch of four shapes, key values driven by the properties u and v"),
    ("SEQUENCE", "PIP Sequence", "One shape after another, each reached at a keyframe; key values keyframed"),
]

#: The 4×4 identity, row major: the alignment of a shape that is not moved.
IDENTITY = (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)

EE_MATERIALS = [
    ("A", "From A", "Edge-edge faces take the material of a face of A next to their edge"),
    ("B", "From B", "Edge-edge faces take the material of a face of B next to their edge"),
    ("SLOT", "Slot", "Edge-edge faces take the material slot chosen below"),
]

def _rebuild_if_live(settings, context):
    """Update callback of what changes the geometry: rebuild (debounced) when live update is on."""
    if not is_quiet() and settings.is_pip and settings.live_update:
        live.schedule(settings.id_data)


def _timing(settings):
    """kinds.timing of the settings' object: what its curves really have (None when not a keyed PIP)."""
    obj = settings.id_data
    return kinds.timing(obj) if settings.is_pip and obj.type == 'MESH' else None


def _frame_getter(index, default):
    """get() of Start (index 0) / End (1): the first / last keyframe of the timing curves, else the stored value."""
    name = ("frame_start", "frame_end")[index]

    def get(settings):
        now = _timing(settings)
        return round(now[index]) if now else settings.get(name, default)
    return get


def _frame_setter(index):
    """set() of Start / End: stretch the user's keys onto the new range (kinds.set_range); quiet: store only."""
    name = ("frame_start", "frame_end")[index]

    def set_frame(settings, value):
        settings[name] = value
        if is_quiet() or not settings.is_pip:
            return
        span = [settings.frame_start, settings.frame_end]
        span[index] = value
        kinds.set_range(settings.id_data, *span)
    return set_frame


def _get_easing(settings):
    """get() of Easing: the ramp the timing curves still are, CUSTOM after Graph Editor edits."""
    now = _timing(settings)
    names = [item[0] for item in TIMING_EASINGS]
    return names.index(now[2]) if now else settings.get("easing", 0)


def _set_easing(settings, value):
    """set() of Easing: changes only curves that are still the add-on's ramp; says so in the status otherwise."""
    easing = TIMING_EASINGS[value][0]
    if easing == kinds.CUSTOM:
        return  # what the curves are, not something to set
    settings["easing"] = value
    if is_quiet() or not settings.is_pip:
        return
    if not kinds.set_easing(settings.id_data, easing):
        with quiet():
            settings.status = ("Easing not applied: the timing is custom (keys edited in the Graph Editor); "
                               "Reset Timing replaces it")


def _rebake(settings, context):
    """Update callback of the motion kind: rewrite the motion only (the user's keyframes on t stay)."""
    if not is_quiet() and settings.is_pip:
        kinds.of(settings.id_data).bake_motion(settings.id_data)


def _lock_interface(settings, context):
    """Update callback of Exact Solid in Renders: turning it on turns on Render > Lock Interface, which Blender
    asks for when render handlers change data (render.py swaps the PIP's mesh during the render)."""
    if settings.exact_in_renders and context is not None and context.scene is not None:
        context.scene.render.use_lock_interface = True


def _pair_edited(pair, context):
    """Update callback of a part pair: the user now owns the pairing."""
    if not is_quiet():
        settings = pair.id_data.pip
        with quiet():
            settings.custom_pairs = True
        _rebuild_if_live(settings, context)


def _is_other_mesh(settings, obj):
    """Pointer poll: a mesh object other than the PIP itself."""
    return obj.type == 'MESH' and obj != settings.id_data


class PIP_PG_pair(bpy.types.PropertyGroup):
    """One pair of loose parts: part of A and part of B whose PIP is built (-1: a point)."""
    part_a: bpy.props.IntProperty(name="Part of A", description="Loose part of A (-1: grows from a point)",
                                  min=-1, default=-1, update=_pair_edited)
    part_b: bpy.props.IntProperty(name="Part of B", description="Loose part of B (-1: shrinks to a point)",
                                  min=-1, default=-1, update=_pair_edited)


def _control_edited(control, context):
    """Update callback of a control shape: find its materials among the PIP's, then rebuild if live."""
    if not is_quiet():
        materials.adopt(control.id_data, control)
    _rebuild_if_live(control.id_data.pip, context)


def _is_control_candidate(control, obj):
    """Pointer poll of a control: a mesh object other than the PIP itself."""
    return obj.type == 'MESH' and obj != control.id_data


def _control_index(control):
    """The position of ``control`` in its object's list (from its path, "pip.controls[2]")."""
    path = control.path_from_id()
    return int(path[path.rindex("[") + 1:-1])


def _get_reached_frame(control):
    """get() of a sequence shape's Frame: read from the keys (kinds.sequence.reached_frames), 0 without keys."""
    obj = control.id_data
    frames = kinds.sequence.reached_frames(obj) if obj.pip.kind == "SEQUENCE" and obj.data.shape_keys else None
    index = _control_index(control)
    return round(frames[index]) if frames and index < len(frames) else 0


def _set_reached_frame(control, value):
    """set() of Frame: move that shape's keys (kinds.sequence.move_shape); a refusal goes into the status."""
    obj = control.id_data
    if is_quiet() or obj.pip.kind != "SEQUENCE":
        return
    try:
        kinds.sequence.move_shape(obj, _control_index(control), value)
    except ValueError as exc:
        with quiet():
            obj.pip.status = f"Frame not changed: {exc}"


class PIP_PG_control(bpy.types.PropertyGroup):
    """One control shape of a Bézier PIP or patch, in order."""
    shape: bpy.props.PointerProperty(name="Shape", description="Mesh object used as this control shape",
                                     type=bpy.types.Object, poll=_is_control_candidate, update=_control_edited)
    material_offset: bpy.props.IntProperty(name="First Slot", min=0,
                                           description="Material slot where this shape's materials start")
    alignment_matrix: bpy.props.FloatVectorProperty(name="Alignment Matrix", size=16, default=IDENTITY,
                                                    description="M of the last build (this shape moved onto the "
                                                                "first: P' = M·P), row major")
    frame: bpy.props.IntProperty(name="Frame", description="Frame where a PIP Sequence is this shape (read "
                                                           "from its keys; a change moves that shape's keys, "
                                                           "between the neighbouring shapes' frames)",
                                 get=_get_reached_frame, set=_set_reached_frame)


class PIP_PG_settings(bpy.types.PropertyGroup):
    """How a PIP object was made, so it can be rebuilt; figures of the last build."""
    is_pip: bpy.props.BoolProperty(name="Is PIP", description="This object was made by Create PIP, "
                                                               "Bézier PIP or PIP Patch")
    kind: bpy.props.EnumProperty(name="Kind", description="Which family of shapes this object holds",
                                 items=KINDS, default="PIP")
    controls: bpy.props.CollectionProperty(name="Controls", type=PIP_PG_control,
                                           description="Control shapes of a Bézier PIP or patch, in order")
    control_index: bpy.props.IntProperty(name="Active Control", description="Control selected in the list",
                                         min=0)
    baked: bpy.props.BoolProperty(name="Baked", description="The key values are keyframes (Bake Weights), "
                                                            "not drivers")
    source_a: bpy.props.PointerProperty(name="Source A", description="Mesh the PIP starts as (t = 0)",
                                        type=bpy.types.Object, poll=_is_other_mesh, update=_rebuild_if_live)
    source_b: bpy.props.PointerProperty(name="Source B", description="Mesh the PIP ends as (t = 1)",
                                        type=bpy.types.Object, poll=_is_other_mesh, update=_rebuild_if_live)
    method: bpy.props.EnumProperty(name="Method", description="How the interpolating polyhedron is computed",
                                   items=METHODS, default="auto", update=_rebuild_if_live)
    alignment: bpy.props.EnumProperty(name="Alignment", description="How B is placed onto A before the sum",
                                      items=ALIGNMENTS, default="NONE", update=_rebuild_if_live)
    motion: bpy.props.EnumProperty(name="Motion", description="How the object moves from A's place to B's",
                                   items=MOTIONS, default="RIGID", update=_rebake)
    frame_start: bpy.props.IntProperty(name="Start", description="Frame where t = 0: the PIP is A (its first "
                                                                   "control; for a patch u = v = 0). Read from the "
                                                                   "keys; a change stretches them",
                                       default=1, get=_frame_getter(0, 1), set=_frame_setter(0))
    frame_end: bpy.props.IntProperty(name="End", description="Frame where t = 1: the PIP is B (its last "
                                                                 "control; for a patch u = v = 1). Read from the "
                                                                 "keys; a change stretches them",
                                     default=250, get=_frame_getter(1, 250), set=_frame_setter(1))
    easing: bpy.props.EnumProperty(name="Easing", description="How t follows the frame (read from the keys; a "
                                                              "change applies only to the add-on's own ramp)",
                                   items=TIMING_EASINGS, default="LINEAR", get=_get_easing, set=_set_easing)
    ee_material: bpy.props.EnumProperty(name="Edge Faces", items=EE_MATERIALS, default="A",
                                        description="Material of faces made of an edge of A and an edge of B",
                                        update=_rebuild_if_live)
    ee_slot: bpy.props.IntProperty(name="Slot", description="Material slot of edge-edge faces (Slot choice)",
                                   min=0, default=0, update=_rebuild_if_live)
    live_update: bpy.props.BoolProperty(name="Live Update", default=True, update=_rebuild_if_live,
                                        description="Rebuild when a source's geometry, modifiers or "
                                                    "transform change (debounced)")
    exact_in_renders: bpy.props.BoolProperty(
        name="Exact Solid in Renders", default=False, update=_lock_interface,
        description="Final renders (F12, command line) show the exact solid at each frame: no inner faces, for "
                    "glass and transparency; the file keeps its animated mesh. Convex PIPs: milliseconds; "
                    "non-convex ones: slower, seconds per frame on large pairs (Bézier PIPs and patches: one cut "
                    "per further shape). Turns on Render > Lock Interface")
    custom_pairs: bpy.props.BoolProperty(name="Custom Pairs", update=_rebuild_if_live,
                                         description="Use the part pairs of the list instead of the automatic "
                                                     "assignment")
    pairs: bpy.props.CollectionProperty(name="Pairs", type=PIP_PG_pair,
                                        description="Which loose part of A morphs into which part of B")
    pair_index: bpy.props.IntProperty(name="Active Pair", description="Pair selected in the list")
    material_offset_b: bpy.props.IntProperty(name="First Slot of B", min=0,
                                             description="Material slot where B's materials start")
    alignment_matrix: bpy.props.FloatVectorProperty(name="Alignment Matrix", size=16, default=IDENTITY,
                                                    description="M of the last build (B' = M·B), row major")
    pivot: bpy.props.FloatVectorProperty(name="Pivot", size=3, subtype='TRANSLATION',
                                         description="A's centroid: the point the motion rotates about")
    stat_vertices: bpy.props.IntProperty(name="Vertices", description="Vertices of the last build")
    stat_faces: bpy.props.IntProperty(name="Faces", description="Faces of the last build")
    stat_exact: bpy.props.BoolProperty(name="Exact", description="Faces are exactly the boundary "
                                                                 "(otherwise a superset with inner faces)")
    stat_build_ms: bpy.props.FloatProperty(name="Build Time", description="Time of the last build (ms)")
    stat_mid_volume: bpy.props.FloatProperty(name="Mid Volume", description="Volume at t = 0.5")
    stat_parts: bpy.props.IntVectorProperty(name="Parts", size=2, description="Loose parts of A and of B")
    status: bpy.props.StringProperty(name="Status", description="Result of the last build or its error")


CLASSES = (PIP_PG_pair, PIP_PG_control, PIP_PG_settings)


def register():
    """Register the property groups and attach the settings to every Object as Object.pip."""
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Object.pip = bpy.props.PointerProperty(type=PIP_PG_settings, name="PIP",
                                                     description="PIP settings of this object")


def unregister():
    """Remove Object.pip and the property groups."""
    del bpy.types.Object.pip
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
