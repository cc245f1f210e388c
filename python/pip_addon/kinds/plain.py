"""The plain PIP: (1-t)·A ⊕ t·B of two source objects, its key value t keyframed 0 → 1, and its motion.

One of the kinds (kinds/__init__.py): sources, estimate, create, rebuild, retime, timing_curves. The mesh
is the family of k = 2 controls (core.pipeline: loose parts paired, B aligned onto A), Basis = A's end and
the key "PIP" = B's end. With an alignment, the object's transform is keyed at every frame (bake_motion) so
that the shape is A in place at the first frame and B in place at the last.
"""
import numpy as np
from .. import animation, compat, looks, materials, mesh_io, objects
from ..core import pipeline
from ..core.estimate import estimated_faces
from ..core.motion import motion_matrix
from ..guard import quiet

#: Name of the shape key that holds the PIP's t=1 positions (its value is t).
KEY_NAME = "PIP"
#: The data path of the key value t on the mesh's Key datablock.
VALUE_PATH = f'key_blocks["{KEY_NAME}"].value'


def sources(settings):
    """The source objects, A then B (None for an empty slot)."""
    return [settings.source_a, settings.source_b]


def read_objects(a, b, depsgraph, frames=(None, None)):
    """(mesh A, material indices A, mesh B, material indices B) of objects a and b in world space, A as it is
    at frames[0] (the PIP's first frame) and B at frames[1] (its last); None: the current frame."""
    _check_meshes(a, b)
    return (*mesh_io.read_world_source_at(a, depsgraph, frames[0]),
            *mesh_io.read_world_source_at(b, depsgraph, frames[1]))


def read_with_looks(a, b, depsgraph, frames=(None, None)):
    """(read_objects' tuple, [looks.SourceLooks of A, of B]), each source's shape and looks from one evaluated
    mesh (looks.read_sources_with_looks)."""
    _check_meshes(a, b)
    shapes, source_looks = looks.read_sources_with_looks([a, b], depsgraph, frames)
    return (*shapes[0], *shapes[1]), source_looks


def _check_meshes(a, b):
    """Raise ValueError unless a and b are mesh objects."""
    for label, obj in (("A", a), ("B", b)):
        if obj is None or obj.type != 'MESH':
            raise ValueError(f"source {label} is missing or not a mesh")


def options_of(settings):
    """pipeline.BuildOptions from the object settings (custom pairs only when the user chose them)."""
    pairs = [(p.part_a, p.part_b) for p in settings.pairs] if settings.custom_pairs else None
    return pipeline.BuildOptions(method=settings.method, alignment=settings.alignment, pairs=pairs)


def estimate(settings, depsgraph):
    """Estimated face count of the PIP these settings build (see core.estimate)."""
    mesh_a, _, mesh_b, _ = read_objects(settings.source_a, settings.source_b, depsgraph)
    return estimated_faces(mesh_a, mesh_b)


def estimate_objects(pair, depsgraph):
    """Estimated face count of the PIP of ``pair`` (objects A, B), before it exists."""
    return estimated_faces(*(mesh_io.read_world_mesh(obj, depsgraph) for obj in pair))


def build(options, read, window_manager=None):
    """pipeline.build with ``options`` of read sources (mesh A, mats A, mesh B, mats B), with progress."""
    return objects.with_progress(window_manager, lambda progress: pipeline.build(read[0], read[2], options,
                                                                                   progress))


def create(context, pair, **choices):
    """Build PIP(A, B) of ``pair`` (objects A, B) as a new object with settings ``choices`` (PIP_PG_settings
    fields); return (obj, result). Raises ValueError or NativeModuleError before anything is added to the file."""
    a, b = pair
    scene, depsgraph = context.scene, context.evaluated_depsgraph_get()
    frames = (choices.get("frame_start", scene.frame_start), choices.get("frame_end", scene.frame_end))
    read, source_looks = read_with_looks(a, b, depsgraph, frames)
    options = pipeline.BuildOptions(method=choices.get("method", "auto"), alignment=choices.get("alignment", "NONE"))
    result = build(options, read, context.window_manager)
    obj = objects.new_object(context, f"PIP_{a.name}_{b.name}")
    _store_choices(obj.pip, a, b, context.scene, choices)
    slots_a, slots_b = materials.slot_materials(a), materials.slot_materials(b)
    with quiet():
        obj.pip.material_offset_b = len(slots_a)
    apply(obj, result, read, new_materials=slots_a + slots_b if (a.data.materials or b.data.materials) else (),
          source_looks=source_looks)
    retime(obj)
    return obj, result


def _store_choices(settings, a, b, scene, choices):
    """Write sources, frame range and the user's choices into ``settings`` without triggering updates."""
    with quiet():
        settings.is_pip, settings.kind = True, "PIP"
        settings.source_a, settings.source_b = a, b
        settings.frame_start, settings.frame_end = scene.frame_start, scene.frame_end
        for name, value in choices.items():
            setattr(settings, name, value)


