"""The add-on's measures as numpy and scipy computed them before they moved into pipcore (issue #13): the
reference the C++ measures (pipcore.mesh_moments, mesh_parts, gauss_arc_length, split_bent) are tested against,
kept verbatim (test_measures.py, test_split_bent.py). Vectorised numpy over fan triangles and loops; scipy's
connected components.
"""
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from pip_addon.core.interpolate import MeshArrays


def triangles(mesh):
    """(T,3,3) float64 corner positions of the fan triangulation of every polygon of ``mesh``."""
    starts = np.cumsum(mesh.face_sizes) - mesh.face_sizes
    firsts = np.repeat(starts, mesh.face_sizes - 2)
    steps = np.concatenate([np.arange(1, n - 1) for n in mesh.face_sizes]) if len(starts) else np.zeros(0, int)
    corners = np.stack([firsts, firsts + steps, firsts + steps + 1], axis=1)
    return mesh.vertices[mesh.face_indices[corners]]


def moments(mesh):
    """(volume, centroid (3,), covariance (3,3)) of the solid bounded by ``mesh`` (outward, closed).

    Exact volume integrals over signed tetrahedra from a reference point (the vertex mean, to keep the
    products small): ∫x xᵀ over a tetrahedron with corners v_i is |T|/20·(Σ v_i v_iᵀ + (Σ v_i)(Σ v_i)ᵀ).
    """
    origin = mesh.vertices.mean(axis=0)
    tri = triangles(mesh) - origin
    det = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2]))
    volume = det.sum() / 6.0
    if abs(volume) < 1e-300:
        return 0.0, origin, np.zeros((3, 3))
    total = tri.sum(axis=1)  # the fourth corner is the origin
    first = (det[:, None] * total).sum(axis=0) / 24.0
    second = np.einsum("t,tki,tkj->ij", det, tri, tri) + np.einsum("t,ti,tj->ij", det, total, total)
    second /= 120.0
    centroid = first / volume
    covariance = second / volume - np.outer(centroid, centroid)
    return volume, centroid + origin, covariance


def split_parts(mesh):
    """The loose parts of ``mesh`` (vertex-connected polygon sets): a list of (MeshArrays, polygon ids).

    polygon ids (P,) are the part's polygons' indices in ``mesh``. Parts are ordered by their lowest vertex
    index, so the numbering is stable for an unchanged mesh.
    """
    n = len(mesh.vertices)
    if n == 0 or len(mesh.face_sizes) == 0:
        return []
    face_of_loop = np.repeat(np.arange(len(mesh.face_sizes)), mesh.face_sizes)
    nxt = _next_loop(mesh.face_sizes)
    graph = coo_matrix((np.ones(len(nxt)), (mesh.face_indices, mesh.face_indices[nxt])), shape=(n, n))
    count, labels = connected_components(graph, directed=False)
    face_labels = labels[mesh.face_indices[np.cumsum(mesh.face_sizes) - mesh.face_sizes]]
    order = np.argsort([np.flatnonzero(labels == k).min() for k in range(count)])
    return [_subset(mesh, face_labels == k, face_of_loop) for k in order if np.any(face_labels == k)]


def _next_loop(face_sizes):
    """Index of the loop that follows each loop in its polygon (cyclically)."""
    starts = np.repeat(np.cumsum(face_sizes) - face_sizes, face_sizes)
    local = np.arange(int(face_sizes.sum())) - starts
    return starts + (local + 1) % np.repeat(face_sizes, face_sizes)


def _subset(mesh, face_mask, face_of_loop):
    """The polygons selected by ``face_mask`` with their vertices renumbered; keeps ``polygon_ids``."""
    loops = face_mask[face_of_loop]
    used = np.unique(mesh.face_indices[loops])
    remap = np.full(len(mesh.vertices), -1, dtype=np.int32)
    remap[used] = np.arange(len(used), dtype=np.int32)
    part = MeshArrays(vertices=mesh.vertices[used], face_sizes=mesh.face_sizes[face_mask],
                      face_indices=remap[mesh.face_indices[loops]])
    return part, np.flatnonzero(face_mask)


def polygon_normals(mesh):
    """(F,3) unit normals of the polygons of ``mesh`` by Newell's formula (zero for degenerate polygons)."""
    p = mesh.vertices[mesh.face_indices]
    q = mesh.vertices[mesh.face_indices[_next_loop(mesh.face_sizes)]]
    face_of_loop = np.repeat(np.arange(len(mesh.face_sizes)), mesh.face_sizes)
    normals = np.zeros((len(mesh.face_sizes), 3))
    np.add.at(normals, face_of_loop, np.cross(p, q))
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)


