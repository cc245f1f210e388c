"""Bézier PIPs of any degree and bilinear patches from their control meshes (no bpy).

The result is a family.CombinationMesh, the same type a plain PIP is (core.pipeline), so the add-on has one
path from arrays to a Blender mesh. Non-convex shapes take the general method (pipcore.combine method
"general"): the direct form Σ wᵢ·Pᵢ, e.g. (1-t)²A ⊕ 2t(1-t)B ⊕ t²C for degree 2, as locally supporting faces
whose extra faces lie inside the solid.
"""
import time

import numpy as np

from . import alignment, pipeline, solids
from .family import (EXTENDED_KINDS, KINDS, PATCH_CONTROLS, PATCH_CORNERS, BuildResult, CombinationMesh,  # noqa: F401
                     WeightTerm, material_shapes, middle, parameters_of, weight_terms, weights)
from .interpolate import (MeshArrays, build_arguments, build_polyhedron, invalid_operand, native, no_faces,
                          source_polygons, steps)


def build(kind, meshes, labels=None, progress=None, method="auto", alignment_method="NONE"):
    """BuildResult of the extended PIP ``kind`` ("BEZIER", "PATCH" or "SEQUENCE") of ``meshes`` (MeshArrays).

    The same preprocessing of the operand list as a plain PIP (core.pipeline): every control i >= 1 is aligned
    onto control 0 by ``alignment_method`` (alignment.METHODS; the objective is the volume of PIP(P₀, Pᵢ) at
    t = ½), and the loose parts of every control are paired with control 0's (pipeline.auto_pairs); a part
    tuple that lacks a control's part has that control's weight at a point (the present parts' mean
    centroid), so a part grows from or shrinks to a point there. labels name the shapes in messages (default
    "shape 1", ...). method: "auto", "convex" or "general", as for a plain PIP. Raises ValueError
    (pipcore.GeometryError) for a shape with no faces, an invalid part, or a non-convex part with method
    "convex"; nothing is partial. A sequence is built for its hat weights only (pipcore.sequence: for non-convex
    shapes the neighbouring pairs' supersets, not their product).
    result.alignments holds each control's M (Pᵢ' = M·Pᵢ). As for a plain PIP, the result is the same for the
    polygons of each mesh in any order (solids.in_canonical_order).
    """
    started = time.perf_counter()
    report = steps(progress)  # checks for a cancellation, too
    meshes = [solids.in_canonical_order(mesh) for mesh in meshes]
    labels = labels or [f"shape {i + 1}" for i in range(len(meshes))]
    _check_count(kind, len(meshes))
    matrices, notes = _alignments(meshes, labels, method, alignment_method)
    report(0.3)
    controls = [_Control(mesh, label, method, matrix, i, kind)
                for i, (mesh, label, matrix) in enumerate(zip(meshes, labels, matrices))]
    tuples = part_tuples([c.arrays for c in controls])
    pieces = []
    for n, parts in enumerate(tuples):
        pieces.append(_piece(kind, controls, parts, method))
        report(0.3 + 0.6 * (n + 1) / len(tuples))
    mesh = _concatenate(kind, pieces)
    mid = MeshArrays(vertices=mesh.positions(middle(kind)), face_sizes=mesh.face_sizes,
                     face_indices=mesh.face_indices)
    return BuildResult(mesh=mesh, mid_volume=solids.volume(mid), build_ms=1000.0 * (time.perf_counter() - started),
                       note="; ".join(notes), parts=tuple(len(c.parts) for c in controls), pairs=tuples,
                       alignment=np.stack(matrices), pivot=solids.moments(meshes[0])[1],
                       face_pairs=np.repeat(np.arange(len(pieces)), [len(p.face_sizes) for p in pieces]))


def _alignments(meshes, labels, method, alignment_method):
    """(4×4 M of every control, notes): the identity for control 0, each other one aligned onto it."""
    matrices, notes = [np.eye(4)], []
    for mesh, label in zip(meshes[1:], labels[1:]):
        if alignment_method == "NONE":
            matrices.append(np.eye(4))
            continue
        ops = pipeline.Operands(meshes[0], mesh)
        superposed = ops.moved_b(pipeline.centroid_shift(ops))
        auto = pipeline.auto_pairs([p for p, _ in ops.parts_a], [p for p, _ in superposed])
        matrix, note = alignment.align(alignment_method, meshes[0], mesh,
                                       lambda rotation: pipeline.trial_volume(ops, auto, rotation, method),
                                       convex=all(p.is_convex for p in ops.poly_a))
        matrices.append(matrix)
        if note:
            notes.append(f"{label}: {note}")
    return matrices, notes