def rebuild(obj, depsgraph, window_manager=None):
    """Rebuild the PIP object ``obj`` from its sources in place, keeping keyframes, materials, modifiers.

    Raises like create(); the object is unchanged then. Returns the core.family.BuildResult.
    """
    objects.check_sources(obj, (("source A", obj.pip.source_a), ("source B", obj.pip.source_b)))
    frames = (obj.pip.frame_start, obj.pip.frame_end)
    read, source_looks = read_with_looks(obj.pip.source_a, obj.pip.source_b, depsgraph, frames)
    result = objects.in_mesh_order(obj, build(options_of(obj.pip), read, window_manager))
    apply(obj, result, read, source_looks=source_looks)
    bake_motion(obj)
    return result


def apply(obj, result, read, new_materials=(), source_looks=None):
    """Put ``result`` into obj: the mesh (objects.apply_mesh, with the sources' looks.SourceLooks when given),
    the PIP's own face attributes, stats."""
    settings = obj.pip
    edge_faces = settings.ee_slot if settings.ee_material == "SLOT" else settings.ee_material
    mesh = objects.apply_mesh(obj, result, [KEY_NAME], [read[1], read[3]], [0, settings.material_offset_b],
                              edge_faces, new_materials, source_looks)
    family = result.mesh
    for name, values in (("pip_kind", 3 * family.face_dims[:, 0] + family.face_dims[:, 1]),
                         ("pip_source_a", family.face_features[:, 0]), ("pip_source_b", family.face_features[:, 1]),
                         ("pip_pair", result.face_pairs)):
        mesh_io.set_face_ints(mesh, name, values)
    objects.store_figures(settings, result)
    _store_pairing(settings, result)


def _store_pairing(settings, result):
    """Pairs, alignment and pivot of ``result`` into the settings (no update callbacks)."""
    with quiet():
        settings.alignment_matrix = result.alignment.ravel().tolist()
        settings.pivot = result.pivot.tolist()
        if not settings.custom_pairs:
            settings.pairs.clear()
            for i, j in result.pairs:
                pair = settings.pairs.add()
                pair.part_a, pair.part_b = i, j


def retime(obj):
    """Replace the key value's keyframes by the add-on's ramp over the settings' frames and easing, then the
    motion (at creation, and on Reset Timing: the one place the user's keys are replaced)."""
    settings = obj.pip
    write_ramp(obj, settings.frame_start, settings.frame_end, settings.easing)
    after_timing(obj)


def write_ramp(obj, frame_start, frame_end, easing):
    """Keyframe the key value 0 at frame_start and 1 at frame_end with ``easing``, replacing its keys."""
    key = obj.data.shape_keys
    if key is not None and KEY_NAME in key.key_blocks:
        keyframe_value(key.key_blocks[KEY_NAME], frame_start, frame_end, easing)


def timing_curves(obj):
    """The F-curves that time the morph: the key value's (none when it has no keyframes)."""
    return [curve for curve in [value_curve(obj)] if curve is not None]


def after_timing(obj):
    """What follows the timing curves once they changed: the motion bake."""
    bake_motion(obj)


def keyframe_value(key_block, frame_start, frame_end, easing="LINEAR"):
    """Keyframe the key's value 0 at frame_start and 1 at frame_end with ``easing`` (properties.EASINGS)."""
    def set_value(value):
        key_block.value = value

    animation.keyframe_ramp(key_block, "value", key_block.id_data, VALUE_PATH, set_value, frame_start, frame_end,
                            easing)
    key_block.value = 0.0


def value_curve(obj):
    """The fcurve of the key value t, or None."""
    key = obj.data.shape_keys
    return compat.find_fcurve(key.animation_data, VALUE_PATH) if key else None


def bake_motion(obj):
    """Keyframe obj's location and quaternion at every frame so the PIP moves from A's place to B's.

    t at a frame is read from the key value's fcurve, so the motion stays in step with any easing and with
    keyframes the user moved; rotation is an exact slerp at every frame, linear between frames.
    """
    settings = obj.pip
    matrix = np.array(settings.alignment_matrix, dtype=np.float64).reshape(4, 4)
    animation.remove_motion(obj)
    curve = value_curve(obj)
    unmoved = np.abs(matrix - np.eye(4)).max() < animation.IDENTITY_TOLERANCE
    if settings.motion == "NONE" or curve is None or unmoved:
        return
    frames = animation.every_frame([p.co[0] for p in curve.keyframe_points], settings.frame_start,
                                   settings.frame_end)
    end, pivot = np.linalg.inv(matrix), np.array(settings.pivot)
    transforms = [motion_matrix(settings.motion, end, pivot, min(max(curve.evaluate(f), 0.0), 1.0))
                  for f in frames]
    animation.write_transforms(obj, frames, transforms, animation.MOTION_GROUP)
