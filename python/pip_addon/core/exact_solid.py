"""The exact solid of a convex family at one frame, from the arrays its Blender mesh holds (no bpy).

A PIP's mesh keeps the whole family: the Basis and one relative key per further control (the controls), the
polygons, and per face the dimension of each control's feature (the pip_dim_i attributes) and the part pair
it belongs to (pip_pair, a plain PIP of several loose parts). pipcore.combination_boundary drops the faces that
have no area at the frame's weights and merges the vertices that meet there; it merges vertices that come from
the same vertex of every control with a weight, and a vertex of a control is known here by its position: the
controls of a valid polyhedron have distinct positions (pipcore welds closer ones), and two parts' vertices
are kept apart by their part pair, so parts that touch at a vertex stay separate solids.
"""
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from .interpolate import native
from .solids import next_loop


@dataclass
class FamilyArrays:
    """A family as its mesh holds it: controls (k,M,3) float64, face_sizes (F,), face_indices (sum,), face_dims
    (F,k) and face_pairs (F,) (all 0 for one part)."""
    controls: np.ndarray
    face_sizes: np.ndarray
    face_indices: np.ndarray
    face_dims: np.ndarray
    face_pairs: np.ndarray


def vertex_ids(family):
    """(M,k) int32: the id of each vertex's vertex in each control, equal where the part pair and the position in
    that control are (see the module docstring)."""
    m = family.controls.shape[1]
    pair_of_vertex = np.zeros(m, dtype=np.float64)
    pair_of_vertex[family.face_indices] = np.repeat(family.face_pairs, family.face_sizes)
    ids = [np.unique(np.column_stack([pair_of_vertex, control]), axis=0, return_inverse=True)[1].ravel()
           for control in family.controls]
    return np.ascontiguousarray(np.stack(ids, axis=1), dtype=np.int32)


def exact_solid(family, weights):
    """pipcore.Boundary of ``family`` (FamilyArrays of an exact family) at ``weights`` (k,): the closed solid.
    Raises ValueError (pipcore.GeometryError among them) when the arrays are not an exact family's."""
    return native().combination_boundary(family.controls, vertex_ids(family), family.face_sizes,
                                         family.face_indices, family.face_dims, [float(w) for w in weights])


def edge_corners(boundary, family_face_sizes):
    """(L,) for each corner of ``boundary``, the family corner (flat index into the family's face_indices) from
    which the family face's edge runs to the boundary face's next corner: the last of the corners that merged
    into it (corner_origins names the first)."""
    sizes = np.asarray(boundary.face_sizes, dtype=np.int64)
    first = np.asarray(boundary.corner_origins, dtype=np.int64)
    following = first[next_loop(sizes)]  # the first corner of the next one
    family_sizes = np.asarray(family_face_sizes, dtype=np.int64)
    family_starts = np.cumsum(family_sizes) - family_sizes
    origin = np.repeat(np.asarray(boundary.face_origins, dtype=np.int64), sizes)
    start, size = family_starts[origin], family_sizes[origin]
    return start + (following - start - 1) % size


# --- The exact solid of a non-convex (general) k = 2 family (#12) ------------------------------------------------
#
# pipcore.general_family_boundary cuts the superset's faces where they meet and keeps the pieces with the outside
# in front; it needs the two shapes, which are rebuilt here from the family itself (so the solid is the one the
# PIP shows even when the sources changed since): every face of shape c is a family face with face_dims c = 2, and
# its corners at control c, runs of equal vertex ids squeezed, are that face. Parts (pip_pair) are solved one by
# one: a pair whose other side is a point (a part that grows or shrinks) is its faces at t as they are.

@dataclass
class Solid:
    """A closed solid in the form of pipcore.Boundary: vertices (V,3) float64, face_sizes (F,), face_indices,
    face_origins (F,) the family face of each face, corner_origins (L,) a family corner of that face behind each
    corner, vertex_origins (V,) the family vertex at each vertex or -1 (a cut point)."""
    vertices: np.ndarray
    face_sizes: np.ndarray
    face_indices: np.ndarray
    face_origins: np.ndarray
    corner_origins: np.ndarray
    vertex_origins: np.ndarray