class _Control:
    """One control shape moved by its alignment: its loose parts (planar), their polyhedra, input polygon ids."""

    def __init__(self, mesh, label, method, matrix, index, kind="BEZIER"):
        parts = pipeline.planar_parts(solids.transformed(mesh, matrix) if not np.array_equal(matrix, np.eye(4))
                                       else mesh, label, index)
        if not parts:
            raise no_faces(label)
        self.label, self.parts = label, parts
        self.arrays = [part for part, _ in parts]
        self.polys = [_operand(part, label if len(parts) == 1 else f"{label} (part {i + 1} of {len(parts)})",
                               method, index, kind) for i, part in enumerate(parts)]


def part_tuples(controls):
    """Which loose part of every control goes with which: one tuple per piece, -1 where a control has none.

    controls: for each control, its parts (MeshArrays). Each control's parts are paired with control 0's by
    pipeline.auto_pairs with the controls superposed at their solid centroids (as for a plain PIP); a part of
    control i left over starts a tuple of its own.
    """
    first = controls[0]
    tuples = [[a] + [-1] * (len(controls) - 1) for a in range(len(first))]
    centre = solids.moments(_joined(first))[1]
    for i, parts in enumerate(controls[1:], start=1):
        shift = centre - solids.moments(_joined(parts))[1]
        moved = [solids.transformed(p, alignment.rigid(np.eye(3), np.zeros(3), shift)) for p in parts]
        for a, j in pipeline.auto_pairs(first, moved):
            if a >= 0 and j >= 0:
                tuples[a][i] = j
            elif j >= 0:
                tuples.append([-1] * i + [j] + [-1] * (len(controls) - 1 - i))
    return [tuple(t) for t in tuples]


def _joined(parts):
    """One MeshArrays of several parts (for the centroid of a whole control)."""
    offsets = np.cumsum([0] + [len(p.vertices) for p in parts[:-1]])
    return MeshArrays(vertices=np.vstack([p.vertices for p in parts]),
                      face_sizes=np.concatenate([p.face_sizes for p in parts]).astype(np.int32),
                      face_indices=np.concatenate([p.face_indices + o
                                                   for p, o in zip(parts, offsets)]).astype(np.int32))


def _piece(kind, controls, parts, method):
    """The CombinationMesh of one part tuple: the combination of its present parts, the absent controls at a
    point (their controls constant), so that Σ wᵢ·controls[i] is the family for every weight."""
    present = [i for i, j in enumerate(parts) if j >= 0]
    k = len(controls)
    point = np.mean([solids.moments(controls[i].arrays[parts[i]])[1] for i in present], axis=0)
    if len(present) == 1:
        i = present[0]
        part, ids = controls[i].parts[parts[i]]
        f = len(part.face_sizes)
        dims, features, polygons = np.zeros((f, k), np.int32), np.zeros((f, k), np.int32), np.full((f, k), -1, np.int32)
        dims[:, i], features[:, i], polygons[:, i] = 2, np.arange(f), np.asarray(ids, dtype=np.int32)
        stacked = np.broadcast_to(point, (k,) + part.vertices.shape).copy()
        stacked[i] = part.vertices
        return CombinationMesh(kind=kind, controls=stacked, face_sizes=part.face_sizes, face_indices=part.face_indices,
                               face_dims=dims, face_features=features, face_polygons=polygons,
                               face_shape=material_shapes(dims), exact=True, method="point")
    operands = [(controls[i].polys[parts[i]], np.asarray(controls[i].parts[parts[i]][1])) for i in present]
    build = native().sequence if kind == "SEQUENCE" else native().combine  # hat weights: neighbours only
    combo = build([poly for poly, _ in operands], method, **build_arguments())
    inner = _mesh_of(kind, combo, operands)
    m, f = inner.controls.shape[1], len(inner.face_sizes)
    stacked = np.broadcast_to(point, (k, m, 3)).copy()
    dims, features, polygons = np.zeros((f, k), np.int32), np.zeros((f, k), np.int32), np.full((f, k), -1, np.int32)
    for column, i in enumerate(present):
        stacked[i] = inner.controls[column]
        dims[:, i], features[:, i] = inner.face_dims[:, column], inner.face_features[:, column]
        polygons[:, i] = inner.face_polygons[:, column]
    return CombinationMesh(kind=kind, controls=stacked, face_sizes=inner.face_sizes, face_indices=inner.face_indices,
                           face_dims=dims, face_features=features, face_polygons=polygons,
                           face_shape=material_shapes(dims), exact=inner.exact, method=inner.method)


