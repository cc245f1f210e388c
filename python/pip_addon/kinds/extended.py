"""The extended kinds: Bézier PIPs and PIP patches whose shape-key values are driven by t, or u and v.

One of the kinds (kinds/__init__.py): sources, estimate, create, rebuild, retime, timing_curves.

The mesh (core.combine): Basis = control 0 and one relative shape key per further control ("P1".."Pn" for a
Bézier PIP, "S(0,1)", "S(1,0)", "S(1,1)" for a patch). Each key's value is driven by that control's weight
in the object's custom properties t (Bézier) or u and v (patch), which are keyframed 0 → 1 over the
settings' frames at creation; the animator re-keys them at will. The drivers are SCRIPTED with plain
arithmetic (driver.is_simple_expression), so they run with "Auto Run Python Scripts" off and without this
add-on. Bake Weights turns the driven values into LINEAR keyframes at every frame (the glTF exporter samples
keyframed key values, not driven ones); Unbake Weights removes those keyframes and restores the drivers.

Materials: at creation the slots are the controls' slots one after the other, and each control stores where
its slots start (material_offset, which moves with it when the list is reordered). A face takes the material
of the first control, in order, that contributes a face to it, else of the first that contributes an edge (a
polygon next to that edge), see core.family.material_shapes. When a control's shape is changed or added,
its slots are found among the PIP's (the same materials in a row) or appended (materials.adopt); a rebuild
keeps the slots, so materials the user put into them stay.
"""
import bpy
import numpy as np

from .. import animation, compat, looks, materials, mesh_io, objects
from ..core import combine
from ..core.estimate import estimated_combination_faces
from ..core.motion import blended_motion
from ..guard import quiet

#: Group of the key-value fcurves written by Bake Weights (only these are removed by Unbake Weights).
WEIGHTS_GROUP = "PIP Weights"


def key_names(kind, k):
    """Names of the shape keys of controls 1..k-1 (control 0 is the Basis)."""
    if kind != "PATCH":
        return [f"P{i}" for i in range(1, k)]
    return [f"S({u},{v})" for u, v in combine.PATCH_CORNERS[1:k]]


def role(kind, index):
    """How the panel and messages name control ``index``: P0.. for a Bézier PIP or sequence, S(u,v) for a patch."""
    return f"P{index}" if kind != "PATCH" else "S({},{})".format(*combine.PATCH_CORNERS[index])


def ordered_selection(context):
    """The selected objects in control order: the others sorted by name, then the active one (last)."""
    active = context.active_object
    others = sorted((obj for obj in context.selected_objects if obj != active), key=lambda obj: obj.name)
    return others + [active]


def corners_by_position(shapes, view_rotation=None):
    """The four ``shapes`` as a patch's corners by where they are, [[S(0,0), S(0,1)], [S(1,0), S(1,1)]]: u = 0
    for the left two and 1 for the right two, v = 0 for the lower and 1 for the upper of each pair, as the PIP
    panel's grid draws them (issue #14: Blender 3.x has no selection order for objects).

    Left/right and up/down are the 3D view's when ``view_rotation`` (its 3×3 world → view rotation) is given;
    else world X, and world Z or, for shapes spread more along Y than Z (laid out on the ground), world Y as
    seen from above. Each shape is placed by the centre of its world bounding box.
    """
    centres = np.array([np.mean([np.array(obj.matrix_world) @ np.array([*corner, 1.0]) for corner in obj.bound_box],
                                axis=0)[:3] for obj in shapes])
    if view_rotation is not None:
        seen = centres @ np.asarray(view_rotation, dtype=np.float64).T
        right, up = seen[:, 0], seen[:, 1]
    else:
        spread = np.ptp(centres, axis=0)
        right, up = centres[:, 0], centres[:, 2] if spread[2] >= spread[1] else centres[:, 1]
    by_right = sorted(range(len(shapes)), key=lambda i: right[i])
    columns = [sorted(by_right[:2], key=lambda i: up[i]), sorted(by_right[2:], key=lambda i: up[i])]
    return [[shapes[i] for i in column] for column in columns]