def general_solid(family, t, kernel_arguments=None):
    """Solid of the general family ``family`` (FamilyArrays, k = 2) at ``t``: the shape of control 0 or 1 itself
    for t <= 0 or t >= 1 (no kernel call), else each part pair's general_family_boundary (the kernel merges the
    pieces of one family face), welded_as_stored. ``kernel_arguments``: progress / cancel for the kernel
    (pipcore.Cancelled when cancelled). Raises ValueError (pipcore.GeometryError) when a pair's solid cannot be
    made."""
    solids = []
    for faces in _pair_faces(family):
        part, vertices = _subset(family, faces)
        if t <= 0.0 or t >= 1.0:
            solid = end_solid(part, 0 if t <= 0.0 else 1)
        elif not all((part.face_dims[:, c] == 2).any() for c in (0, 1)):
            solid = _faces_at(part, t)  # a part that grows from or shrinks to a point: its faces are the solid
        else:
            solid = welded_as_stored(_general_pair(part, t, kernel_arguments or {}))
        solids.append(_renumbered(solid, faces, vertices, family))
    return _concatenated(solids)


def _pair_faces(family):
    """[(F_p,) face numbers of each part pair], in pair order."""
    return [np.flatnonzero(family.face_pairs == p) for p in np.unique(family.face_pairs)]


def _subset(family, faces):
    """(FamilyArrays of the faces ``faces`` with their vertices renumbered, those vertices' family numbers)."""
    sizes = family.face_sizes[faces]
    starts = (np.cumsum(family.face_sizes) - family.face_sizes)[faces]
    corners = np.repeat(starts, sizes) + np.arange(int(sizes.sum())) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    vertices, local = np.unique(family.face_indices[corners], return_inverse=True)
    part = FamilyArrays(controls=family.controls[:, vertices], face_sizes=sizes.astype(np.int32),
                        face_indices=local.astype(np.int32).ravel(), face_dims=family.face_dims[faces],
                        face_pairs=np.zeros(len(faces), dtype=np.int32))
    return part, vertices


def shape_faces(family, ids, control):
    """(face numbers, [flat family corners of each]) of the faces of shape ``control`` in ``family``: every face
    with face_dims ``control`` = 2 gives one, its corners whose vertex id (``ids`` (M,k)) differs from the next
    one's; a face given by several family faces (the same face of A ⊕ different vertices of B) once, by the one
    with the fewest dimensions from the other shapes (a face ⊕ vertex: that face as it is, with its own looks)."""
    starts = np.cumsum(family.face_sizes) - family.face_sizes
    candidates = np.flatnonzero(family.face_dims[:, control] == 2)
    candidates = candidates[np.argsort(family.face_dims[candidates].sum(axis=1), kind="stable")]
    seen, faces, corners = set(), [], []
    for f in candidates:
        flat = np.arange(starts[f], starts[f] + family.face_sizes[f])
        own = ids[family.face_indices[flat], control]
        keep = flat[own != np.roll(own, -1)]
        loop = ids[family.face_indices[keep], control]
        first = int(np.argmin(loop))
        key = tuple(np.roll(loop, -first))
        if len(keep) >= 3 and key not in seen:
            seen.add(key)
            faces.append(int(f))
            corners.append(keep)
    return np.asarray(faces, dtype=np.int64), corners


def end_solid(family, control):
    """Solid of the shape of control ``control`` (0 or 1) of ``family``, rebuilt from its faces (shape_faces)."""
    ids = vertex_ids(family)
    faces, corners = shape_faces(family, ids, control)
    flat = np.concatenate(corners) if corners else np.zeros(0, dtype=np.int64)
    names, first, index = np.unique(ids[family.face_indices[flat], control], return_index=True,
                                    return_inverse=True)
    origins = family.face_indices[flat[first]].astype(np.int64)
    return Solid(vertices=family.controls[control][origins], face_sizes=np.array([len(c) for c in corners], np.int64),
                 face_indices=index.ravel().astype(np.int64), face_origins=faces, corner_origins=flat,
                 vertex_origins=origins)