def gauss_arc_length(mesh):
    """Σ over edges of the exterior dihedral angle (radians): the total length of the Gauss-map arcs."""
    normals = polygon_normals(mesh)
    nxt = _next_loop(mesh.face_sizes)
    u, v = mesh.face_indices, mesh.face_indices[nxt]
    face_of_loop = np.repeat(np.arange(len(mesh.face_sizes)), mesh.face_sizes)
    n = max(len(mesh.vertices), 1)
    forward = u.astype(np.int64) * n + v
    backward = v.astype(np.int64) * n + u
    order = np.argsort(forward)
    at = np.clip(np.searchsorted(forward[order], backward), 0, len(order) - 1)
    twin = order[at]
    matched = (forward[twin] == backward) & (u < v)  # each undirected edge once, open edges skipped
    cosines = np.einsum("ij,ij->i", normals[face_of_loop[matched]], normals[face_of_loop[twin[matched]]])
    return float(np.arccos(np.clip(cosines, -1.0, 1.0)).sum())


def edge_faces(poly):
    """(E,) one conditioned face next to each edge of ``poly`` (the face that uses it in either direction)."""
    sizes, indices = np.asarray(poly.face_sizes), np.asarray(poly.face_indices)
    starts = np.repeat(np.cumsum(sizes) - sizes, sizes)
    following = starts + (np.arange(len(indices)) - starts + 1) % np.repeat(sizes, sizes)
    n = max(poly.num_vertices, 1)
    loop_keys = np.minimum(indices, indices[following]).astype(np.int64) * n + np.maximum(
        indices, indices[following])
    edges = np.asarray(poly.edges, dtype=np.int64).reshape(-1, 2)
    edge_keys = edges.min(axis=1) * n + edges.max(axis=1)
    order = np.argsort(loop_keys, kind="stable")
    found = order[np.searchsorted(loop_keys[order], edge_keys)]
    return np.repeat(np.arange(len(sizes)), sizes)[found].astype(np.int32)


def split_bent(mesh, angle):
    """The numpy split that pipcore.split_bent replaced (#13), kept as test_split_bent's reference; what it
    returns and what "bent" means: core.solids.split_bent."""
    if mesh.triangles is None or not len(mesh.face_sizes):
        return mesh, np.arange(len(mesh.face_sizes))
    bent = _bent(mesh, np.sin(max(angle, 1e-12)))
    if not bent.any():
        return mesh, np.arange(len(mesh.face_sizes))
    whole = np.flatnonzero(~bent)
    cut = bent[mesh.triangle_polygons]
    # every polygon kept whole or as its triangles, in polygon order
    owners = np.concatenate([whole, mesh.triangle_polygons[cut]])
    sizes = np.concatenate([mesh.face_sizes[whole], np.full(int(cut.sum()), 3, dtype=np.int32)])
    starts = np.cumsum(mesh.face_sizes) - mesh.face_sizes
    loops = np.concatenate([mesh.face_indices, mesh.triangles[cut].ravel()])
    firsts = np.concatenate([starts[whole], len(mesh.face_indices) + 3 * np.arange(int(cut.sum()))])
    order = np.argsort(owners, kind="stable")
    sizes, firsts = sizes[order], firsts[order]
    gather = np.repeat(firsts - (np.cumsum(sizes) - sizes), sizes) + np.arange(int(sizes.sum()))
    kept = ~cut
    split = MeshArrays(vertices=mesh.vertices, face_sizes=sizes.astype(np.int32),
                       face_indices=loops[gather].astype(np.int32),
                       triangles=mesh.triangles[kept], vertex_ids=mesh.vertex_ids,
                       triangle_polygons=_renumbered(owners[order], mesh.triangle_polygons[kept]))
    return split, owners[order]


def _bent(mesh, sin_tolerance):
    """(F,) bool: polygons with a corner off their Newell plane by more than sin_tolerance times their size
    (their largest distance from their first corner), pipcore's own test."""
    if not (mesh.face_sizes > 3).any():  # a triangle is never bent (an icosphere's every face)
        return np.zeros(len(mesh.face_sizes), dtype=bool)
    starts = np.cumsum(mesh.face_sizes) - mesh.face_sizes
    owner = np.repeat(np.arange(len(mesh.face_sizes)), mesh.face_sizes)
    relative = mesh.vertices[mesh.face_indices] - mesh.vertices[mesh.face_indices[starts]][owner]
    normals = np.add.reduceat(np.cross(relative, relative[_next_loop(mesh.face_sizes)]), starts, axis=0)
    length = np.linalg.norm(normals, axis=1)
    unit = normals / np.where(length > 0, length, 1.0)[:, None]
    off = np.maximum.reduceat(np.abs(np.einsum("ij,ij->i", relative, unit[owner])), starts)
    size = np.maximum.reduceat(np.linalg.norm(relative, axis=1), starts)
    return (mesh.face_sizes > 3) & (length > 0) & (off > sin_tolerance * size)


def _renumbered(owners, polygons):
    """The new index of each polygon of ``polygons`` that stays whole, given the owner of every new polygon."""
    first = np.full(int(owners.max()) + 1 if len(owners) else 0, -1)
    first[owners[::-1]] = np.arange(len(owners))[::-1]
    return first[polygons].astype(np.int32)
