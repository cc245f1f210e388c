"""The add-on's Python API, for scripts (``blender -b --python script.py``) and for its own operators.

Every function takes the objects it works on as arguments: nothing depends on the selection, the active
object, a context override or a window. Bad input raises PipError (a ValueError) whose message says what is
wrong and which object; nothing is changed in the file then. The operators are thin wrappers over these
functions (one code path), so a script gets what a click gets::

    import pip_addon.api as pip          # bl_ext.user_default.pip_addon.api when installed as an extension
    obj = pip.create_pip(bpy.data.objects["Cube"], bpy.data.objects["Cone"], frame_start=1, frame_end=121)
    pip.set_frame_range(obj, 1, 61)      # stretches the keys that are there, never replaces them

Keyframes the user made are theirs (issue #14): set_frame_range stretches them, set_easing changes only the
add-on's own ramp (PipError on custom timing), and only reset_timing replaces them.
"""
from collections import namedtuple

import bpy
import numpy as np

from . import kinds, looks, materials, mesh_io, objects, problems, properties
from .core import NativeModuleError
from .core.alignment import METHODS as ALIGNMENTS
from .core import exact_solid
from .core.family import middle, weights
from .core.combine import PATCH_CORNERS
from .core.interpolate import build_arguments, native_problem
from .core.motion import KINDS as MOTIONS
from .guard import quiet
from .kinds import extended, plain, sequence


class PipError(ValueError):
    """What the API refuses, or why a build failed: one message that names the object and what to do."""


#: What timing() returns: the first and last key frame and the easing (a properties.EASINGS id, or "CUSTOM").
Timing = namedtuple("Timing", "frame_start frame_end easing")


def select_problem():
    """Enter Edit Mode on the source the last failed build named, with the vertices, edges or faces it named
    selected (their numbers are the mesh's own); returns a one-line summary. Raises PipError when there is
    no such problem, or the source's modifiers or edits since make its numbers not fit."""
    try:
        return problems.select(bpy.context)
    except ValueError as exc:
        raise PipError(str(exc)) from exc


def is_pip(obj):
    """True for an object made by create_pip, create_bezier_pip or create_patch (or the operators)."""
    return isinstance(obj, bpy.types.Object) and obj.type == 'MESH' and obj.pip.is_pip


def create_pip(a, b, *, method="auto", alignment="NONE", motion="RIGID", frame_start=None, frame_end=None,
               easing="LINEAR", hide_sources=True):
    """A new PIP object that morphs mesh object ``a`` (t = 0) into ``b`` (t = 1); returns it.

    method: "auto", "convex" or "general"; alignment: "NONE", "CENTROIDS", "PRINCIPAL" or "OPTIMISE" (how b is
    placed onto a before the sum); motion: "NONE", "RIGID" or "SCREW" (how the object moves from a's place to
    b's; nothing moves without an alignment); frame_start, frame_end: where t = 0 and 1 (default: the scene's
    range); easing: "LINEAR", "EASE_IN_OUT", "EASE_IN" or "EASE_OUT". The sources are hidden (viewport and
    render) when hide_sources. Raises PipError.
    """
    _check_sources([("A", a), ("B", b)])
    choices = _choices(method, alignment, motion, easing, frame_start, frame_end)
    try:
        obj, _ = plain.create(bpy.context, (a, b), **choices)
    except (ValueError, NativeModuleError) as exc:
        problems.remember(exc, (a, b))
        raise PipError(f"Cannot create a PIP from '{a.name}' (A) to '{b.name}' (B): {exc}") from exc
    problems.forget()
    _hide([a, b], hide_sources)
    return obj


def create_bezier_pip(controls, *, method="auto", alignment="NONE", motion="RIGID", frame_start=None,
                      frame_end=None, easing="LINEAR", hide_sources=True):
    """A new Bézier PIP through the mesh objects ``controls`` (two or more, in order: P0 at t = 0, the last at
    t = 1); its key values are driven by the object's property t, keyframed 0 → 1. Options as create_pip."""
    controls = list(controls)
    if len(controls) < 2:
        raise PipError(f"A Bézier PIP needs at least two control shapes ({len(controls)} given)")
    return _create_extended("BEZIER", controls, hide_sources,
                            _choices(method, alignment, motion, easing, frame_start, frame_end))