def shape_polyhedron(family, ids, control):
    """pipcore.Polyhedron of the shape of control ``control``, rebuilt from the family's faces, kept as they are
    (coplanar tolerance 0: the family's faces are the shape's conditioned ones already)."""
    solid = end_solid(family, control)
    return native().Polyhedron.from_arrays(solid.vertices, solid.face_sizes.astype(np.int32),
                                           solid.face_indices.astype(np.int32), coplanar_tolerance=0.0)


def _general_pair(family, t, kernel_arguments):
    """Solid of one part pair of two shapes by pipcore.general_family_boundary (seconds for hundreds of faces)."""
    ids = vertex_ids(family)
    a, b = shape_polyhedron(family, ids, 0), shape_polyhedron(family, ids, 1)
    found = native().general_family_boundary(a, b, family.controls, ids, family.face_sizes, family.face_indices,
                                             family.face_dims.astype(np.int32), float(t), **kernel_arguments)
    return Solid(vertices=np.asarray(found.vertices, dtype=np.float64),
                 **{name: np.asarray(getattr(found, name), dtype=np.int64)
                    for name in ("face_sizes", "face_indices", "face_origins", "corner_origins", "vertex_origins")})


def _faces_at(family, t):
    """Solid of the family's faces at t as they are (exact when they are a scaled part: no face collapses)."""
    positions = (1.0 - t) * family.controls[0] + t * family.controls[1]
    count = len(positions)
    return Solid(vertices=positions, face_sizes=family.face_sizes.astype(np.int64),
                 face_indices=family.face_indices.astype(np.int64), face_origins=np.arange(len(family.face_sizes)),
                 corner_origins=np.arange(len(family.face_indices)), vertex_origins=np.arange(count))


def _renumbered(solid, faces, vertices, family):
    """``solid`` of a part made by _subset(family, faces), its origins in ``family``'s numbers."""
    starts = np.cumsum(family.face_sizes) - family.face_sizes
    part_starts = np.cumsum(family.face_sizes[faces]) - family.face_sizes[faces]
    origin_of_corner = np.repeat(solid.face_origins, solid.face_sizes)
    corners = starts[faces][origin_of_corner] + solid.corner_origins - part_starts[origin_of_corner]
    return Solid(vertices=solid.vertices, face_sizes=solid.face_sizes, face_indices=solid.face_indices,
                 face_origins=faces[solid.face_origins], corner_origins=corners,
                 vertex_origins=np.where(solid.vertex_origins >= 0, vertices[np.maximum(solid.vertex_origins, 0)], -1))


def _concatenated(solids):
    """One Solid of several, vertices appended."""
    offsets = np.cumsum([0] + [len(s.vertices) for s in solids[:-1]])
    join = np.concatenate
    return Solid(vertices=np.vstack([s.vertices for s in solids]) if solids else np.zeros((0, 3)),
                 face_sizes=join([s.face_sizes for s in solids]),
                 face_indices=join([s.face_indices + o for s, o in zip(solids, offsets)]),
                 face_origins=join([s.face_origins for s in solids]),
                 corner_origins=join([s.corner_origins for s in solids]),
                 vertex_origins=join([s.vertex_origins for s in solids]))


#: Of the solid's bounding diagonal: how far a corner may lie off the family face's edge it is on and still count
#: as on it (cut points are exact points rounded to double, 1e-16 of the size, and welded within 1e-11).
ON_EDGE_TOLERANCE = 1e-9


