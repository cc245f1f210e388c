"""Volume integrals, loose parts and sizes of closed polygon meshes given as MeshArrays (no bpy)."""
import numpy as np

from .interpolate import MeshArrays, native


def triangles(mesh):
    """(T,3,3) float64 corner positions of the fan triangulation of every polygon of ``mesh``."""
    starts = np.cumsum(mesh.face_sizes) - mesh.face_sizes
    firsts = np.repeat(starts, mesh.face_sizes - 2)
    steps = np.concatenate([np.arange(1, n - 1) for n in mesh.face_sizes]) if len(starts) else np.zeros(0, int)
    corners = np.stack([firsts, firsts + steps, firsts + steps + 1], axis=1)
    return mesh.vertices[mesh.face_indices[corners]]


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


def _next_loop(face_sizes):
    """Index of the loop that follows each loop in its polygon (cyclically)."""
    starts = np.repeat(np.cumsum(face_sizes) - face_sizes, face_sizes)
    local = np.arange(int(face_sizes.sum())) - starts
    return starts + (local + 1) % np.repeat(face_sizes, face_sizes)


def _subset(mesh, face_part, vertex_part, k):
    """Part ``k``'s polygons with its vertices renumbered in their order; (MeshArrays, polygon ids)."""
    face_mask = face_part == k
    used = np.flatnonzero(vertex_part == k)
    remap = np.full(len(mesh.vertices), -1, dtype=np.int32)
    remap[used] = np.arange(len(used), dtype=np.int32)
    loops = np.repeat(face_mask, mesh.face_sizes)
    part = MeshArrays(vertices=mesh.vertices[used], face_sizes=mesh.face_sizes[face_mask],
                      face_indices=remap[mesh.face_indices[loops]])
    return part, np.flatnonzero(face_mask)


def part_size(mesh):
    """A length for pairing parts: the cube root of the part's volume (its bounding-box diagonal if flat)."""
    vol = abs(volume(mesh))
    return vol ** (1.0 / 3.0) if vol > 0 else float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))


def transformed(mesh, matrix):
    """``mesh`` with its vertices mapped by the 4×4 affine ``matrix`` (a rotation and translation)."""
    vertices = mesh.vertices @ matrix[:3, :3].T + matrix[:3, 3]
    return MeshArrays(vertices=vertices, face_sizes=mesh.face_sizes, face_indices=mesh.face_indices)


def split_nonplanar(mesh, angle):
    """(mesh', polygon ids (F',)): polygons of ``mesh`` that are not planar within ``angle`` radians are
    fan-triangulated; polygon ids give the polygon of ``mesh`` each polygon of mesh' comes from.

    A non-planar quad (a vertex of a cube dragged outward) is not a face of any polyhedron; given whole,
    a PIP would treat it as one flat face. ``angle`` should be the core's coplanar tolerance, so the
    triangles are not merged back. Cost O(loops).
    """
    tri = triangles(mesh)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    owner = np.repeat(np.arange(len(mesh.face_sizes)), mesh.face_sizes - 2)
    polygon_normals = np.zeros((len(mesh.face_sizes), 3))
    np.add.at(polygon_normals, owner, normals)
    unit = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    reference = polygon_normals / np.maximum(np.linalg.norm(polygon_normals, axis=1, keepdims=True), 1e-300)
    cosine = np.einsum("ij,ij->i", unit, reference[owner])
    bent = np.zeros(len(mesh.face_sizes), dtype=bool)
    np.logical_or.at(bent, owner, (cosine < np.cos(angle)) & (np.linalg.norm(normals, axis=1) > 0))
    if not bent.any():
        return mesh, np.arange(len(mesh.face_sizes))
    return _fan_split(mesh, bent)


def _convex_apex(points):
    """The first corner from which the fan of the (n,3) polygon ``points`` folds convexly (outward), else 0.

    Fan triangles (0,i,i+1) and (0,i+1,i+2) fold convexly when corner i+2 lies below the first one's
    plane. For a bent quad exactly one of its two diagonals does; a convex solid needs that one.
    """
    n = len(points)
    for apex in range(n):
        p = np.roll(points, -apex, axis=0)
        normals = np.cross(p[1:-1] - p[0], p[2:] - p[0])
        heights = np.einsum("ij,ij->i", normals[:-1], p[3:] - p[0])
        if np.all(heights <= 0):
            return apex
    return 0


def _fan_split(mesh, bent):
    """``mesh`` with the polygons marked ``bent`` replaced by their fan triangles; (mesh', polygon ids)."""
    starts = np.cumsum(mesh.face_sizes) - mesh.face_sizes
    sizes, indices, ids = [], [], []
    for face, (start, size) in enumerate(zip(starts, mesh.face_sizes)):
        loop = mesh.face_indices[start:start + size]
        if bent[face]:
            loop = np.roll(loop, -_convex_apex(mesh.vertices[loop]))
        pieces = [loop[[0, i, i + 1]] for i in range(1, size - 1)] if bent[face] else [loop]
        for piece in pieces:
            sizes.append(len(piece))
            indices.append(piece)
            ids.append(face)
    split = MeshArrays(vertices=mesh.vertices, face_sizes=np.array(sizes, dtype=np.int32),
                       face_indices=np.concatenate(indices).astype(np.int32))
    return split, np.array(ids)
