"""The PIP Sequence: one object through an ordered list of shapes P0 … Pn, each reached at a keyframe (#14).

One of the kinds (kinds/__init__.py). The mesh is the k-shape combination Σ wᵢ·Pᵢ (core.combine, kind
"SEQUENCE", pipcore.sequence: convex or not) with hat-function weights: Basis = P0 and one relative shape key "Pi" per
further shape, whose value is keyframed (no drivers, so it plays, renders and exports to glTF as it is).
Shape Pᵢ is reached at frame fᵢ: key Pᵢ is 0 at fᵢ₋₁, 1 at fᵢ and 0 at fᵢ₊₁ (the last one stays 1), so
between fᵢ and fᵢ₊₁ only the values of Pᵢ and Pᵢ₊₁ are non-zero, they sum to 1 (the Basis weight is
1 - Σ values) and the segment is exactly PIP(Pᵢ, Pᵢ₊₁).

The sum stays 1 with every easing offered (EASING_KEYS): on each segment both curves use the same
interpolation over the same frames, b + c·g(x) with one g and opposite changes c, so they are mirror images
(linear, or Blender's sine easings; not Bézier, whose automatic handles need not mirror).

The frames are read from the keys (reached_frames). Moving a shape's frame (move_shape) maps every key and
handle of every curve piecewise linearly with the other shapes' frames fixed, so keys the user added or
reshaped keep their place in their segment; Start / End stretch them all (kinds.set_range). Only a change of
the number of shapes and Reset Timing write fresh keys. Alignment and Motion are not offered (motion "NONE").
"""
import numpy as np

from .. import animation, compat, materials, objects
from ..guard import quiet
from . import extended

KIND = "SEQUENCE"

#: Keyframe interpolation and easing of each easing choice (properties.EASINGS' ids): mirror-image pairs only.
EASING_KEYS = {"LINEAR": ('LINEAR', 'AUTO'), "EASE_IN_OUT": ('SINE', 'EASE_IN_OUT'),
               "EASE_IN": ('SINE', 'EASE_IN'), "EASE_OUT": ('SINE', 'EASE_OUT')}

#: The easing timing() reports once the keys are no longer the hats write_keys makes (kinds.CUSTOM).
CUSTOM = "CUSTOM"

sources = extended.sources
estimate = extended.estimate


def estimate_objects(shapes, depsgraph):
    """Estimated face count of the sequence of ``shapes``, before it exists (the neighbouring pairs' sum)."""
    return extended.estimate_objects(shapes, depsgraph, KIND)


def even_frames(frame_start, frame_end, k):
    """k whole frames spread evenly from frame_start to frame_end; ValueError when they do not fit."""
    if frame_end - frame_start < k - 1:
        raise ValueError(f"{k} shapes need at least {k} frames (got {frame_start}-{frame_end})")
    return [int(round(frame_start + (frame_end - frame_start) * i / (k - 1))) for i in range(k)]


def create(context, shapes, frames=None, easing="LINEAR"):
    """Build the sequence of ``shapes`` (in order) as a new object, Pᵢ reached at frames[i] (default: spread
    over the scene's range); return (obj, result). Raises ValueError before anything is added to the file."""
    scene, depsgraph = context.scene, context.evaluated_depsgraph_get()
    frames = list(frames) if frames else even_frames(scene.frame_start, scene.frame_end, len(shapes))
    result, polygon_materials, source_looks = extended.build(KIND, shapes, depsgraph, context.window_manager,
                                                             "auto", "NONE")
    obj = objects.new_object(context, "PIP_Sequence_" + "_".join(obj.name for obj in shapes))
    slots = [materials.slot_materials(source) for source in shapes]
    extended.store_choices(obj.pip, KIND, shapes, [len(s) for s in slots], scene, easing)
    with quiet():
        obj.pip.method, obj.pip.alignment, obj.pip.motion = "auto", "NONE", "NONE"
        obj.pip.frame_start, obj.pip.frame_end = frames[0], frames[-1]
    has_materials = any(source.data.materials for source in shapes)
    apply(obj, result, polygon_materials, new_materials=[m for s in slots for m in s] if has_materials else (),
          source_looks=source_looks)
    write_keys(obj, frames, easing)
    return obj, result


