"""From two source meshes to one PIP mesh: parts, pairing, alignment, one PIP per pair, union (no bpy).

The method-specific step is ``interpolate.pip_of_polyhedra`` (pipcore picks convex or general), so a new
method needs no change here. The result is a family.BuildResult whose mesh is a CombinationMesh of kind "PIP"
(k = 2), the type Bézier PIPs and patches have too.
"""
import time
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import linear_sum_assignment

from . import alignment, kept, solids
from .estimate import estimated_faces
from .family import BuildResult, CombinationMesh
from .interpolate import (FIX_HINTS, MeshArrays, build_polyhedron, invalid_operand, native, no_faces, pip_of_polyhedra,
                          steps)


@dataclass
class BuildOptions:
    """What the user chose: pipcore method, alignment (alignment.METHODS id), pairs (None = automatic).

    pairs: list of (part of A or -1, part of B or -1); a -1 side grows from or shrinks to a point.
    """
    method: str = "auto"
    alignment: str = "NONE"
    pairs: list = None


class Operands:
    """The loose parts of A and B with their polyhedra (built once, B's rebuilt per trial rotation)."""

    def __init__(self, mesh_a, mesh_b):
        self.mesh_a, self.mesh_b = mesh_a, mesh_b
        # (volume, centroid, covariance) of each source, which pairing, alignment and the pivot all need (#13)
        self.moments_a, self.moments_b = solids.moments(mesh_a), solids.moments(mesh_b)
        self.parts_a, self.parts_b = planar_parts(mesh_a, "A", 0), planar_parts(mesh_b, "B", 1)
        self.poly_a = [_checked(part, "A", i, len(self.parts_a)) for i, part in enumerate(self.parts_a)]

    def moved_b(self, matrix):
        """B's parts moved by ``matrix``, as (MeshArrays, polygon ids) like parts_b."""
        return [(solids.transformed(part, matrix), ids) for part, ids in self.parts_b]


def planar_parts(mesh, label="the mesh", operand=None):
    """The loose parts of ``mesh`` as pipcore takes them, each (MeshArrays, source polygon of each face):
    walls between glued copies removed (solids.cancel_opposite_faces), then solids.split_parts, with bent
    polygons split as Blender draws them (solids.split_bent). Coincident parts are refused (check_apart);
    ``label`` and ``operand`` (0 = A, 1 = B, i = control i) say whose parts in the error. Kept (core.kept) while
    every array of ``mesh`` is the same: a rebuild splits only the sources that changed (#13). The polygon ids
    are ``mesh.polygon_ids`` of them when it has them (solids.in_canonical_order)."""
    key = kept.digest(mesh.vertices, mesh.face_sizes, mesh.face_indices, mesh.triangles, mesh.triangle_polygons,
                      mesh.vertex_ids, mesh.polygon_ids)
    return kept.kept(("parts", label, operand), key, lambda: _planar_parts(mesh, label, operand))


def _planar_parts(mesh, label, operand):
    """planar_parts, computed."""
    angle = native().COPLANAR_TOLERANCE
    walled, outer = solids.cancel_opposite_faces(replace(mesh, polygon_ids=None))
    if mesh.polygon_ids is not None:
        outer = mesh.polygon_ids[outer]
    parts = []
    for part, ids in solids.split_parts(walled):
        planar, local = solids.split_bent(part, angle)
        parts.append((planar, outer[ids[local]]))
    if len(parts) > 1:
        check_apart(parts, label, operand)
    return parts


def check_apart(parts, label, operand):
    """Raise ValueError if a loose part is a copy of another: every one of its faces overlaps a face of another
    part in one plane, facing the same way (a Mirror modifier over a mesh centred on its plane makes a second
    copy of it). Each part is one solid of the PIP, so the copy would be morphed twice: a spare shape shrinking
    to a point. Parts that touch face against opposite face (an Array without Merge) or cross (Suzanne's eyes
    sink into her head) are kept, each morphed on its own: their union is the shape at both ends, which a depth
    buffer draws right. Exact (pipcore.self_intersections on all the parts at once); the error names two faces
    in the source's numbers and carries them as ``elements`` for Select Problem."""
    offsets = np.cumsum([0] + [len(p.vertices) for p, _ in parts[:-1]])
    vertices = np.vstack([p.vertices for p, _ in parts])
    sizes = np.concatenate([p.face_sizes for p, _ in parts]).astype(np.int32)
    indices = np.concatenate([p.face_indices + o for (p, _), o in zip(parts, offsets)]).astype(np.int32)
    pairs = native().self_intersections(vertices, sizes, indices, limit=100000)
    if not len(pairs):
        return
    owner = np.repeat(np.arange(len(parts)), [len(p.face_sizes) for p, _ in parts])
    across = pairs[owner[pairs[:, 0]] != owner[pairs[:, 1]]]
    normals = _newell(vertices, sizes, indices)
    # two faces that meet with parallel normals lie in one plane: the same way round, they coincide; a part all
    # of whose faces coincide with another part's is a copy of it (parts that only share some face, such as two
    # clock hands lying on one plane, are crossing parts)
    same = np.einsum("ij,ij->i", normals[across[:, 0]], normals[across[:, 1]]) > 1.0 - 1e-9
    coincident = across[same]
    covered = np.zeros(len(sizes), dtype=bool)
    covered[coincident.ravel()] = True
    copies = [k for k in range(len(parts)) if covered[owner == k].all()]
    if not copies:
        return
    polygons = np.concatenate([ids for _, ids in parts])
    f, g = (int(x) for x in coincident[np.isin(owner[coincident], copies).any(axis=1)][0])
    message = (f"{label} intersects itself: its loose parts {owner[f] + 1} and {owner[g] + 1} coincide, e.g. faces "
               f"{polygons[f]} and {polygons[g]}, so that surface would be morphed twice")
    error = ValueError(f"{message}. To fix: {dict(FIX_HINTS)['intersects itself']}")
    error.elements = {"vertices": [], "edges": [], "faces": [int(polygons[f]), int(polygons[g])]}
    error.operand = operand
    raise error