def read_controls(kind, shapes, depsgraph, with_looks=False):
    """([MeshArrays in world space], [material index per polygon]) of the control objects; ``with_looks``: and
    [looks.SourceLooks], read from the same evaluated meshes (looks.read_sources_with_looks).

    Raises ValueError naming an empty slot or a non-mesh.
    """
    for i, obj in enumerate(shapes):
        if obj is None:
            raise ValueError(f"control {role(kind, i)} is empty: choose a shape in the PIP panel")
        if obj.type != 'MESH':
            raise ValueError(f"control {role(kind, i)} ('{obj.name}') is a {obj.type.lower()}, not a mesh")
    if with_looks:
        read, source_looks = looks.read_sources_with_looks(shapes, depsgraph)
        return [mesh for mesh, _ in read], [mats for _, mats in read], source_looks
    read = [mesh_io.read_world_source(obj, depsgraph) for obj in shapes]
    return [mesh for mesh, _ in read], [mats for _, mats in read]


def sources(settings):
    """The control shapes, in order (None for an empty slot)."""
    return [control.shape for control in settings.controls]


def build(kind, shapes, depsgraph, window_manager=None, method="auto", alignment="NONE"):
    """(core.family.BuildResult, material index per polygon of each control, [looks.SourceLooks]) of ``shapes``:
    loose parts paired with the first shape's, each shape aligned onto the first by ``alignment``
    (core.combine.build); the looks are read with the shapes."""
    meshes, polygon_materials, source_looks = read_controls(kind, shapes, depsgraph, with_looks=True)
    labels = [f"'{obj.name}' ({role(kind, i)})" for i, obj in enumerate(shapes)]
    result = objects.with_progress(window_manager, lambda progress: combine.build(
        kind, meshes, labels, progress, method, alignment_method=alignment))
    return result, polygon_materials, source_looks


def estimate(settings, depsgraph):
    """Estimated face count of the extended PIP the settings build (see core.estimate)."""
    meshes, _ = read_controls(settings.kind, sources(settings), depsgraph)
    return estimated_combination_faces(meshes, settings.method, sequence=settings.kind == "SEQUENCE")


def estimate_objects(shapes, depsgraph, kind="BEZIER"):
    """Estimated face count of the extended PIP of ``shapes``, before it exists."""
    return estimated_combination_faces([mesh_io.read_world_mesh(obj, depsgraph) for obj in shapes],
                                       sequence=kind == "SEQUENCE")


def create(context, shapes, kind="BEZIER", easing="LINEAR", method="auto", alignment="NONE", motion="RIGID",
           frame_start=None, frame_end=None):
    """Build the extended PIP ``kind`` of ``shapes`` (control order) as a new object; return (obj, result).

    alignment and motion as for a plain PIP: every shape is aligned onto the first, and the object moves so
    that the shape is each control in its own place where that control's weight is 1 (bake_motion); frames
    default to the scene's range. Raises ValueError or NativeModuleError before anything is added to the file.
    """
    depsgraph = context.evaluated_depsgraph_get()
    result, polygon_materials, source_looks = build(kind, shapes, depsgraph, context.window_manager, method,
                                                    alignment)
    label = "Bezier" if kind == "BEZIER" else "Patch"
    obj = objects.new_object(context, f"PIP_{label}_" + "_".join(obj.name for obj in shapes))
    slots = [materials.slot_materials(source) for source in shapes]
    store_choices(obj.pip, kind, shapes, [len(s) for s in slots], context.scene, easing)
    with quiet():
        obj.pip.method, obj.pip.alignment, obj.pip.motion = method, alignment, motion
        if frame_start is not None:
            obj.pip.frame_start = frame_start
        if frame_end is not None:
            obj.pip.frame_end = frame_end
    has_materials = any(source.data.materials for source in shapes)
    apply(obj, result, polygon_materials, new_materials=[m for s in slots for m in s] if has_materials else (),
          source_looks=source_looks)
    retime(obj)
    return obj, result


def store_choices(settings, kind, shapes, slot_counts, scene, easing):
    """Write kind, controls (with their first material slot), frames and easing without triggering updates."""
    with quiet():
        settings.is_pip, settings.kind = True, kind
        settings.controls.clear()
        offset = 0
        for obj, count in zip(shapes, slot_counts):
            control = settings.controls.add()
            control.shape, control.material_offset = obj, offset
            offset += count
        settings.frame_start, settings.frame_end = scene.frame_start, scene.frame_end
        settings.easing = easing