def face_corners_at(solid, family, t):
    """(corners (L,n), positions (L,n,3), counts (L,)): for each corner of ``solid``, the flat family corners of
    its family face (padded with the last one) and their positions at t."""
    sizes = family.face_sizes.astype(np.int64)
    starts = np.cumsum(sizes) - sizes
    origin = np.repeat(solid.face_origins, solid.face_sizes)
    counts = sizes[origin]
    width = int(counts.max(initial=1))
    corners = starts[origin][:, None] + np.minimum(np.arange(width)[None, :], counts[:, None] - 1)
    at = (1.0 - t) * family.controls[0] + t * family.controls[1]
    return corners, at[family.face_indices[corners]], counts


def corner_weights(solid, family, t):
    """(corners (L,n), weights (L,n)): each corner of ``solid`` as a combination of its family face's corners
    (face_corners_at), for its looks. A corner at a family vertex of that face is that corner (weight 1); a cut
    point takes the barycentric weights of the fan triangle (first corner, i, i + 1) of the face at t that holds
    it best (largest smallest weight), so its UVs are those the face's fan triangulation interpolates there."""
    corners, positions, counts = face_corners_at(solid, family, t)
    weights = np.zeros(corners.shape)
    origin_vertex = family.face_indices[solid.corner_origins]
    exact = origin_vertex == solid.vertex_origins[solid.face_indices]
    rows = np.flatnonzero(exact)
    weights[rows, solid.corner_origins[rows] - corners[rows, 0]] = 1.0
    rest = np.flatnonzero(~exact)
    if len(rest):
        weights[rest] = _fan_weights(solid.vertices[solid.face_indices[rest]], positions[rest], counts[rest])
    return corners, weights


def _fan_weights(points, positions, counts):
    """(C,n) weights of each point (C,3) in the best fan triangle of its polygon (positions (C,n,3), counts)."""
    best_score = np.full(len(points), -np.inf)
    weights = np.zeros(positions.shape[:2])
    d = points - positions[:, 0]
    for j in range(1, positions.shape[1] - 1):
        e1, e2 = positions[:, j] - positions[:, 0], positions[:, j + 1] - positions[:, 0]
        a, b, c = (e1 * e1).sum(1), (e1 * e2).sum(1), (e2 * e2).sum(1)
        p, q = (d * e1).sum(1), (d * e2).sum(1)
        det = a * c - b * b
        ok = (j + 1 < counts) & (det > 1e-30 * np.maximum(a * c, 1e-300))
        safe = np.where(ok, det, 1.0)
        w1, w2 = (c * p - b * q) / safe, (a * q - b * p) / safe
        w0 = 1.0 - w1 - w2
        score = np.where(ok, np.minimum(np.minimum(w0, w1), w2), -np.inf)
        better = score > best_score
        best_score[better] = score[better]
        weights[better] = 0.0
        weights[better, 0], weights[better, j], weights[better, j + 1] = w0[better], w1[better], w2[better]
    weights = np.clip(weights, 0.0, None)  # rounding: a point on an edge may come out -1e-17 outside
    return weights / np.maximum(weights.sum(axis=1, keepdims=True), 1e-300)


def edges_on_family_edges(solid, family, t):
    """(L,) for each edge of ``solid`` (from each corner to the next), the flat family corner whose edge (to the
    next corner of that family face) it lies on, or -1 (a cut across the face): both ends within
    ON_EDGE_TOLERANCE of the diagonal of that edge at t. Its edge flags (sharp, seam) are that edge's."""
    corners, positions, counts = face_corners_at(solid, family, t)
    if not len(corners):
        return np.zeros(0, dtype=np.int64)
    size = np.linalg.norm(np.ptp(solid.vertices, axis=0))
    tolerance = ON_EDGE_TOLERANCE * max(size, 1e-300)
    here = solid.vertices[solid.face_indices]
    there = here[next_loop(solid.face_sizes.astype(np.int64))]
    width = corners.shape[1]
    following = np.where(np.arange(width)[None, :] + 1 < counts[:, None], np.arange(1, width + 1)[None, :], 0)
    ends = np.take_along_axis(positions, following[:, :, None], axis=1)
    on = ((_segment_distance(here, positions, ends) < tolerance) & (_segment_distance(there, positions, ends)
                                                                   < tolerance)
          & (np.arange(width)[None, :] < counts[:, None]) & (np.linalg.norm(ends - positions, axis=2) > tolerance))
    found = on.argmax(axis=1)
    return np.where(on.any(axis=1), corners[np.arange(len(corners)), found], -1)