def create_patch(corners, *, method="auto", alignment="NONE", motion="RIGID", frame_start=None, frame_end=None,
                 easing="LINEAR", hide_sources=True):
    """A new PIP patch S(u, v) over four mesh objects, ``corners[u][v]`` for u, v in 0, 1 (a 2 × 2 nested list:
    [[S(0,0), S(0,1)], [S(1,0), S(1,1)]]); its key values are driven by the properties u and v, both keyframed
    0 → 1. Options as create_pip."""
    rows = [list(row) for row in corners if _is_sequence(row)] if _is_sequence(corners) else []
    if len(rows) != 2 or len(corners) != 2 or any(len(row) != 2 for row in rows):
        raise PipError("A PIP patch needs its corners as a 2 × 2 list [[S(0,0), S(0,1)], [S(1,0), S(1,1)]]")
    shapes = [rows[u][v] for u, v in PATCH_CORNERS]
    return _create_extended("PATCH", shapes, hide_sources,
                            _choices(method, alignment, motion, easing, frame_start, frame_end))


def create_sequence(objects, *, frames=None, easing="LINEAR", hide_sources=True):
    """A new PIP Sequence through the mesh objects ``objects`` (two or more, in order): the shape is
    objects[i] at frames[i] (whole frames, increasing; default: spread evenly over the scene's range) and
    exactly PIP(objects[i], objects[i+1]) in between. One shape key per object after the first, its value
    keyframed (no drivers). easing as for create_pip (linear, or sine easings: every segment keeps the two
    weights summing to 1). The shapes must be convex for now; a non-convex one raises PipError naming it."""
    shapes = list(objects)
    if len(shapes) < 2:
        raise PipError(f"A PIP Sequence needs at least two shapes ({len(shapes)} given)")
    _check_choice("easing", easing, properties.EASINGS)
    if frames is not None:
        frames = list(frames)
        if len(frames) != len(shapes) or not all(isinstance(f, int) and not isinstance(f, bool) for f in frames):
            raise PipError(f"frames must be one whole frame per shape ({len(shapes)}), got {frames!r}")
        if any(b <= a for a, b in zip(frames, frames[1:])):
            raise PipError(f"frames must increase, one shape after another (got {frames})")
    _check_sources([(f"P{i}", shape) for i, shape in enumerate(shapes)])
    try:
        obj, _ = sequence.create(bpy.context, shapes, frames, easing)
    except (ValueError, NativeModuleError) as exc:
        problems.remember(exc, shapes)
        names = ", ".join(f"'{shape.name}'" for shape in shapes)
        raise PipError(f"Cannot create a PIP Sequence of {names}: {exc}") from exc
    problems.forget()
    _hide(shapes, hide_sources)
    return obj


def sequence_frames(obj):
    """The frame each shape of the PIP Sequence ``obj`` is reached at, read from its keys ([f0, …, fn])."""
    _check_pip(obj, kind="SEQUENCE")
    frames = sequence.reached_frames(obj)
    if frames is None:
        raise PipError(f"'{obj.name}' has a shape key without keyframes: reset_timing writes them")
    return [round(frame) for frame in frames]


def set_sequence_frame(obj, index, frame):
    """Reach shape ``index`` of the PIP Sequence ``obj`` at ``frame`` by moving its keys (and stretching the
    keys of its two segments, the user's included); PipError outside its neighbours' frames."""
    _check_pip(obj, kind="SEQUENCE")
    if not isinstance(frame, int) or isinstance(frame, bool):
        raise PipError(f"frame must be a whole frame (got {frame!r})")
    try:
        sequence.move_shape(obj, index, frame)
    except ValueError as exc:
        raise PipError(f"Cannot move shape P{index} of '{obj.name}': {exc}") from exc
    return obj


def rebuild(obj):
    """Rebuild the PIP ``obj`` from its sources in place (keyframes, materials, modifiers, name and place stay);
    returns obj. Raises PipError, and obj is unchanged then (its panel status says why)."""
    _check_pip(obj)
    problem = pip_problem(obj)
    if problem:
        raise PipError(problem)
    try:
        kinds.rebuild(obj, bpy.context.evaluated_depsgraph_get())
    except (ValueError, NativeModuleError) as exc:
        problems.remember(exc, kinds.sources(obj.pip))
        with quiet():
            obj.pip.status = f"Rebuild failed: {exc}"
        raise PipError(f"Cannot rebuild '{obj.name}': {exc}") from exc
    problems.forget()
    return obj