def rebuild(obj, depsgraph, window_manager=None):
    """Rebuild the sequence ``obj`` from its shapes in place (keyframes, materials, modifiers kept). When the
    number of shapes changed, fresh keys spread the shapes over the old first..last frame. Raises like create();
    the object is unchanged then."""
    settings = obj.pip
    objects.check_sources(obj, [(f"shape P{i}", shape) for i, shape in enumerate(sources(settings))])
    before, easing = reached_frames(obj), settings.easing
    frames = None
    if before is None or len(before) != len(settings.controls):
        span = (before[0], before[-1]) if before else (settings.frame_start, settings.frame_end)
        frames = even_frames(round(span[0]), round(span[1]), len(settings.controls))
    # Always "auto" (the panel offers no method for a sequence; files from before #13 stored "convex").
    result, polygon_materials, source_looks = extended.build(KIND, sources(settings), depsgraph, window_manager,
                                                             "auto", "NONE")
    result = objects.in_mesh_order(obj, result)
    apply(obj, result, polygon_materials, source_looks=source_looks)
    if frames is not None:
        write_keys(obj, frames, easing if easing in EASING_KEYS else "LINEAR")
    return result


def apply(obj, result, polygon_materials, new_materials=(), source_looks=None):
    """Put ``result`` into obj: the mesh with keys P1..Pn (objects.apply_mesh) and the figures."""
    family = result.mesh
    offsets = [c.material_offset for c in obj.pip.controls][:family.k]
    objects.apply_mesh(obj, result, extended.key_names(KIND, family.k), polygon_materials, offsets,
                       new_materials=new_materials, source_looks=source_looks)
    objects.store_figures(obj.pip, result)


def value_path(name):
    """The data path of key ``name``'s value on the Key datablock."""
    return f'key_blocks["{name}"].value'


def key_curves(obj):
    """The F-curve of every key P1..Pn in order (None where a key has none); [] without shape keys."""
    key = obj.data.shape_keys
    if key is None:
        return []
    names = extended.key_names(KIND, len(key.key_blocks))
    return [compat.find_fcurve(key.animation_data, value_path(name)) for name in names]


def timing_curves(obj):
    """The F-curves that time the sequence: the keys' values that have keyframes."""
    return [curve for curve in key_curves(obj) if curve is not None]


def write_keys(obj, frames, easing="LINEAR"):
    """Replace the keys' keyframes by the hats that reach Pᵢ at frames[i] with ``easing`` (EASING_KEYS)."""
    key = obj.data.shape_keys
    _remove_value_curves(key)
    frame_now = obj.users_scene[0].frame_current if obj.users_scene else frames[0]
    for i, name in enumerate(extended.key_names(KIND, len(key.key_blocks)), start=1):
        block = key.key_blocks[name]
        for frame, value in _hat(frames, i):
            block.value = value
            block.keyframe_insert("value", frame=frame)
        curve = compat.find_fcurve(key.animation_data, value_path(name))
        set_curve_easing(curve, easing)
        block.value = float(np.clip(curve.evaluate(frame_now), 0.0, 1.0))


def _hat(frames, i):
    """The (frame, value) keys of Pᵢ's hat: 0 at frames[i-1], 1 at frames[i], 0 at frames[i+1] if there is one."""
    return [(frames[i - 1], 0.0), (frames[i], 1.0)] + ([(frames[i + 1], 0.0)] if i + 1 < len(frames) else [])


def _remove_value_curves(key):
    """Delete every F-curve of a key value P1, P2, … (also of keys a shorter list no longer has)."""
    for curve in [c for c in compat.fcurves_of(key.animation_data)
                  if c.data_path.startswith('key_blocks["P') and c.data_path.endswith('"].value')]:
        compat.remove_fcurve(key.animation_data, curve)


def set_curve_easing(curve, easing="LINEAR"):
    """Give every keyframe of ``curve`` the interpolation of ``easing`` (EASING_KEYS)."""
    interpolation, ease = EASING_KEYS[easing]
    for point in curve.keyframe_points:
        point.interpolation, point.easing = interpolation, ease
    curve.update()


