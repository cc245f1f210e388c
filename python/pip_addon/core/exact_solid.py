"""The exact solid of a convex family at one frame, from the arrays its Blender mesh holds (no bpy).

A PIP's mesh keeps the whole family: the Basis and one relative key per further control (the controls), the
polygons, and per face the dimension of each control's feature (the pip_dim_i attributes) and the part pair
it belongs to (pip_pair, a plain PIP of several loose parts). pipcore.combination_boundary drops the faces that
have no area at the frame's weights and merges the vertices that meet there; it merges vertices that come from
the same vertex of every control with a weight, and a vertex of a control is known here by its position: the
controls of a valid polyhedron have distinct positions (pipcore welds closer ones), and two parts' vertices
are kept apart by their part pair, so parts that touch at a vertex stay separate solids.
"""
import itertools
from dataclasses import dataclass, replace

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from .interpolate import check_cancelled, native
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


def _face_corners(face_sizes, faces):
    """The corner numbers of the faces ``faces`` (in that order) of a mesh with ``face_sizes``."""
    sizes = np.asarray(face_sizes, dtype=np.int64)[faces]
    starts = (np.cumsum(face_sizes, dtype=np.int64) - face_sizes)[faces]
    return np.repeat(starts, sizes) + np.arange(int(sizes.sum())) - np.repeat(np.cumsum(sizes) - sizes, sizes)


def _subset(family, faces):
    """(FamilyArrays of the faces ``faces`` with their vertices renumbered, those vertices' family numbers)."""
    sizes = family.face_sizes[faces]
    corners = _face_corners(family.face_sizes, faces)
    vertices, local = np.unique(family.face_indices[corners], return_inverse=True)
    part = FamilyArrays(controls=family.controls[:, vertices], face_sizes=sizes.astype(np.int32),
                        face_indices=local.astype(np.int32).ravel(), face_dims=family.face_dims[faces],
                        face_pairs=np.zeros(len(faces), dtype=np.int32))
    return part, vertices


def shape_faces(family, ids, control):
    """(face numbers (G,), sizes (G,), flat family corners (sum,) of each, face after face) of the faces of shape
    ``control`` in ``family``: every face with face_dims ``control`` = 2 gives one, its corners whose vertex id
    (``ids`` (M,k)) differs from the next one's; a face given by several family faces (the same face of A ⊕
    different vertices of B) once, by the one with the fewest dimensions from the other shapes (a face ⊕ vertex:
    that face as it is, with its own looks)."""
    candidates = np.flatnonzero(family.face_dims[:, control] == 2)
    candidates = candidates[np.argsort(family.face_dims[candidates].sum(axis=1), kind="stable")]
    sizes = family.face_sizes[candidates].astype(np.int64)
    flat = _face_corners(family.face_sizes, candidates)
    own = ids[family.face_indices[flat], control]
    keep = own != own[next_loop(sizes)]
    loop = np.repeat(np.arange(len(candidates)), sizes)[keep]
    kept = np.bincount(loop, minlength=len(candidates))
    valid = kept[loop] >= 3
    flat, own, loop = flat[keep][valid], own[keep][valid], loop[valid]
    first = _loops_seen_first(own, loop, kept)
    chosen = np.isin(loop, first)
    return candidates[first], kept[first], flat[chosen]


def _loops_seen_first(own, loop, kept):
    """The loops (numbers ``loop`` of each corner, corners in loop order, ``kept`` (n,) corners of each loop) whose
    ids ``own`` are not those of an earlier loop turned round: for each length, the rows of ids rotated to start
    at their first smallest one, and the first of each equal row (np.unique's index: a stable sort)."""
    present = np.unique(loop)
    starts = np.searchsorted(loop, present)
    smallest = np.minimum.reduceat(own, starts) if len(own) else own
    at_smallest = np.flatnonzero(own == np.repeat(smallest, kept[present]))
    turn = np.full(len(kept), 0, dtype=np.int64)
    _, where = np.unique(loop[at_smallest], return_index=True)
    turn[present] = at_smallest[where] - starts
    seen = []
    for length in np.unique(kept[present]):
        loops = present[kept[present] == length]
        begin = starts[kept[present] == length]
        columns = (turn[loops][:, None] + np.arange(length)[None, :]) % length
        _, first = np.unique(own[begin[:, None] + columns], axis=0, return_index=True)
        seen.append(loops[first])
    return np.sort(np.concatenate(seen)) if seen else np.zeros(0, dtype=np.int64)