def set_controls(obj, shapes):
    """Give the Bézier PIP or patch ``obj`` new control shapes (a list in order, or a patch's 2 × 2 corners as
    for create_patch) and rebuild it; materials of new shapes are found among its slots or appended. What the
    panel's control list and patch grid do. Returns obj; raises PipError and leaves obj unchanged."""
    _check_pip(obj)
    kind = obj.pip.kind
    if kind == "PIP":
        raise PipError(f"'{obj.name}' is a plain PIP: set obj.pip.source_a and source_b, then rebuild")
    if kind == "PATCH":
        rows = [list(row) for row in shapes if _is_sequence(row)] if _is_sequence(shapes) else []
        if len(rows) != 2 or len(shapes) != 2 or any(len(row) != 2 for row in rows):
            raise PipError("A PIP patch needs its corners as a 2 × 2 list [[S(0,0), S(0,1)], [S(1,0), S(1,1)]]")
        shapes = [rows[u][v] for u, v in PATCH_CORNERS]
    shapes = list(shapes)
    if kind in ("BEZIER", "SEQUENCE") and len(shapes) < 2:
        raise PipError(f"A {'Bézier PIP' if kind == 'BEZIER' else 'PIP Sequence'} needs at least two control "
                       f"shapes ({len(shapes)} given)")
    _check_sources([(extended.role(kind, i), shape) for i, shape in enumerate(shapes)])
    if obj in shapes:
        raise PipError(f"'{obj.name}' cannot be a control of itself")
    old = [(control.shape, control.material_offset) for control in obj.pip.controls]
    _write_controls(obj, [(shape, 0) for shape in shapes], adopt=True)
    try:
        return rebuild(obj)
    except PipError:
        _write_controls(obj, old, adopt=False)
        raise


def _write_controls(obj, entries, adopt):
    """Replace obj's control list by (shape, first material slot) entries, quietly; adopt finds the slots."""
    with quiet():
        obj.pip.controls.clear()
        for shape, offset in entries:
            control = obj.pip.controls.add()
            control.shape, control.material_offset = shape, offset
            if adopt:
                materials.adopt(obj, control)
        obj.pip.control_index = 0


def auto_pairs(obj):
    """Pair the loose parts of a PIP's sources automatically again (dropping custom pairs) and rebuild."""
    _check_pip(obj, kind="PIP")
    with quiet():
        obj.pip.custom_pairs = False
    return rebuild(obj)


def bake(obj):
    """Turn the driven key values of a Bézier PIP or patch into keyframes at every frame (for glTF export)."""
    _check_extended(obj, baked=False)
    extended.bake_weights(obj)
    return obj


def unbake(obj):
    """Remove the baked key-value keyframes of a Bézier PIP or patch and drive the values again."""
    _check_extended(obj, baked=True)
    extended.unbake_weights(obj)
    return obj


def timing(obj):
    """Timing(frame_start, frame_end, easing) the PIP's keys really have, read from its F-curves (t, or u
    and v): easing is "CUSTOM" once they were reshaped (more keys, other values or handles). None if unkeyed."""
    _check_pip(obj)
    now = kinds.timing(obj)
    return Timing(*now) if now else None


def set_frame_range(obj, frame_start, frame_end):
    """Move the PIP's morph to frame_start..frame_end by stretching the keys it has (frames and handles):
    interpolation, handles and in-between keys the user made stay."""
    _check_pip(obj)
    _check_frames(frame_start, frame_end)
    kinds.set_range(obj, frame_start, frame_end)
    with quiet():
        obj.pip.frame_start, obj.pip.frame_end = frame_start, frame_end
    return obj


def set_easing(obj, easing):
    """Give the PIP's own 0 → 1 ramp ``easing``; raises PipError when the user reshaped the keys (custom
    timing), which reset_timing replaces."""
    _check_pip(obj)
    _check_choice("easing", easing, properties.EASINGS)
    if not kinds.set_easing(obj, easing):
        raise PipError(f"'{obj.name}' has custom timing (keys edited in the Graph Editor): set_easing changes only "
                       f"the add-on's ramp; reset_timing replaces the keys")
    return obj