def _newell(vertices, sizes, indices):
    """(F,3) unit Newell normal of every polygon."""
    normals = solids.newell_sums(vertices, sizes, indices)
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)


def build(mesh_a, mesh_b, options, progress=None):
    """BuildResult of PIP(A, B) under ``options``; progress(fraction) is called between steps.

    Raises ValueError (pipcore.GeometryError) like build_pip; nothing is partial. The result is the same for
    the meshes' polygons in any order (solids.in_canonical_order), face_polygons naming them as given.
    """
    started = time.perf_counter()
    report = steps(progress)  # checks for a cancellation, too
    mesh_a, mesh_b = solids.in_canonical_order(mesh_a), solids.in_canonical_order(mesh_b)
    ops = Operands(mesh_a, mesh_b)
    if not ops.parts_a or not ops.parts_b:
        raise no_faces('A' if not ops.parts_a else 'B')
    auto = auto_pairs([p for p, _ in ops.parts_a], [p for p, _ in ops.moved_b(centroid_shift(ops))])
    pairs = _valid_pairs(options.pairs, len(ops.parts_a), len(ops.parts_b)) or auto
    report(0.1)
    # the alignment minimises the mid volume of the pairs that will be built, the user's when they chose them
    matrix, note = alignment.align(options.alignment, mesh_a, mesh_b,
                                   lambda rotation: trial_volume(ops, pairs, rotation, options.method),
                                   convex=all(p.is_convex for p in ops.poly_a))
    report(0.5)
    if options.pairs and pairs is auto:
        note = "; ".join(filter(None, [note, "pair list does not use every part once: automatic pairs used"]))
    mesh, face_pairs = _union(ops, ops.moved_b(matrix), pairs, options.method, report)
    return BuildResult(mesh=mesh, face_pairs=face_pairs, alignment=matrix, pairs=pairs,
                       parts=(len(ops.parts_a), len(ops.parts_b)),
                       mid_volume=solids.volume(_positions_mesh(mesh, 0.5)),
                       build_ms=1000.0 * (time.perf_counter() - started), note=note,
                       estimate=estimated_faces(mesh_a, mesh_b), pivot=ops.moments_a[1])


def _checked(part, label, index, count):
    """build_polyhedron of the (MeshArrays, polygon ids) ``part``; errors say which operand (and part when
    there are several) and use the source mesh's vertex and face numbers."""
    arrays, ids = part
    try:
        return build_polyhedron(arrays, slot=(label, index))
    except ValueError as exc:
        where = f"{label} (part {index + 1} of {count})" if count > 1 else label
        raise invalid_operand(where, exc, arrays, ids, operand=0 if label == "A" else 1) from exc


def centroid_shift(ops):
    """The translation taking B's solid centroid onto A's (pairing is done with the shapes superposed)."""
    return alignment.rigid(np.eye(3), ops.moments_b[1], ops.moments_a[1])


def auto_pairs(parts_a, parts_b):
    """Optimal assignment of parts (Hungarian method) on centroid distance + size difference.

    Returns [(i, j)] for the min(nA, nB) assigned pairs, then (i, -1) / (-1, j) for the parts left over.
    """
    stats_a, stats_b = ([_centre_and_size(p) for p in parts] for parts in (parts_a, parts_b))
    cost = np.array([[np.linalg.norm(ca - cb) + abs(sa - sb) for cb, sb in stats_b] for ca, sa in stats_a])
    rows, cols = linear_sum_assignment(cost)
    pairs = [(int(i), int(j)) for i, j in zip(rows, cols)]
    pairs += [(i, -1) for i in range(len(parts_a)) if i not in rows]
    pairs += [(-1, j) for j in range(len(parts_b)) if j not in cols]
    return pairs


def _centre_and_size(part):
    """(solid centroid, solids.part_size) of a part, from one pipcore.mesh_moments."""
    volume, centre, _ = solids.moments(part)
    return centre, solids.part_size(part, volume)


