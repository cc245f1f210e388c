"""Volume integrals, loose parts and sizes of closed polygon meshes given as MeshArrays (no bpy)."""
import dataclasses

import numpy as np

from .interpolate import MeshArrays, native


def _loops(mesh):
    """The three arrays of ``mesh`` as pipcore's measures take them."""
    return mesh.vertices, mesh.face_sizes, mesh.face_indices


def moments(mesh):
    """(volume, centroid (3,), covariance (3,3)) of the solid bounded by ``mesh`` (outward, closed).

    pipcore.mesh_moments: exact volume integrals over the signed tetrahedra of each polygon's fan and the vertex
    mean, in one pass over the loops (volume 0: the vertex mean and a zero covariance).
    """
    return native().mesh_moments(*_loops(mesh))


def volume(mesh):
    """Signed volume enclosed by ``mesh`` (positive for outward windings)."""
    return moments(mesh)[0]


def split_parts(mesh):
    """The loose parts of ``mesh`` (vertex-connected polygon sets): a list of (MeshArrays, polygon ids).

    polygon ids (P,) are the part's polygons' indices in ``mesh``. Parts are ordered by their lowest vertex
    index, so the numbering is stable for an unchanged mesh (pipcore.mesh_parts).
    """
    if len(mesh.vertices) == 0 or len(mesh.face_sizes) == 0:
        return []
    count, face_part, vertex_part = native().mesh_parts(*_loops(mesh))
    if count == 1 and vertex_part.min() == 0:  # one part using every vertex: the mesh itself
        return [(mesh, np.arange(len(mesh.face_sizes)))]
    return [_subset(mesh, face_part, vertex_part, k) for k in range(count)]


def next_loop(face_sizes):
    """Index of the loop that follows each loop in its polygon (cyclically)."""
    starts = np.repeat(np.cumsum(face_sizes) - face_sizes, face_sizes)
    local = np.arange(int(face_sizes.sum())) - starts
    return starts + (local + 1) % np.repeat(face_sizes, face_sizes)


def newell_sums(vertices, face_sizes, face_indices):
    """(F,3) each polygon's Newell sum Σ pᵢ × pᵢ₊₁: along its normal, twice its (projected) area long."""
    sizes = np.asarray(face_sizes, dtype=np.int64)
    indices = np.asarray(face_indices, dtype=np.int64)
    if not len(sizes):
        return np.zeros((0, 3))
    starts = np.cumsum(sizes) - sizes
    return np.add.reduceat(np.cross(vertices[indices], vertices[indices[next_loop(sizes)]]), starts, axis=0)


def in_canonical_order(mesh):
    """``mesh`` with its polygons in an order that depends on the polygons alone, not on the order they came in;
    its polygon_ids give the polygon of ``mesh`` each one is.

    Blender's UV sphere (3.4 and 4.3) has the same vertices and polygons but the polygons in another order in
    every Blender process, and every sum, weld and choice after this reads the polygons in order, so the same
    scene gave a PIP in another order and a slightly different exact solid (#12). Sorted by each polygon's
    lowest vertex, then the corners after and before it there: an oriented mesh has one polygon per directed
    edge, so only duplicated polygons tie, and those keep their order (np.lexsort is stable). The loops of a
    polygon are not turned; the tessellation follows its polygons. With a polygon of fewer than three corners
    the mesh stays as it is, so pipcore's error names that polygon by its place. O(loops + F log F).
    """
    sizes = np.asarray(mesh.face_sizes, dtype=np.int64)
    count = len(sizes)
    ids = np.arange(count) if mesh.polygon_ids is None else mesh.polygon_ids
    if count < 2 or (sizes < 3).any():
        return dataclasses.replace(mesh, polygon_ids=ids)
    order = np.lexsort(lowest_first(sizes, mesh.face_indices)[1].T[::-1])
    loops = _loops_of(sizes, order)
    triangles, owners = mesh.triangles, mesh.triangle_polygons
    if triangles is not None:
        rank = np.empty(count, dtype=np.int32)
        rank[order] = np.arange(count, dtype=np.int32)
        moved = np.argsort(rank[owners], kind="stable")
        triangles, owners = triangles[moved], rank[owners[moved]]
    return dataclasses.replace(mesh, face_sizes=mesh.face_sizes[order], face_indices=mesh.face_indices[loops],
                               triangles=triangles, triangle_polygons=owners, polygon_ids=ids[order])