def reset_timing(obj, frame_start=None, frame_end=None, easing=None):
    """Replace the PIP's timing keys by the add-on's ramp 0 → 1 (destructive: the user's keys go); arguments
    left None keep the present range and easing (LINEAR for custom timing)."""
    _check_pip(obj)
    now = timing(obj)
    start = now.frame_start if frame_start is None and now else frame_start
    end = now.frame_end if frame_end is None and now else frame_end
    start, end = (obj.pip.frame_start if start is None else start), (obj.pip.frame_end if end is None else end)
    _check_frames(round(start), round(end))
    easing = easing or (now.easing if now and now.easing != kinds.CUSTOM else "LINEAR")
    _check_choice("easing", easing, properties.EASINGS)
    with quiet():
        obj.pip.frame_start, obj.pip.frame_end, obj.pip.easing = round(start), round(end), easing
    kinds.reset_timing(obj, round(start), round(end), easing)
    return obj


def apply_at_frame(obj, frame, name=None, window_manager=None):
    """A new plain mesh object: the PIP ``obj`` as it is at ``frame`` (its shape and place), without shape keys
    or animation. The scene returns to its current frame; the PIP, its mesh and its keys are not changed.

    A plain PIP gives the exact solid at the frame's t, a closed manifold mesh (for Solidify, Booleans, glass,
    3D printing) with the PIP's materials, normals, UVs, attributes and edge flags, and its modifiers copied
    (not applied). A convex PIP's is its faces with those of no area at that frame dropped (milliseconds); a
    non-convex one's is cut from its faces by pipcore.general_family_boundary (tens of milliseconds for a few
    hundred PIP faces, seconds for thousands: README), and a non-convex Bézier PIP's, patch's or sequence's
    folded from pair sums by core.exact_solid.combination_solid (one such cut per shape of non-zero weight after
    the first); both take the progress and cancel of an enclosing core.interpolate.monitored block
    (pipcore.Cancelled, nothing made) and run through objects.with_progress (``window_manager``'s progress bar;
    a worker thread under the operator). Raises PipError when ``obj`` is not a PIP, its mesh no longer holds its
    family (rebuild it) or its solid cannot be made (the message names the PIP and the frame); nothing is made
    then."""
    _check_pip(obj)
    scene = bpy.context.scene
    current = scene.frame_current, scene.frame_subframe
    scene.frame_set(int(frame), subframe=float(frame) - int(frame))
    try:
        evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
        matrix = evaluated.matrix_world.copy()
        name = name or f"{obj.name}_frame_{frame:g}"
        mesh = exact_solid_maker(obj)(mesh_io.key_weights(obj.data), name, frame, window_manager)
    finally:
        scene.frame_set(current[0], subframe=current[1])
    copy = bpy.data.objects.new(name, mesh)
    copy.matrix_world = matrix
    for collection in obj.users_collection:
        collection.objects.link(copy)
    _copy_modifiers(obj, copy)
    return copy


def apply_keeps_inner_faces(obj):
    """Whether apply_at_frame copies ``obj`` with its inner faces rather than making the exact solid: never
    since every kind has its exact solid (#12); kept so that scripts that ask still run."""
    return False


def exact_solid_is_convex(obj):
    """Whether the exact solid of ``obj`` is the convex one, made in milliseconds at any frame; a non-convex PIP's
    is cut by the kernel, seconds per frame on large pairs (both by exact_solid_maker)."""
    return bool(obj.pip.stat_exact)


def _family_of(obj):
    """(family arrays, flat loops, own looks at the family's middle, material index of each face) of the PIP
    ``obj``'s mesh: what its exact solid is made of. Raises PipError when the mesh no longer holds the family."""
    pip_mesh = obj.data
    arrays = mesh_io.read_family(pip_mesh)
    if arrays is None:
        raise PipError(f"'{obj.name}' has no family data in its mesh (made by an older version): rebuild it")
    # Corner normals are read with the vertices at the family's middle, where no face has collapsed.
    kind = obj.pip.kind
    at_middle = np.tensordot(weights(kind, len(arrays.controls), middle(kind)), arrays.controls, axes=1)
    groups = obj.vertex_groups  # its weights follow the solid (looks.of_boundary, of_pieces)
    names = ([group.name for group in groups], groups.active.name if groups.active else "")
    own = mesh_io.read_at_positions(pip_mesh, at_middle, lambda mesh: looks.read_own(mesh, names))
    return arrays, mesh_io.flat_loops(pip_mesh), own, mesh_io.material_indices(pip_mesh)