def _valid_pairs(pairs, count_a, count_b):
    """``pairs`` if it is a usable list for these part counts (every part used exactly once), else None."""
    if not pairs:
        return None
    used_a = sorted(i for i, _ in pairs if i >= 0)
    used_b = sorted(j for _, j in pairs if j >= 0)
    if used_a != list(range(count_a)) or used_b != list(range(count_b)) or (-1, -1) in pairs:
        return None
    return [tuple(p) for p in pairs]


def trial_volume(ops, pairs, rotation, method):
    """Volume of C(0.5) with B rotated by ``rotation`` about its centroid onto A's (the alignment objective)."""
    centre_a, centre_b = ops.moments_a[1], ops.moments_b[1]
    moved = ops.moved_b(alignment.rigid(rotation, centre_b, centre_a))
    total = 0.0
    for i, j in pairs:
        if i >= 0 and j >= 0:
            pip = pip_of_polyhedra(ops.poly_a[i], build_polyhedron(moved[j][0]), method)
            total += solids.volume(_positions_mesh(pip, 0.5))
    return total


def _union(ops, moved_b, pairs, method, report):
    """One CombinationMesh holding each pair's PIP (vertices and faces appended) and the pair index of each face."""
    pieces = []
    for k, (i, j) in enumerate(pairs):
        pieces.append(_pair_pip(ops, moved_b, i, j, method))
        report(0.5 + 0.5 * (k + 1) / len(pairs))
    return _concatenate(pieces), np.repeat(np.arange(len(pieces)), [len(p.face_sizes) for p in pieces])


def _pair_pip(ops, moved_b, i, j, method):
    """PIP of part i of A and part j of B' with polygon ids of the whole sources; -1 side: a point."""
    if i < 0 or j < 0:
        part, ids = ops.parts_a[i] if j < 0 else moved_b[j]
        if i < 0:
            _checked(moved_b[j], "B", j, len(moved_b))  # a part of B that grows from a point is a solid too
        return _point_pip(part, ids, shrinks=j < 0)
    pip = pip_of_polyhedra(ops.poly_a[i], _checked(moved_b[j], "B", j, len(moved_b)), method)
    return _with_polygons(pip, ops.parts_a[i][1], moved_b[j][1])


def _point_pip(part, ids, shrinks):
    """The part scaled about its solid centroid: from the point (grows) or to it (shrinks), faces kept."""
    centre = np.broadcast_to(solids.moments(part)[1], part.vertices.shape).copy()
    faces = np.arange(len(part.face_sizes), dtype=np.int32)
    zeros, none = np.zeros_like(faces), np.full_like(faces, -1)
    # face ⊕ point where it shrinks (the part is A's), point ⊕ face where it grows (B's)
    dims = np.stack([np.full_like(faces, 2), zeros] if shrinks else [zeros, np.full_like(faces, 2)], axis=1)
    ids = ids.astype(np.int32)
    controls = np.stack([part.vertices, centre] if shrinks else [centre, part.vertices])
    return CombinationMesh(kind="PIP", controls=controls,
                           face_sizes=part.face_sizes, face_indices=part.face_indices, face_dims=dims,
                           face_features=np.stack([faces, zeros] if shrinks else [zeros, faces], axis=1),
                           face_polygons=np.stack([ids, none] if shrinks else [none, ids], axis=1),
                           face_shape=np.full_like(faces, 0 if shrinks else 1), exact=True, method="point")


def _with_polygons(pip, ids_a, ids_b):
    """``pip`` with its face_polygons (part polygon ids) mapped to polygon ids of the whole source meshes."""
    polygons = pip.face_polygons.copy()
    for column, ids in ((0, ids_a), (1, ids_b)):
        local = pip.face_polygons[:, column]
        polygons[:, column] = np.where(local >= 0, ids[np.maximum(local, 0)], -1)
    return CombinationMesh(**{**pip.__dict__, "face_polygons": polygons})


def _concatenate(pieces):
    """One CombinationMesh of all pieces: control arrays stacked, face indices offset, per-face arrays joined."""
    offsets = np.cumsum([0] + [p.controls.shape[1] for p in pieces[:-1]])
    methods = sorted({p.method for p in pieces if p.method != "point"}) or ["point"]
    return CombinationMesh(
        kind="PIP", controls=np.concatenate([p.controls for p in pieces], axis=1),
        face_sizes=np.concatenate([p.face_sizes for p in pieces]).astype(np.int32),
        face_indices=np.concatenate([p.face_indices + o for p, o in zip(pieces, offsets)]).astype(np.int32),
        face_dims=np.vstack([p.face_dims for p in pieces]).astype(np.int32),
        face_features=np.vstack([p.face_features for p in pieces]).astype(np.int32),
        face_polygons=np.vstack([p.face_polygons for p in pieces]).astype(np.int32),
        face_shape=np.concatenate([p.face_shape for p in pieces]).astype(np.int32),
        exact=all(p.exact for p in pieces), method="+".join(methods))


def _positions_mesh(pip, t):
    """The PIP's polygons over its positions at t, as MeshArrays (for volumes)."""
    return MeshArrays(vertices=pip.positions({"t": t}), face_sizes=pip.face_sizes, face_indices=pip.face_indices)