def rebuild(obj, depsgraph, window_manager=None):
    """Rebuild the extended PIP ``obj`` from its controls in place (keyframes, materials, modifiers kept).

    Raises like create(); the object is unchanged then. Returns the core.family.BuildResult.
    """
    settings = obj.pip
    objects.check_sources(obj, [(f"control {role(settings.kind, i)}", shape)
                                for i, shape in enumerate(sources(settings))])
    result, polygon_materials, source_looks = build(settings.kind, sources(settings), depsgraph, window_manager,
                                                    settings.method, settings.alignment)
    result = objects.in_mesh_order(obj, result)
    apply(obj, result, polygon_materials, source_looks=source_looks)
    bake_motion(obj)
    return result


def apply(obj, result, polygon_materials, new_materials=(), source_looks=None):
    """Put ``result`` into obj: the mesh (objects.apply_mesh, with the controls' looks.SourceLooks when given),
    drivers (or the bake), stats."""
    settings, family = obj.pip, result.mesh
    offsets = [c.material_offset for c in settings.controls][:family.k]
    objects.apply_mesh(obj, result, key_names(family.kind, family.k), polygon_materials, offsets,
                       new_materials=new_materials, source_looks=source_looks)
    ensure_parameters(obj)
    if settings.baked:
        bake_weights(obj)
    else:
        add_drivers(obj)
    objects.store_figures(settings, result)
    with quiet():
        for control, matrix in zip(settings.controls, result.alignment):
            control.alignment_matrix = matrix.ravel().tolist()
        settings.pivot = result.pivot.tolist()


def ensure_parameters(obj):
    """Give obj its parameter custom properties (t, or u and v) in [0, 1], keeping existing values."""
    for name in combine.parameters_of(obj.pip.kind):
        if obj.get(name) is None:
            obj[name] = 0.0
        obj.id_properties_ui(name).update(min=0.0, max=1.0, soft_min=0.0, soft_max=1.0, default=0.0,
                                          description=f"Parameter {name} of the PIP's shape family "
                                                      f"(drives its shape-key values)")


def parameter_path(name):
    """The data path of the object's custom property ``name``."""
    return f'["{name}"]'


def add_drivers(obj):
    """Drive each key's value by its control's weight: a SCRIPTED driver of plain arithmetic on t (or u, v)."""
    kind, key = obj.pip.kind, obj.data.shape_keys
    k = len(key.key_blocks)
    for name, term in zip(key_names(kind, k), combine.weight_terms(kind, k)[1:]):
        block = key.key_blocks[name]
        block.driver_remove("value")
        driver = block.driver_add("value").driver
        driver.type = 'SCRIPTED'
        for parameter in combine.parameters_of(kind):
            variable = driver.variables.new()
            variable.name, variable.type = parameter, 'SINGLE_PROP'
            variable.targets[0].id_type = 'OBJECT'
            variable.targets[0].id = obj
            variable.targets[0].data_path = parameter_path(parameter)
        driver.expression = term.expression()


def retime(obj):
    """Replace the parameters' keyframes by the add-on's ramps (0 at frame_start, 1 at frame_end, the settings'
    easing), then re-bake (at creation, and on Reset Timing: the one place the user's keys are replaced)."""
    settings = obj.pip
    write_ramp(obj, settings.frame_start, settings.frame_end, settings.easing)
    after_timing(obj)


def write_ramp(obj, frame_start, frame_end, easing):
    """Keyframe every parameter (t, or u and v) 0 at frame_start and 1 at frame_end, replacing its keys."""
    ensure_parameters(obj)
    for name in combine.parameters_of(obj.pip.kind):
        keyframe_parameter(obj, name, frame_start, frame_end, easing)


def timing_curves(obj):
    """The F-curves that time the family: the parameters' (t, or u and v) that have keyframes."""
    return [curve for name in combine.parameters_of(obj.pip.kind) for curve in [parameter_curve(obj, name)]
            if curve is not None]