def exact_solid_maker(obj):
    """make(weights, name, frame=None, window_manager=None): a new mesh, the exact solid of the PIP ``obj`` (any
    kind) at ``weights`` (k,) of its controls, with the looks of the PIP's own faces. A convex PIP's takes
    milliseconds (_convex_maker); a non-convex one's is cut by the kernel (seconds, _general_maker: a plain PIP
    at t = weights[1], the other kinds folded from pair sums) and its failure (PipError) names the kind,
    ``frame`` and the parameters. What does not depend on the weights (the family, the looks at the family's
    middle) is read here once, so a render reads it once for all its frames. Raises PipError when the mesh no
    longer holds the family."""
    family = _family_of(obj)
    return (_convex_maker if exact_solid_is_convex(obj) else _general_maker)(obj, family)


#: What the reports call each kind of PIP.
KIND_LABELS = {"PIP": "PIP", "BEZIER": "Bézier PIP", "PATCH": "PIP patch", "SEQUENCE": "PIP Sequence"}


def _convex_maker(obj, family):
    """exact_solid_maker of the convex PIP ``obj`` whose _family_of is ``family``: its faces at the weights, those
    of no area dropped (core.exact_solid.exact_solid), looks.of_boundary."""
    pip_mesh, object_name = obj.data, obj.name
    arrays, loops, own, materials_of_faces = family

    def make(at_weights, name, frame=None, window_manager=None):
        try:
            boundary = exact_solid.exact_solid(arrays, at_weights)
        except ValueError as exc:
            raise PipError(f"Cannot make the exact solid of '{object_name}' ({exc}): rebuild it") from exc
        mesh = mesh_io.new_mesh(name, boundary.vertices, boundary.face_sizes, boundary.face_indices,
                                pip_mesh.materials, materials_of_faces[boundary.face_origins])
        solid_looks = looks.of_boundary(own, boundary, loops[boundary.corner_origins],
                                        loops[exact_solid.edge_corners(boundary, arrays.face_sizes)])
        mesh_io.write_looks(mesh, solid_looks, boundary.vertices)
        mesh_io.write_mesh_vertex_groups(mesh, solid_looks.groups, solid_looks.active_group)
        return mesh
    return make


def _general_maker(obj, family):
    """exact_solid_maker of the non-convex PIP ``obj`` whose _family_of is ``family``: core.exact_solid.
    general_solid at t = weights[1] for a plain PIP, combination_solid at the weights for the other kinds (through
    objects.with_progress, so on a worker thread under the operator, ``window_manager``'s progress bar
    otherwise), with the looks of the PIP's faces (looks.of_pieces: a cut point's UVs and normals interpolated in
    its PIP face); faces with straight corners in convex pieces (exact_solid.in_convex_pieces)."""
    pip_mesh, object_name, kind = obj.data, obj.name, obj.pip.kind
    arrays, loops, own, materials_of_faces = family

    def make(at_weights, name, frame=None, window_manager=None):
        if kind == "PIP":
            at = float(np.clip(at_weights[1], 0.0, 1.0))
            solve = lambda step: exact_solid.general_solid(arrays, at, build_arguments())  # noqa: E731
        else:
            at = np.clip(np.asarray(at_weights, dtype=np.float64), 0.0, None)
            at = at / at.sum()  # key values summing past 1 leave the Basis at 0 and the rest over 1
            solve = lambda step: exact_solid.combination_solid(arrays, at, build_arguments(), step)  # noqa: E731
        try:
            solid = objects.with_progress(window_manager, solve)
        except ValueError as exc:
            where = f" at frame {frame:g}" if frame is not None else ""
            raise PipError(f"Cannot make the exact solid of '{object_name}'{where} ({KIND_LABELS[kind]}, "
                           f"{parameters_text(kind, at_weights)}): {exc} (another frame, or a rebuild after a "
                           f"small change of a source, may work)") from exc
        solid = exact_solid.in_convex_pieces(solid)
        mesh = mesh_io.new_mesh(name, solid.vertices, solid.face_sizes, solid.face_indices, pip_mesh.materials,
                                materials_of_faces[solid.face_origins])
        corners, corner_weights = exact_solid.corner_weights(solid, arrays, at)
        on_edges = exact_solid.edges_on_family_edges(solid, arrays, at)
        edge_loops = np.where(on_edges >= 0, loops[np.maximum(on_edges, 0)], -1)
        solid_looks = looks.of_pieces(own, solid, loops[corners], corner_weights, edge_loops)
        mesh_io.write_looks(mesh, solid_looks, solid.vertices)
        mesh_io.write_mesh_vertex_groups(mesh, solid_looks.groups, solid_looks.active_group)
        return mesh
    return make