def lowest_first(face_sizes, face_indices):
    """(loops (L,), keys (F,4)): every polygon's loops turned to start at its lowest vertex, and the polygon's
    sort key (that vertex, the corners after and before it, its size: in_canonical_order's). Sizes >= 1."""
    sizes = np.asarray(face_sizes, dtype=np.int64)
    indices = np.asarray(face_indices)
    count = len(sizes)
    starts = np.cumsum(sizes) - sizes
    owner = np.repeat(np.arange(count), sizes)
    lowest = np.minimum.reduceat(indices, starts) if count else np.zeros(0, dtype=indices.dtype)
    at_lowest = np.flatnonzero(indices == lowest[owner])  # a polygon's loops at its lowest vertex, in order
    local = at_lowest[np.searchsorted(owner[at_lowest], np.arange(count))] - starts
    turned = indices[starts[owner] + (np.arange(len(indices)) - starts[owner] + local[owner]) % sizes[owner]]
    after, before = indices[starts + (local + 1) % sizes], indices[starts + (local - 1) % sizes]
    return turned, np.stack([lowest, after, before, sizes], axis=1)


def renumbering(ours, theirs):
    """(vertex of each of ours (M,), polygon of ours behind each of theirs (F,)) when the meshes ``ours`` and
    ``theirs`` (each (rows (M,d) per vertex, face_sizes, face_indices)) are the same up to the numbering of their
    vertices and polygons and the corner each polygon starts at; None otherwise, or when two vertices have the
    same rows or two polygons the same key (no single renumbering). O(M d log M + loops + F log F)."""
    (rows, sizes, indices), (their_rows, their_sizes, their_indices) = ours, theirs
    if (rows.shape != their_rows.shape or len(sizes) != len(their_sizes) or len(indices) != len(their_indices)
            or (np.asarray(sizes) < 1).any() or (np.asarray(their_sizes) < 1).any()):
        return None
    mine, yours = np.lexsort(rows.T[::-1]), np.lexsort(their_rows.T[::-1])
    if not np.array_equal(rows[mine], their_rows[yours]) or (rows[mine][1:] == rows[mine][:-1]).all(axis=1).any():
        return None
    vertex = np.empty(len(rows), dtype=np.int64)
    vertex[mine] = yours
    turned, keys = lowest_first(sizes, vertex[np.asarray(indices)])
    their_turned, their_keys = lowest_first(their_sizes, their_indices)
    order, their_order = np.lexsort(keys.T[::-1]), np.lexsort(their_keys.T[::-1])
    if (not np.array_equal(keys[order], their_keys[their_order])
            or (keys[order][1:] == keys[order][:-1]).all(axis=1).any()):
        return None
    polygon = np.empty(len(sizes), dtype=np.int64)
    polygon[their_order] = order
    if not np.array_equal(turned[_loops_of(sizes, polygon)], their_turned):
        return None
    return vertex, polygon


def _loops_of(face_sizes, order):
    """The loops of the polygons ``order`` (indices into face_sizes), one polygon after another."""
    sizes = np.asarray(face_sizes, dtype=np.int64)
    starts = np.cumsum(sizes) - sizes
    return np.repeat(starts[order] - (np.cumsum(sizes[order]) - sizes[order]), sizes[order]) + np.arange(
        int(sizes[order].sum()))


def _subset(mesh, face_part, vertex_part, k):
    """Part ``k``'s polygons with its vertices renumbered in their order; (MeshArrays, polygon ids)."""
    face_mask = face_part == k
    used = np.flatnonzero(vertex_part == k)
    remap = np.full(len(mesh.vertices), -1, dtype=np.int32)
    remap[used] = np.arange(len(used), dtype=np.int32)
    loops = np.repeat(face_mask, mesh.face_sizes)
    triangles = owners = None
    if mesh.triangles is not None:
        inside = face_mask[mesh.triangle_polygons]
        triangles = remap[mesh.triangles[inside]]
        owners = (np.cumsum(face_mask) - 1)[mesh.triangle_polygons[inside]].astype(np.int32)
    numbers = used if mesh.vertex_ids is None else mesh.vertex_ids[used]
    part = MeshArrays(vertices=mesh.vertices[used], face_sizes=mesh.face_sizes[face_mask],
                      face_indices=remap[mesh.face_indices[loops]], triangles=triangles, triangle_polygons=owners,
                      vertex_ids=numbers)
    return part, np.flatnonzero(face_mask)