def _segment_distance(points, starts, ends):
    """(C,n) distance of each point (C,3) from each segment starts[:, i] → ends[:, i] ((C,n,3) each)."""
    direction = ends - starts
    offset = points[:, None, :] - starts
    length2 = np.maximum((direction * direction).sum(axis=2), 1e-300)
    along = np.clip((offset * direction).sum(axis=2) / length2, 0.0, 1.0)
    return np.linalg.norm(offset - along[:, :, None] * direction, axis=2)


#: Of the solid's bounding diagonal: vertices closer than this are one point as Blender stores them (float32
#: resolves about 6e-8 of a coordinate's size), far below any face a modeller makes.
STORED_WELD = 1e-7


def welded_as_stored(solid):
    """``solid`` with each group of vertices closer than STORED_WELD (chained) made one vertex where that leaves a
    closed 2-manifold (each directed edge once, with its twin; no face through a vertex twice), group by group:
    runs of equal corners squeezed, faces left with fewer than three corners dropped (a sliver that float32 cannot
    tell from a line closes up). The exact solid of float32 shapes has such slivers (rings of a torus that are
    level in exact arithmetic are tilted by rounding), and Blender decodes a custom normal from the edges of its
    corner's fan and cannot beside an edge of length 0: without this, their neighbours would be shaded with other
    normals than the ones set. Moves no vertex by more than a few STORED_WELD."""
    size = np.linalg.norm(np.ptp(solid.vertices, axis=0)) if len(solid.vertices) else 0.0
    pairs = cKDTree(solid.vertices).query_pairs(STORED_WELD * size, output_type="ndarray") if size else []
    if not len(pairs):
        return solid
    count = len(solid.vertices)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(count, count))
    _, number = connected_components(graph, directed=False)
    target = np.arange(count)
    for group in np.flatnonzero(np.bincount(number) > 1):
        members = np.flatnonzero(number == group)
        trial = target.copy()
        trial[np.isin(target, members)] = members[0]
        if _closed(solid, trial):
            target = trial
    if np.array_equal(target, np.arange(count)):
        return solid
    kept, corners, sizes, indices = _squeezed(solid, target)
    used, face_indices = np.unique(indices, return_inverse=True)
    return Solid(vertices=solid.vertices[used], face_sizes=sizes, face_indices=face_indices.ravel(),
                 face_origins=solid.face_origins[kept], corner_origins=solid.corner_origins[corners],
                 vertex_origins=solid.vertex_origins[used])


def _squeezed(solid, target):
    """(faces kept, corners kept, their sizes, their vertices) of ``solid`` with vertex v moved to target[v]."""
    sizes = solid.face_sizes.astype(np.int64)
    index = target[solid.face_indices]
    keep = index != index[next_loop(sizes)]
    owner = np.repeat(np.arange(len(sizes)), sizes)
    new_sizes = np.bincount(owner[keep], minlength=len(sizes))
    kept = new_sizes >= 3
    corners = keep & kept[owner]
    return kept, corners, new_sizes[kept], index[corners]


def _closed(solid, target):
    """Whether ``solid`` with vertex v moved to target[v] (_squeezed) is still a closed 2-manifold."""
    _, _, sizes, indices = _squeezed(solid, target)
    count = np.int64(len(target))
    following = indices[next_loop(sizes)]
    codes = indices * count + following
    owner = np.repeat(np.arange(len(sizes)), sizes)
    return (len(np.unique(codes)) == len(codes) and np.isin(following * count + indices, codes).all()
            and len(np.unique(owner * count + indices)) == len(indices))