def end_solid(family, control, ids=None):
    """Solid of the shape of control ``control`` (0 or 1) of ``family``, rebuilt from its faces (shape_faces;
    ``ids``: vertex_ids(family), made here when not given)."""
    ids = vertex_ids(family) if ids is None else ids
    faces, sizes, flat = shape_faces(family, ids, control)
    names, first, index = np.unique(ids[family.face_indices[flat], control], return_index=True,
                                    return_inverse=True)
    origins = family.face_indices[flat[first]].astype(np.int64)
    return Solid(vertices=family.controls[control][origins], face_sizes=sizes, face_indices=index.ravel().astype(
        np.int64), face_origins=faces, corner_origins=flat, vertex_origins=origins)


def shape_polyhedron(family, ids, control):
    """pipcore.Polyhedron of the shape of control ``control``, rebuilt from the family's faces, kept as they are
    (coplanar tolerance 0: the family's faces are the shape's conditioned ones already)."""
    solid = end_solid(family, control, ids)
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


def positions_at(family, at):
    """(M,3) the family's vertices at ``at``: a t of a k = 2 family, or the weights (k,) of its controls."""
    if np.ndim(at) == 0:
        return (1.0 - at) * family.controls[0] + at * family.controls[1]
    return np.tensordot(np.asarray(at, dtype=np.float64), family.controls, axes=1)


def face_corners_at(solid, family, at):
    """(corners (L,n), positions (L,n,3), counts (L,)): for each corner of ``solid``, the flat family corners of
    its family face (padded with the last one) and their positions at ``at`` (positions_at: t or weights)."""
    sizes = family.face_sizes.astype(np.int64)
    starts = np.cumsum(sizes) - sizes
    origin = np.repeat(solid.face_origins, solid.face_sizes)
    counts = sizes[origin]
    width = int(counts.max(initial=1))
    corners = starts[origin][:, None] + np.minimum(np.arange(width)[None, :], counts[:, None] - 1)
    return corners, positions_at(family, at)[family.face_indices[corners]], counts


def corner_weights(solid, family, at):
    """(corners (L,n), weights (L,n)): each corner of ``solid`` as a combination of its family face's corners
    (face_corners_at at ``at``: t or weights), for its looks. A corner at a family vertex of that face is that
    corner (weight 1); a cut point takes the barycentric weights of the fan triangle (first corner, i, i + 1) of
    the face there that holds it best (largest smallest weight), so its UVs are those the face's fan
    triangulation interpolates there."""
    corners, positions, counts = face_corners_at(solid, family, at)
    weights = np.zeros(corners.shape)
    origin_vertex = family.face_indices[solid.corner_origins]
    exact = origin_vertex == solid.vertex_origins[solid.face_indices]
    rows = np.flatnonzero(exact)
    weights[rows, solid.corner_origins[rows] - corners[rows, 0]] = 1.0
    rest = np.flatnonzero(~exact)
    for n in np.unique(counts[rest]):  # faces of one size at a time: no fan triangles of padding
        rows = rest[counts[rest] == n]
        weights[rows, :n] = _fan_weights(solid.vertices[solid.face_indices[rows]], positions[rows, :n], counts[rows])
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