def parameters_text(kind, at_weights):
    """The parameters of a ``kind`` family at the control weights ``at_weights``, as a report says them ("t = 0.4",
    "u = 0.25, v = 0.5", "s = 1.5"): every kind's weights reproduce its parameters linearly (Bernstein weights
    average i/n to t, the patch's bilinear ones sum to u and v, the hat weights average i to s)."""
    w = np.asarray(at_weights, dtype=np.float64)
    index = np.arange(len(w))
    if kind == "PATCH":
        values = {"u": w[2] + w[3], "v": w[1] + w[3]}
    elif kind == "SEQUENCE":
        values = {"s": float(index @ w)}
    else:
        values = {"t": float(index @ w) / max(len(w) - 1, 1)}
    return ", ".join(f"{name} = {value:.4g}" for name, value in values.items())


def _copy_modifiers(source, target):
    """Copy source's modifier stack onto target, every writable setting (not applied: the user keeps them)."""
    for modifier in source.modifiers:
        copy = target.modifiers.new(modifier.name, modifier.type)
        for prop in modifier.bl_rna.properties:
            if prop.is_readonly or prop.identifier in {"name", "type", "rna_type"}:
                continue
            try:
                setattr(copy, prop.identifier, getattr(modifier, prop.identifier))
            except (AttributeError, TypeError, ValueError):
                pass  # settings that depend on context (e.g. a bound mesh) stay at their defaults


def pip_problem(obj):
    """Why the PIP ``obj`` cannot be rebuilt from its settings (one sentence naming it), or None."""
    native_error = native_problem()
    if native_error:
        return native_error
    if obj.pip.kind != "PIP":
        return controls_problem(obj)
    for label, source in (("A", obj.pip.source_a), ("B", obj.pip.source_b)):
        if source is None:
            return f"PIP '{obj.name}' has no source {label}: choose one in the PIP panel"
        problem = objects.source_problem(obj, f"source {label}", source)
        if problem:
            return f"PIP '{obj.name}': {problem}"
    return None


def controls_problem(obj):
    """Why the extended PIP ``obj`` cannot be built from its control list (one sentence), or None."""
    settings = obj.pip
    count = len(settings.controls)
    if settings.kind in ("BEZIER", "SEQUENCE") and count < 2:
        label = "Bézier PIP" if settings.kind == "BEZIER" else "PIP Sequence"
        return f"{label} '{obj.name}' needs at least two control shapes ({count} in its list)"
    if settings.kind == "PATCH" and count != 4:
        return f"PIP patch '{obj.name}' needs four shapes ({count} in its list)"
    for i, control in enumerate(settings.controls):
        if control.shape is None:
            return f"Control {extended.role(settings.kind, i)} of '{obj.name}' is empty: choose a shape"
        problem = objects.source_problem(obj, f"control {extended.role(settings.kind, i)}", control.shape)
        if problem:
            return f"'{obj.name}': {problem}"
    return None


def extended_problem(obj, baked=None):
    """Why Bake / Unbake cannot run on ``obj`` (one sentence), or None; baked True / False requires the weights
    to be baked / driven, None either."""
    if not is_pip(obj) or obj.pip.kind == "PIP":
        return f"'{getattr(obj, 'name', obj)}' is not a Bézier PIP or PIP patch"
    if obj.pip.kind == "SEQUENCE":
        return f"'{obj.name}' is a PIP Sequence: its key values are keyframes already, nothing to bake"
    if obj.data.shape_keys is None:
        return f"'{obj.name}' has no shape keys: rebuild it"
    if baked is True and not obj.pip.baked:
        return f"The weights of '{obj.name}' are driven, not baked"
    if baked is False and obj.pip.baked:
        return f"The weights of '{obj.name}' are already baked (Unbake restores the drivers)"
    return None


def _create_extended(kind, shapes, hide_sources, choices):
    """create_bezier_pip / create_patch once their arguments are checked: the build, PipError on failure."""
    _check_sources([(extended.role(kind, i), shape) for i, shape in enumerate(shapes)])
    try:
        obj, _ = extended.create(bpy.context, shapes, kind=kind, **choices)
    except (ValueError, NativeModuleError) as exc:
        problems.remember(exc, shapes)
        label = "Bézier PIP" if kind == "BEZIER" else "PIP patch"
        names = ", ".join(f"'{shape.name}'" for shape in shapes)
        raise PipError(f"Cannot create a {label} of {names}: {exc}") from exc
    problems.forget()
    _hide(shapes, hide_sources)
    return obj