def _concatenate(kind, pieces):
    """One CombinationMesh of all pieces: controls stacked along the vertices, faces offset, per-face rows joined."""
    if len(pieces) == 1:
        return pieces[0]
    offsets = np.cumsum([0] + [p.controls.shape[1] for p in pieces[:-1]])
    methods = sorted({p.method for p in pieces if p.method != "point"}) or ["point"]
    return CombinationMesh(
        kind=kind, controls=np.concatenate([p.controls for p in pieces], axis=1),
        face_sizes=np.concatenate([p.face_sizes for p in pieces]).astype(np.int32),
        face_indices=np.concatenate([p.face_indices + o for p, o in zip(pieces, offsets)]).astype(np.int32),
        face_dims=np.vstack([p.face_dims for p in pieces]), face_features=np.vstack([p.face_features for p in pieces]),
        face_polygons=np.vstack([p.face_polygons for p in pieces]),
        face_shape=np.concatenate([p.face_shape for p in pieces]).astype(np.int32),
        exact=all(p.exact for p in pieces), method="+".join(methods))


def _check_count(kind, count):
    """Raise ValueError unless ``count`` shapes make an extended PIP of ``kind``."""
    if kind not in EXTENDED_KINDS:
        raise ValueError(f"unknown extended PIP kind {kind!r} (expected one of {', '.join(EXTENDED_KINDS)})")
    if kind == "BEZIER" and count < 2:
        raise ValueError(f"a Bézier PIP needs at least two control shapes ({count} given)")
    if kind == "SEQUENCE" and count < 2:
        raise ValueError(f"a PIP Sequence needs at least two shapes ({count} given)")
    if kind == "PATCH" and count != PATCH_CONTROLS:
        raise ValueError(f"a PIP patch needs exactly four shapes ({count} given)")


def _operand(part, label, method, index, kind="BEZIER"):
    """pipcore.Polyhedron of one planar loose part (MeshArrays, polygon ids) of control ``index``; errors name
    the shape (and the part) and use the source mesh's vertex and face numbers."""
    arrays, ids = part
    try:
        poly = build_polyhedron(arrays, slot=(kind, index, label))
    except ValueError as exc:
        raise invalid_operand(label, exc, arrays, ids, operand=index) from exc
    if method == "convex" and not poly.is_convex:
        raise ValueError(f"{label} is not convex: the Convex method needs convex shapes; choose Automatic or "
                         f"General for non-convex ones")
    return poly


def _mesh_of(kind, combo, operands):
    """CombinationMesh of a pipcore.Combination, with the input polygon behind every face's features."""
    dims = np.asarray(combo.face_dims, dtype=np.int32).reshape(-1, combo.k)
    features = np.asarray(combo.face_features, dtype=np.int32).reshape(-1, combo.k)
    polygons = np.empty_like(dims)
    for i, (poly, ids) in enumerate(operands):
        local = source_polygons(poly, dims[:, i], features[:, i])
        polygons[:, i] = np.where(local >= 0, ids[np.maximum(local, 0)], -1)
    return CombinationMesh(kind=kind, controls=np.asarray(combo.controls, dtype=np.float64),
                           face_sizes=np.asarray(combo.face_sizes, dtype=np.int32),
                           face_indices=np.asarray(combo.face_indices, dtype=np.int32),
                           face_dims=dims, face_features=features, face_polygons=polygons,
                           face_shape=material_shapes(dims), exact=bool(combo.exact), method=_method(combo))


def _method(combo):
    """The construction pipcore used: "convex" when the result is exact, else "general"."""
    return "convex" if combo.exact else "general"