def edges_on_family_edges(solid, family, at):
    """(L,) for each edge of ``solid`` (from each corner to the next), the flat family corner whose edge (to the
    next corner of that family face) it lies on, or -1 (a cut across the face): both ends within
    ON_EDGE_TOLERANCE of the diagonal of that edge at ``at`` (t or weights). Its edge flags (sharp, seam) are
    that edge's. A corner's next one is in the same family face, so each corner's distances to that face's edges
    are measured once and serve both edges it ends; faces of one size at a time (no padding)."""
    sizes = family.face_sizes.astype(np.int64)
    origin = np.repeat(solid.face_origins, solid.face_sizes)
    counts = sizes[origin]
    found = np.full(len(origin), -1, dtype=np.int64)
    if not len(origin):
        return found
    size = np.linalg.norm(np.ptp(solid.vertices, axis=0))
    tolerance = ON_EDGE_TOLERANCE * max(size, 1e-300)
    at_positions = positions_at(family, at)
    starts_at = at_positions[family.face_indices]  # each family edge, from its corner to the next one
    directions = at_positions[family.face_indices[next_loop(sizes)]] - starts_at
    length2 = np.maximum((directions * directions).sum(axis=1), 1e-300)
    long = np.linalg.norm(directions, axis=1) > tolerance
    here = solid.vertices[solid.face_indices]
    following = next_loop(solid.face_sizes.astype(np.int64))
    row, starts = np.empty(len(origin), dtype=np.int64), np.cumsum(sizes) - sizes
    for n in np.unique(counts):
        rows = np.flatnonzero(counts == n)  # whole solid faces: a face's corners share its family face
        row[rows] = np.arange(len(rows))
        corners = starts[origin[rows]][:, None] + np.arange(n)[None, :]
        offset, direction = here[rows][:, None, :] - starts_at[corners], directions[corners]
        along = np.clip((offset * direction).sum(axis=2) / length2[corners], 0.0, 1.0)
        near = np.linalg.norm(offset - along[:, :, None] * direction, axis=2) < tolerance
        on = near & near[row[following[rows]]] & long[corners]
        first = on.argmax(axis=1)
        found[rows] = np.where(on.any(axis=1), corners[np.arange(len(rows)), first], -1)
    return found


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
    if _closed(solid, np.arange(count)):
        target = _merged_where_closed(solid, number)
    else:  # not closed to begin with: each group's merge tested on the whole mesh, as it is (slow, never seen)
        target = np.arange(count)
        for group in np.flatnonzero(np.bincount(number) > 1):
            check_cancelled()
            members = np.flatnonzero(number == group)
            trial = target.copy()
            trial[members] = members[0]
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
    return _edges_closed(sizes, indices, len(target))