def _choices(method, alignment, motion, easing, frame_start, frame_end):
    """The checked build choices as PIP_PG_settings fields (frames only when given)."""
    _check_choice("method", method, properties.METHODS)
    _check_choice("alignment", alignment, ALIGNMENTS)
    _check_choice("motion", motion, MOTIONS)
    _check_choice("easing", easing, properties.EASINGS)
    choices = {"method": method, "alignment": alignment, "motion": motion, "easing": easing}
    if frame_start is not None or frame_end is not None:
        scene = bpy.context.scene
        choices["frame_start"] = scene.frame_start if frame_start is None else frame_start
        choices["frame_end"] = scene.frame_end if frame_end is None else frame_end
        _check_frames(choices["frame_start"], choices["frame_end"])
    return choices


def _check_choice(name, value, items):
    """PipError unless ``value`` is one of the enum ``items``' identifiers."""
    names = [item[0] for item in items]
    if value not in names:
        raise PipError(f"{name} must be one of {', '.join(map(repr, names))} (got {value!r})")


def _check_frames(frame_start, frame_end):
    """PipError unless both are whole frames and frame_end comes after frame_start."""
    if not all(isinstance(f, int) and not isinstance(f, bool) for f in (frame_start, frame_end)):
        raise PipError(f"frame_start and frame_end must be whole frames (got {frame_start!r}, {frame_end!r})")
    if frame_end <= frame_start:
        raise PipError(f"frame_end ({frame_end}) must come after frame_start ({frame_start})")


def _check_sources(labelled):
    """PipError for the first (label, object) that is no mesh object in a scene, or for one used twice."""
    native_error = native_problem()
    if native_error:
        raise PipError(native_error)
    for label, obj in labelled:
        if not isinstance(obj, bpy.types.Object):
            raise PipError(f"{label} must be a bpy.types.Object (got {type(obj).__name__})")
        if obj.type != 'MESH':
            raise PipError(f"{label} ('{obj.name}') is a {obj.type.lower()}, not a mesh")
        if not obj.users_scene:
            raise PipError(f"{label} ('{obj.name}') is in no scene (was it deleted?)")
    names = [obj.name for _, obj in labelled]
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise PipError(f"'{twice[0]}' is given twice: every shape must be a different object")


def _check_pip(obj, kind=None):
    """PipError unless ``obj`` is a PIP object (of ``kind`` when given)."""
    if not is_pip(obj):
        raise PipError(f"'{getattr(obj, 'name', obj)}' is not a PIP (make one with create_pip)")
    if kind and obj.pip.kind != kind:
        wanted = {"PIP": "a plain one", "SEQUENCE": "a PIP Sequence"}.get(kind, kind.lower())
        raise PipError(f"'{obj.name}' is a {obj.pip.kind.lower()} PIP, not {wanted}")


def _check_extended(obj, baked):
    """PipError with extended_problem's sentence."""
    problem = extended_problem(obj, baked)
    if problem:
        raise PipError(problem)


def _hide(sources, hide):
    """Hide the sources in the viewport (where the view layer has them) and in renders, in the scene's
    "PIP Sources" collection (show_sources puts them back)."""
    if hide:
        objects.hide_sources(bpy.context.scene, bpy.context.view_layer, sources)


def show_sources(obj):
    """Put the sources of the PIP ``obj`` back where they were before it hid them: their own collections (the
    scene's when those are gone), visible and rendered; the "PIP Sources" collection goes once it is empty.
    Returns the sources."""
    _check_pip(obj)
    shown = [source for source in kinds.sources(obj.pip) if source is not None]
    objects.show_sources(bpy.context.scene, bpy.context.view_layer, shown)
    return shown


def _is_sequence(value):
    """True for a list or tuple (not a string or an object)."""
    return isinstance(value, (list, tuple))


__all__ = ["PipError", "Timing", "apply_at_frame", "auto_pairs", "bake", "create_bezier_pip", "create_patch",
           "create_pip", "create_sequence", "is_pip", "rebuild", "reset_timing", "sequence_frames", "set_controls",
           "set_easing", "set_frame_range", "set_sequence_frame", "show_sources", "timing", "unbake"]
