"""Keyframes the add-on writes: 0 → 1 ramps with an easing, linear curves at every frame, curve groups.

Everything goes through compat's F-curve helpers, so it reads and writes the curves of the slot a datablock
plays on every Blender from 3.4 to 5.x.
"""
import numpy as np

from . import compat

#: Group of the object F-curves a motion bake writes (only these are replaced on a retime), for every kind.
MOTION_GROUP = "PIP Motion"
#: Alignments closer to the identity than this (max matrix entry difference) need no motion: 1e-9 is far
#: below float32 resolution of the coordinates.
IDENTITY_TOLERANCE = 1e-9

#: Keyframe interpolation and easing of each choice of PIP_PG_settings.easing (properties.EASINGS).
EASING_KEYS = {"LINEAR": ('LINEAR', 'AUTO'), "EASE_IN_OUT": ('BEZIER', 'AUTO'),
               "EASE_IN": ('SINE', 'EASE_IN'), "EASE_OUT": ('SINE', 'EASE_OUT')}


def keyframe_ramp(owner, prop_path, animated, curve_path, set_value, frame_start, frame_end, easing="LINEAR"):
    """Replace the keyframes of ``owner``'s ``prop_path`` by 0 at frame_start and 1 at frame_end with ``easing``.

    ``animated`` is the ID whose animation holds the curve (``curve_path`` there: for a shape key's value the
    Key datablock, for an object's custom property the object); set_value(v) writes the property. Returns the
    new F-curve.
    """
    frame_end = max(frame_end, frame_start + 1)  # two keys on one frame would collapse into one
    old = compat.find_fcurve(animated.animation_data, curve_path)
    if old:
        compat.remove_fcurve(animated.animation_data, old)
    for frame, value in ((frame_start, 0.0), (frame_end, 1.0)):
        set_value(value)
        owner.keyframe_insert(prop_path, frame=frame)
    fcurve = compat.find_fcurve(animated.animation_data, curve_path)
    set_easing(fcurve, easing)
    return fcurve


def set_easing(fcurve, easing="LINEAR"):
    """Give the keyframes of ``fcurve`` the interpolation of ``easing`` (EASING_KEYS)."""
    interpolation, ease = EASING_KEYS[easing]
    for point in fcurve.keyframe_points:
        point.interpolation, point.easing = interpolation, ease
        point.handle_left_type = point.handle_right_type = 'AUTO_CLAMPED'  # flat ends: ease in-out
    fcurve.update()


def linear_curve(datablock, path, index, frames, values, group):
    """A new LINEAR fcurve path[index] in the action ``datablock`` plays (in ``group``) through (frames, values)."""
    fcurve = compat.new_fcurve(datablock, path, index=index, group=group)
    fcurve.keyframe_points.add(len(frames))
    fcurve.keyframe_points.foreach_set("co", np.column_stack([frames, values]).astype(np.float32).ravel())
    for point in fcurve.keyframe_points:
        point.interpolation = 'LINEAR'
    fcurve.update()
    return fcurve


def write_transforms(obj, frames, transforms, group):
    """LINEAR location and rotation_quaternion curves of obj (in ``group``) through 4×4 ``transforms`` at
    ``frames``: an exact rotation at every frame, linear between frames."""
    from scipy.spatial.transform import Rotation
    locations = np.array([m[:3, 3] for m in transforms])
    quats = Rotation.from_matrix(np.array([m[:3, :3] for m in transforms])).as_quat()[:, [3, 0, 1, 2]]
    for k in range(1, len(quats)):  # keep neighbouring quaternions in the same hemisphere
        if quats[k] @ quats[k - 1] < 0:
            quats[k] = -quats[k]
    obj.rotation_mode = 'QUATERNION'
    compat.new_action(obj, f"{obj.name}Action")
    for path, values in (("location", locations), ("rotation_quaternion", quats)):
        for index in range(values.shape[1]):
            linear_curve(obj, path, index, frames, values[:, index], group)


def remove_motion(obj):
    """Delete the F-curves of an earlier motion bake and put the object back at the identity."""
    if remove_group(obj.animation_data, MOTION_GROUP):
        obj.location, obj.rotation_quaternion = (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)


def remove_group(animation_data, group):
    """Delete the F-curves of group ``group`` from what ``animation_data`` plays; returns how many."""
    ours = [fc for fc in compat.fcurves_of(animation_data) if fc.group and fc.group.name == group]
    for fcurve in ours:
        compat.remove_fcurve(animation_data, fcurve)
    return len(ours)


def every_frame(keys, first, last):
    """All integer frames from min(keys, first) to max(keys, last): where a bake writes keyframes."""
    return list(range(int(np.floor(min(list(keys) + [first]))), int(np.ceil(max(list(keys) + [last]))) + 1))


#: Frames closer than this are the same frame (keyframe frames are float32; a user drags them to whole frames).
FRAME_TOLERANCE = 1e-4


def key_range(fcurves):
    """(first, last) keyframe frame over ``fcurves`` (None entries skipped), or None when they have no keys."""
    frames = [p.co[0] for fcurve in fcurves if fcurve for p in fcurve.keyframe_points]
    return (min(frames), max(frames)) if frames else None


def ramp_easing(fcurve):
    """The EASING_KEYS choice of a curve that is still a ramp as keyframe_ramp writes it (two keys, 0 then 1,
    one of its interpolations, automatic handles), at whatever frames; None when the user reshaped it."""
    points = list(fcurve.keyframe_points) if fcurve else []
    if len(points) != 2 or (points[0].co[1], points[1].co[1]) != (0.0, 1.0):
        return None
    if any(p.handle_left_type not in ('AUTO', 'AUTO_CLAMPED') or p.handle_right_type not in ('AUTO', 'AUTO_CLAMPED')
           for p in points):
        return None
    first = points[0]  # the interpolation of the last key shapes nothing
    for choice, (interpolation, easing) in EASING_KEYS.items():
        if first.interpolation == interpolation and (interpolation in ('LINEAR', 'BEZIER') or first.easing == easing):
            return choice  # LINEAR and BEZIER ignore the easing field
    return None


def retime_curve(fcurve, old, new):
    """Move every keyframe of ``fcurve`` and its handles by the affine map of frame range ``old`` onto ``new``
    ((first, last) pairs): the user's shape of the curve is kept, only stretched in time."""
    (a0, a1), (b0, b1) = old, new
    scale = (b1 - b0) / (a1 - a0) if a1 - a0 > FRAME_TOLERANCE else 1.0

    move_keys(fcurve, lambda x: b0 + (x - a0) * scale)


def move_keys(fcurve, moved):
    """Move every keyframe of ``fcurve`` and both its handles to frame ``moved(x)``, keeping their values."""
    for point in fcurve.keyframe_points:
        left, right = point.handle_left.copy(), point.handle_right.copy()
        point.co.x = moved(point.co.x)
        point.handle_left = (moved(left.x), left.y)
        point.handle_right = (moved(right.x), right.y)
    fcurve.update()