def cancel_opposite_faces(mesh):
    """(mesh', polygon ids): ``mesh`` without the pairs of polygons that have the same vertices in opposite
    order; polygon ids give the polygon of ``mesh`` each remaining one is.

    Such a pair is a wall inside the solid with nothing on either side of it, such as the faces where an
    Array modifier with Merge glues copies together, or two cubes joined face to face: the solid is the union
    and the wall is not part of its boundary. Vertices kept as they are. The pairs come from
    pipcore.opposite_faces (a hash table of cycles): O(loops).
    """
    count = len(mesh.face_sizes)
    if count < 2:
        return mesh, np.arange(count)
    dropped = native().opposite_faces(*_loops(mesh))
    if not dropped.any():
        return mesh, np.arange(count)
    kept = np.flatnonzero(~dropped)
    loops = mesh.face_indices
    loop_kept = ~dropped[np.repeat(np.arange(count), mesh.face_sizes)]
    triangles = owners = None
    if mesh.triangles is not None:
        inside = ~dropped[mesh.triangle_polygons]
        triangles = mesh.triangles[inside]
        owners = (np.cumsum(~dropped) - 1)[mesh.triangle_polygons[inside]].astype(np.int32)
    return dataclasses.replace(mesh, face_sizes=mesh.face_sizes[kept], face_indices=loops[loop_kept],
                               triangles=triangles, triangle_polygons=owners), kept


def part_size(mesh, signed_volume=None):
    """A length for pairing parts: the cube root of the part's volume (its bounding-box diagonal if flat);
    ``signed_volume``: volume(mesh) when the caller has it."""
    vol = abs(volume(mesh) if signed_volume is None else signed_volume)
    return vol ** (1.0 / 3.0) if vol > 0 else float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))


def transformed(mesh, matrix):
    """``mesh`` with its vertices mapped by the 4×4 affine ``matrix`` (a rotation and translation)."""
    vertices = mesh.vertices @ matrix[:3, :3].T + matrix[:3, 3]
    return dataclasses.replace(mesh, vertices=vertices)


def split_bent(mesh, angle):
    """(mesh', polygon ids (F',)): the polygons of ``mesh`` that are bent beyond ``angle`` radians replaced by
    the triangles ``mesh.triangles`` gives them; polygon ids give the polygon of ``mesh`` each one comes from.

    A bent polygon (a vertex of a cube dragged, a Displace modifier) is no face of a polyhedron: the solid is
    the one its tessellation bounds, and Blender draws it with its loop_triangles, which may fold either way.
    Bent means as in pipcore: a corner lies off the polygon's Newell plane by more than sin(angle) times the
    polygon's size, so polygons within the tolerance stay whole (pipcore merges those back anyway), and a flat
    concave polygon is never cut. Without ``mesh.triangles`` the mesh is returned as it is and pipcore splits
    its bent polygons itself. ``angle`` should be pipcore.COPLANAR_TOLERANCE. pipcore.split_bent: one pass in
    C++, O(loops + triangles) (#13).
    """
    if mesh.triangles is None or not len(mesh.face_sizes) or not (mesh.face_sizes > 3).any():
        return mesh, np.arange(len(mesh.face_sizes))  # a triangle is never bent (an icosphere's every face)
    bent, sizes, indices, owners, triangle_polygons = native().split_bent(
        mesh.vertices, mesh.face_sizes, mesh.face_indices, mesh.triangles, mesh.triangle_polygons, angle)
    if not bent:
        return mesh, np.arange(len(mesh.face_sizes))
    whole = triangle_polygons >= 0
    split = MeshArrays(vertices=mesh.vertices, face_sizes=sizes, face_indices=indices,
                       triangles=mesh.triangles[whole], triangle_polygons=triangle_polygons[whole],
                       vertex_ids=mesh.vertex_ids)
    return split, owners