def after_timing(obj):
    """What follows the parameters' curves once they changed: the weights' bake (when baked), the motion."""
    if obj.pip.baked:
        bake_weights(obj)
    bake_motion(obj)


def bake_motion(obj):
    """Keyframe obj's location and quaternion at every frame so that the shape is each control in its own place
    where that control's weight is 1: the controls' motions blended by their weights (core.motion.blended_motion),
    read from the parameters' curves at every frame, so it follows any keyframes the user gave t (or u, v)."""
    settings = obj.pip
    animation.remove_motion(obj)
    ends = [np.linalg.inv(np.array(c.alignment_matrix, dtype=np.float64).reshape(4, 4)) for c in settings.controls]
    unmoved = all(np.abs(end - np.eye(4)).max() < animation.IDENTITY_TOLERANCE for end in ends)
    if settings.motion == "NONE" or unmoved:
        return
    frames, names, pivot = bake_frames(obj), combine.parameters_of(settings.kind), np.array(settings.pivot)
    transforms = [blended_motion(settings.motion, ends, pivot,
                                 combine.weights(settings.kind, len(ends), {n: parameter_at(obj, n, f) for n in names}))
                  for f in frames]
    animation.write_transforms(obj, frames, transforms, animation.MOTION_GROUP)


def keyframe_parameter(obj, name, frame_start, frame_end, easing="LINEAR"):
    """Replace the keyframes of obj[name] by 0 at frame_start and 1 at frame_end with ``easing``."""
    def set_value(value):
        obj[name] = value

    path = parameter_path(name)
    fcurve = animation.keyframe_ramp(obj, path, obj, path, set_value, frame_start, frame_end, easing)
    scene = bpy.context.scene
    obj[name] = float(np.clip(fcurve.evaluate(scene.frame_current), 0.0, 1.0))


def parameter_curve(obj, name):
    """The fcurve of obj's custom property ``name``, or None."""
    return compat.find_fcurve(obj.animation_data, parameter_path(name))


def parameter_at(obj, name, frame):
    """obj[name] at ``frame`` (its fcurve if keyframed, else the stored value), clamped to [0, 1] like the
    property's hard limits."""
    fcurve = parameter_curve(obj, name)
    value = fcurve.evaluate(frame) if fcurve else float(obj.get(name, 0.0))
    return min(max(value, 0.0), 1.0)


def bake_frames(obj):
    """All integer frames from the first to the last keyframe of the parameters (and the settings' range)."""
    settings = obj.pip
    keys = [point.co[0] for name in combine.parameters_of(settings.kind)
            for fcurve in [parameter_curve(obj, name)] if fcurve for point in fcurve.keyframe_points]
    return animation.every_frame(keys, settings.frame_start, max(settings.frame_end, settings.frame_start + 1))


def bake_weights(obj):
    """Replace the drivers of the key values by LINEAR keyframes at every frame of bake_frames."""
    settings, key = obj.pip, obj.data.shape_keys
    k = len(key.key_blocks)
    frames = bake_frames(obj)
    names = combine.parameters_of(settings.kind)
    values = np.array([combine.weights(settings.kind, k, {n: parameter_at(obj, n, f) for n in names})
                       for f in frames])  # (frames, k)
    _remove_weight_curves(key)
    compat.new_action(key, f"{key.name}Action")
    for i, name in enumerate(key_names(settings.kind, k), start=1):
        key.key_blocks[name].driver_remove("value")
        animation.linear_curve(key, f'key_blocks["{name}"].value', 0, frames, values[:, i], WEIGHTS_GROUP)
    with quiet():
        settings.baked = True


def unbake_weights(obj):
    """Remove the baked key-value keyframes and drive the values again."""
    _remove_weight_curves(obj.data.shape_keys)
    add_drivers(obj)
    with quiet():
        obj.pip.baked = False


def _remove_weight_curves(key):
    """Delete the fcurves of an earlier bake (group WEIGHTS_GROUP); drop the key's action if left empty."""
    action = key.animation_data.action if key.animation_data else None
    if action is None:
        return
    animation.remove_group(key.animation_data, WEIGHTS_GROUP)
    if not compat.fcurves_of(key.animation_data):
        key.animation_data.action = None
        if action.users == 0:
            bpy.data.actions.remove(action)
