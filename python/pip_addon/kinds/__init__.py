"""The kinds of PIP object, each a module with one interface, and the table that maps a kind to it.

Every kind module has:
  sources(settings) -> [source objects]          the objects it is built from, in order
  estimate(settings, depsgraph) -> int          its face count, estimated before building
  estimate_objects(objects, depsgraph) -> int   the same for objects that have no PIP yet
  create(context, objects, **choices) -> (obj, core.family.BuildResult)
  rebuild(obj, depsgraph, window_manager=None) -> BuildResult   in place; the object is unchanged on error
  retime(obj)                                   replace the keyframes by the add-on's ramp (settings' frames,
                                                easing): at creation and on Reset Timing only
  write_ramp(obj, frame_start, frame_end, easing)   that ramp, without what follows it
  timing_curves(obj) -> [F-curves]             the keyed curves that time the morph (t, or u and v)
  after_timing(obj)                             re-bake what follows those curves (motion, baked weights)
  bake_motion(obj)                              key the object's transform from the sources' alignments
and, for a kind whose keys are not 0 → 1 ramps (the sequence's hats), optionally:
  timing(obj) -> (first, last, easing) | None   what its keys are (default: ramps read by animation.ramp_easing)
  set_curve_easing(curve, easing)               give a curve an easing (default: animation.set_easing)
A kind's mesh is always a core.family.CombinationMesh written by objects.apply_mesh. Live update, the
properties' callbacks, the operators and the panel reach a kind only through this table.

Keyframes the user made are theirs (issue #14): a new frame range stretches the keys that are there
(set_range), a new easing changes only a curve that is still the add-on's ramp (set_easing), and only
retime replaces them.
"""
from .. import animation
from . import extended, plain, sequence

#: PIP_PG_settings.kind → the module that builds it.
KINDS = {"PIP": plain, "BEZIER": extended, "PATCH": extended, "SEQUENCE": sequence}

#: The easing timing() reports for curves the user reshaped (more keys, other values or handles).
CUSTOM = "CUSTOM"


def of(obj):
    """The kind module of the PIP object ``obj``."""
    return KINDS[obj.pip.kind]


def sources(settings):
    """The source objects of a PIP object's settings, in order (None for an empty slot)."""
    return KINDS[settings.kind].sources(settings)


def estimate(settings, depsgraph):
    """Estimated face count of what the settings build."""
    return KINDS[settings.kind].estimate(settings, depsgraph)


def rebuild(obj, depsgraph, window_manager=None):
    """Rebuild ``obj`` from its sources in place; returns the core.family.BuildResult."""
    return of(obj).rebuild(obj, depsgraph, window_manager)


def retime(obj):
    """Replace the keyframes of ``obj`` by the add-on's ramp over its settings' frames and easing."""
    of(obj).retime(obj)


def reset_timing(obj, frame_start, frame_end, easing):
    """Replace the timing curves' keys by the add-on's ramp (the one destructive timing change), re-bake."""
    of(obj).write_ramp(obj, frame_start, frame_end, easing)
    of(obj).after_timing(obj)


def timing(obj):
    """(first key frame, last key frame, easing) that the timing curves of ``obj`` really have, read from them:
    easing is an animation.EASING_KEYS choice while every curve is still the add-on's ramp, else CUSTOM.
    None when nothing is keyed."""
    if hasattr(of(obj), "timing"):
        return of(obj).timing(obj) if obj.data.shape_keys else None
    curves = of(obj).timing_curves(obj) if obj.data.shape_keys else []
    span = animation.key_range(curves)
    if span is None:
        return None
    easings = {animation.ramp_easing(curve) for curve in curves}
    easing = easings.pop() if len(easings) == 1 and None not in easings else CUSTOM
    return span[0], span[1], easing


def set_range(obj, frame_start, frame_end):
    """Stretch the timing curves' keys (frames and handles) from their range onto frame_start..frame_end; with
    no keys, write the ramp. The user's interpolation, handles and in-between keys stay."""
    frame_end = max(frame_end, frame_start + 1)  # two ends on one frame would collapse the morph
    now = timing(obj)
    if now is None:
        of(obj).write_ramp(obj, frame_start, frame_end, obj.pip.easing)
    else:
        for curve in of(obj).timing_curves(obj):
            animation.retime_curve(curve, now[:2], (frame_start, frame_end))
    of(obj).after_timing(obj)


def set_easing(obj, easing):
    """Give the add-on's ramp ``easing``; False (nothing changed) when the user reshaped the curves."""
    now = timing(obj)
    if now is not None and now[2] == CUSTOM:
        return False
    if now is None:
        of(obj).write_ramp(obj, obj.pip.frame_start, obj.pip.frame_end, easing)
    else:
        set_curve_easing = getattr(of(obj), "set_curve_easing", animation.set_easing)
        for curve in of(obj).timing_curves(obj):
            set_curve_easing(curve, easing)
    of(obj).after_timing(obj)
    return True