def _merged_where_closed(solid, number):
    """(V,) where welded_as_stored moves each vertex of the closed ``solid``: each group of vertices (``number``
    (V,): their connected-component labels, groups those of two or more) to its first member, group by group in
    label order, where the solid stays closed (_loops_closed_at on the faces through the group alone: a merge
    changes only those). Plain Python lists: a group touches a few small faces, where numpy's overhead per call
    came to 0.2 ms a group (1.4 s of a torus 100×100 → UV sphere frame's 6,416 groups). A group through no face
    is merged as the whole-mesh test would (nothing can break)."""
    sizes = solid.face_sizes.astype(np.int64)
    starts = (np.cumsum(sizes) - sizes).tolist()
    sizes_list, indices = sizes.tolist(), solid.face_indices.tolist()
    counts = np.bincount(number)
    corner_group = number[solid.face_indices]
    in_group = counts[corner_group] > 1
    owner = np.repeat(np.arange(len(sizes), dtype=np.int64), sizes)
    pairs = np.unique(corner_group[in_group] * np.int64(len(sizes)) + owner[in_group])  # (group, face), sorted
    groups = np.flatnonzero(counts > 1)  # each one's faces: pairs[first:last]
    first, last = (np.searchsorted(pairs // len(sizes), groups, side=side).tolist() for side in ("left", "right"))
    faces = (pairs % len(sizes)).tolist()
    order = np.argsort(number, kind="stable").tolist()  # the members of each group, ascending
    begins, ends = (np.cumsum(counts) - counts).tolist(), np.cumsum(counts).tolist()
    target = list(range(len(number)))
    for group, lo, hi in zip(groups.tolist(), first, last):
        check_cancelled()
        members = order[begins[group]:ends[group]]
        merged, inside = members[0], set(members)
        loops = [[merged if v in inside else target[v] for v in indices[starts[f]:starts[f] + sizes_list[f]]]
                 for f in faces[lo:hi]]
        if _loops_closed_at(loops, merged):
            for v in members:
                target[v] = merged
    return np.asarray(target, dtype=np.int64)


def _closed_around(solid, target, faces, merged):
    """_closed(solid, target) for a solid that was closed before one group of vertices moved to ``merged``, from
    ``faces`` alone (those through the group's vertices): _loops_closed_at of those faces moved by ``target``."""
    sizes = solid.face_sizes.astype(np.int64)
    starts = np.cumsum(sizes) - sizes
    moved = np.asarray(target)[solid.face_indices]
    return _loops_closed_at([moved[starts[f]:starts[f] + sizes[f]].tolist() for f in faces], merged)


def _loops_closed_at(loops, at):
    """Whether faces ``loops`` (lists of vertex numbers) of a solid that was closed before its vertices moved
    to ``at`` still close there. Edges away from ``at`` are as they were, with their twins, and a face left with
    fewer than three corners (runs of equal corners squeezed) had only edges at ``at``; so: each directed edge at
    ``at`` once and with its twin, and no face twice through a vertex."""
    edges = set()
    for loop in loops:
        kept = [v for v, w in zip(loop, loop[1:] + loop[:1]) if v != w]
        if len(kept) < 3:
            continue
        if len(set(kept)) < len(kept):
            return False
        for edge in zip(kept, kept[1:] + kept[:1]):
            if at in edge:
                if edge in edges:
                    return False
                edges.add(edge)
    return all((b, a) in edges for a, b in edges)


def _edges_closed(sizes, indices, count):
    """Faces ``sizes`` over vertices ``indices`` (of ``count``): every directed edge once and with its twin, and no
    face twice through a vertex. (Edges once each: their twins are too, and then all twins are there exactly when
    the two sorted lists are equal.)"""
    count = np.int64(count)
    following = indices[next_loop(sizes)]
    codes, twins = np.sort(indices * count + following), np.sort(following * count + indices)
    at_faces = np.sort(np.repeat(np.arange(len(sizes), dtype=np.int64), sizes) * count + indices)
    return not (codes[1:] == codes[:-1]).any() and np.array_equal(codes, twins) and not (
        at_faces[1:] == at_faces[:-1]).any()


# --- The exact solid of a general family of k shapes: Bézier PIPs, patches, sequences (#12) ----------------------
#
# Σ wᵢ·Aᵢ is folded into pair sums, S₁ = A₁ and S_{j+1} = (1-s)·S_j ⊕ s·A_{j+1} with s = w_{j+1} / (w₁+…+w_{j+1})
# over the shapes of non-zero weight, each step pipcore.general_boundary of the general PIP of (S_j, A_{j+1})
# (pipcore.interpolate and the convex boundary when both are convex). Every step is exact, but S_j is rounded to
# doubles before the next one, so the result is exact up to that rounding (1e-16 of the size per step). Its faces
# are then matched to the family's (match_family_faces) for their looks.

#: Of the size: how far a solid face's interior point may lie off a family face's plane at the weights and still
#: be in it (solid points are exact points rounded once per step, 1e-16; a family face bent by float32 rounding,
#: ~1e-8 off its plane, is still where the face is); and the sine of the angle their normals may differ by.
MATCH_TOLERANCE = 1e-6


@dataclass
class Matched:
    """What match_family_faces found: face_origins (F,), corner_origins (L,), vertex_origins (V,), and fallbacks:
    how many faces had no coplanar family face holding their interior point (given the nearest parallel one)."""
    face_origins: np.ndarray
    corner_origins: np.ndarray
    vertex_origins: np.ndarray
    fallbacks: int


def combination_solid(family, weights, kernel_arguments=None, on_step=None):
    """Solid of the general family ``family`` (FamilyArrays of k shapes) at ``weights`` (k,), by pair sums (see
    above): for each part pair, its shapes rebuilt from the family (shape_faces), those of weight 0 skipped and
    those that are a point in that part added as a shift; one shape left is that shape itself (no kernel call).
    Its faces are matched to the family's (match_family_faces). ``kernel_arguments``: progress / cancel for every
    kernel call (pipcore.Cancelled); on_step(fraction) after every pair step. Raises ValueError
    (pipcore.GeometryError) when a step's solid cannot be made."""
    w = np.asarray(weights, dtype=np.float64)
    w = w / w.sum()
    solids = []
    for faces in _pair_faces(family):
        part, vertices = _subset(family, faces)
        solid = _part_combination(part, w, kernel_arguments or {}, on_step)
        if solid is not None:
            solids.append(_renumbered(solid, faces, vertices, family))
    return _concatenated(solids)


def _part_combination(part, w, kernel_arguments, on_step):
    """Solid of one part pair at weights ``w`` (summing to 1), or None when the part is a point there."""
    ids = vertex_ids(part)
    used = [c for c in np.flatnonzero(w > 0) if (part.face_dims[:, c] == 2).any()]
    points = [c for c in np.flatnonzero(w > 0) if c not in used]  # a part that grows from a point in shape c
    shift = sum((w[c] * part.controls[c][0] for c in points), np.zeros(3))
    if not used:
        return None
    total = w[used].sum()
    if len(used) == 1:  # that shape's own faces, their origins as they are (no kernel call, no matching)
        solid = end_solid(part, used[0], ids)
        solid.vertices = total * solid.vertices + shift
        return solid
    vertices, sizes, indices = _fold_in_some_order([shape_polyhedron(part, ids, c) for c in used], w[used],
                                                   kernel_arguments, on_step)
    vertices = total * vertices + shift  # Σ over used of (w / total)·A, scaled back; the points' shift
    found = match_family_faces(vertices, sizes, indices, part, w)
    return welded_as_stored(Solid(vertices=vertices, face_sizes=sizes, face_indices=indices,
                                  face_origins=found.face_origins, corner_origins=found.corner_origins,
                                  vertex_origins=found.vertex_origins))


#: How many orders of the shapes _fold_in_some_order tries. The sum does not depend on the order, but the kernel's
#: steps do: on float32 data (Blender's 12 × 6 torus, a cube and an icosphere as a Bézier PIP) a step fails to
#: close, or its rounded solid is refused as a Polyhedron (slivers 1e-17 wide, faces 1e-7 rad apart read as
#: crossing), now in one order, now in another, and a ulp of the weights decides (README, cpp/bench/
#: bench_apply_kshape.py: at t = 0.1 … 0.9 the given order alone closed about half, four orders 8 of 9, and 9 of 9
#: since the kernel's no-weld joining was fixed). A frame that fails in every order costs that many attempts
#: (seconds each) before the report.
ORDER_ATTEMPTS = 4


def _fold_in_some_order(shapes, weights, kernel_arguments, on_step):
    """fold_pair_sums of the shapes in the first of _orders that closes; the first order's error if none does."""
    first = None
    for order in _orders([_plainly_convex(shape) for shape in shapes]):
        try:
            return fold_pair_sums([shapes[i] for i in order], weights[order], kernel_arguments, on_step)
        except ValueError as exc:  # pipcore.GeometryError (pipcore.Cancelled is not one: it stops the search)
            first = first or exc
    raise first


def _orders(convex):
    """Up to ORDER_ATTEMPTS distinct orders of the shapes (``convex`` (n,) whether each is): the convex ones first
    (their sums exact and fast by the convex method, so one general step per non-convex shape only), the given
    order, its reverse, then the other permutations. Orders that differ only in their leading convex shapes are
    the same sum but not the same doubles (cube ⊕ icosphere at s and icosphere ⊕ cube at 1 - s round apart), and
    the next step can close on one and not the other, so they count as different."""
    n = len(convex)
    candidates = itertools.chain([sorted(range(n), key=lambda i: not convex[i]), list(range(n)),
                                  list(range(n))[::-1]], (list(p) for p in itertools.permutations(range(n))))
    orders = []
    for order in candidates:
        if order not in orders:
            orders.append(order)
        if len(orders) == ORDER_ATTEMPTS:
            break
    return orders


def fold_pair_sums(shapes, weights, kernel_arguments=None, on_step=None):
    """(vertices (V,3), face_sizes (F,), face_indices) of Σ wᵢ·shapesᵢ / Σ wᵢ (pipcore.Polyhedron each, weights
    > 0, two or more): len(shapes) - 1 pair steps, each the exact boundary (pipcore.general_boundary, or the convex
    PIP's boundary when both are convex) of the previous step's solid, rounded to doubles and made a Polyhedron
    (coplanar tolerance 0), and the next shape. Seconds per step for hundreds of faces, like general_boundary."""
    pc, arguments = native(), kernel_arguments or {}
    current, total = shapes[0], float(weights[0])
    for j, (shape, weight) in enumerate(zip(shapes[1:], weights[1:])):
        total += float(weight)
        s = float(weight) / total
        if _plainly_convex(current) and _plainly_convex(shape):
            found = pc.interpolate(current, shape, method="convex", **arguments).boundary(s)
        else:
            pip = pc.interpolate(current, shape, method="general", **arguments)
            found = pc.general_boundary(current, shape, pip, s, **arguments)
        arrays = (np.asarray(found.vertices, dtype=np.float64), np.asarray(found.face_sizes, dtype=np.int64),
                  np.asarray(found.face_indices, dtype=np.int64))
        if on_step is not None:
            on_step((j + 1) / (len(shapes) - 1))
        if j + 2 < len(shapes):
            vertices, sizes, indices = arrays
            current = pc.Polyhedron.from_arrays(vertices, sizes.astype(np.int32), indices.astype(np.int32),
                                                coplanar_tolerance=0.0)
    return arrays


def _plainly_convex(polyhedron):
    """Convex as it is (not only up to float32 rounding, where the convex method would take the hull)."""
    return polyhedron.is_convex and not polyhedron.replaced_by_hull


def match_family_faces(vertices, face_sizes, face_indices, family, weights):
    """Matched origins of the solid (vertices (V,3), face_sizes, face_indices) made from ``family`` at
    ``weights`` (k,), by pipcore.match_family_faces (in threads, GIL released; cpp/include/pip/face_match.hpp
    states the rule): each face takes the family face parallel to it (MATCH_TOLERANCE) that holds an interior
    point of it best, a face that finds none the nearest parallel one (counted in fallbacks); each corner its family
    face's nearest corner, each vertex the family vertex there (within ON_EDGE_TOLERANCE of the size) or -1.
    ValueError for arrays of wrong shapes or indices out of range."""
    faces, corners, vertex_origins, fallbacks = native().match_family_faces(
        vertices, face_sizes, face_indices, positions_at(family, np.asarray(weights, dtype=np.float64)),
        family.face_sizes, family.face_indices, family.face_dims, match_tolerance=MATCH_TOLERANCE,
        on_edge_tolerance=ON_EDGE_TOLERANCE)
    return Matched(face_origins=faces.astype(np.int64), corner_origins=corners.astype(np.int64),
                   vertex_origins=vertex_origins.astype(np.int64), fallbacks=int(fallbacks))


#: Corners within this angle of straight (or whose vertex is within float32 rounding of the line through its
#: neighbours) are cut away by in_convex_pieces.
STRAIGHT_ANGLE = 1e-5


def in_convex_pieces(solid):
    """``solid`` (Solid) with every face that has a straight corner cut along diagonals into convex pieces without
    one (pipcore.convex_pieces), each piece with its face's origin and its corners' origins; the same solid when
    no face has one. A face of an exact solid keeps a corner on its straight side where a neighbour's vertex is
    (so the mesh is closed), and Blender's tessellation of such an n-gon makes zero-area triangles, which its
    viewport shades as black pixels (Workbench X-ray, #12): pieces without straight corners tessellate into
    triangles of area. The diagonals lie on no family edge (no seam or sharp flag, edges_on_family_edges)."""
    split, sizes, corners, owners = native().convex_pieces(solid.vertices, solid.face_sizes, solid.face_indices,
                                                           STRAIGHT_ANGLE)
    if not split:
        return solid
    return replace(solid, face_sizes=sizes.astype(np.int64), face_indices=np.asarray(solid.face_indices)[corners],
                   face_origins=solid.face_origins[owners], corner_origins=solid.corner_origins[corners])