def reached_frames(obj):
    """[f₀ … fₙ]: the frame each shape is reached at, read from the keys (fᵢ: the first key of Pᵢ's curve at
    its largest value; f₀: the first key of P1's curve); None when a key has no keyframes."""
    curves = key_curves(obj)
    if not curves or any(curve is None or not curve.keyframe_points for curve in curves):
        return None
    frames = [min(point.co[0] for point in curves[0].keyframe_points)]
    for curve in curves:
        points = sorted(curve.keyframe_points, key=lambda point: point.co[0])
        peak = max(point.co[1] for point in points)
        frames.append(next(point.co[0] for point in points if point.co[1] == peak))
    return frames


def timing(obj):
    """(first key frame, last key frame, easing) as kinds.timing: easing is an EASING_KEYS choice while the
    keys are still the hats write_keys makes (at whatever frames), else CUSTOM; None when nothing is keyed."""
    curves = timing_curves(obj)
    span = animation.key_range(curves)
    if span is None:
        return None
    return span[0], span[1], _hat_easing(obj)


def _hat_easing(obj):
    """The easing of keys that are still write_keys' hats, else CUSTOM."""
    frames, curves = reached_frames(obj), key_curves(obj)
    if frames is None or np.any(np.diff(frames) <= 0):
        return CUSTOM
    choices = set()
    for i, curve in enumerate(curves, start=1):
        points = sorted(curve.keyframe_points, key=lambda point: point.co[0])
        expected = _hat(frames, i)
        if len(points) != len(expected) or any(abs(p.co[0] - f) > animation.FRAME_TOLERANCE or p.co[1] != v
                                               for p, (f, v) in zip(points, expected)):
            return CUSTOM
        for point in points[:-1]:  # the interpolation of the last key shapes nothing
            choices.add(next((name for name, (interpolation, ease) in EASING_KEYS.items()
                              if point.interpolation == interpolation
                              and (interpolation == 'LINEAR' or point.easing == ease)), CUSTOM))
    return choices.pop() if len(choices) == 1 else CUSTOM


def move_shape(obj, index, frame):
    """Reach shape ``index`` at ``frame``: every key and handle of every curve is mapped piecewise linearly
    from the old frames onto the new ones (the other shapes' frames fixed; before the first and after the last
    shifted), so the user's keys keep their place in their segments. Raises ValueError outside the frames of
    the neighbouring shapes."""
    old = reached_frames(obj)
    if old is None:
        raise ValueError(f"'{obj.name}' has a key without keyframes: Reset Timing writes them")
    if not 0 <= index < len(old):
        raise ValueError(f"'{obj.name}' has no shape P{index} (it has P0-P{len(old) - 1})")
    if np.any(np.diff(old) <= 0):
        raise ValueError(f"the shapes of '{obj.name}' are not reached in order: Reset Timing puts them in order")
    low = old[index - 1] if index > 0 else -np.inf
    high = old[index + 1] if index + 1 < len(old) else np.inf
    if not low < frame < high:
        raise ValueError(f"P{index} must be reached after P{index - 1} (frame {low:g}) and before P{index + 1} "
                         f"(frame {high:g}); {frame:g} is not between them")
    new = list(old)
    new[index] = frame
    for curve in timing_curves(obj):
        _map_curve(curve, old, new)


def _map_curve(curve, old, new):
    """Move every key and handle x of ``curve`` by the piecewise linear map of frames ``old`` onto ``new``."""
    def moved(x):
        if x < old[0]:
            return x + new[0] - old[0]
        if x > old[-1]:
            return x + new[-1] - old[-1]
        return float(np.interp(x, old, new))

    animation.move_keys(curve, moved)


def retime(obj):
    """Replace the keys by hats over the settings' frames and easing (at Reset Timing)."""
    write_ramp(obj, obj.pip.frame_start, obj.pip.frame_end, obj.pip.easing)


def write_ramp(obj, frame_start, frame_end, easing):
    """Hats that spread the shapes evenly over frame_start..frame_end with ``easing``, replacing the keys."""
    write_keys(obj, even_frames(frame_start, frame_end, len(obj.pip.controls)), easing)


def after_timing(obj):
    """Nothing follows the keys of a sequence (no motion, no bake)."""


def bake_motion(obj):
    """A sequence has no motion: remove a motion bake if there is one."""
    animation.remove_motion(obj)
