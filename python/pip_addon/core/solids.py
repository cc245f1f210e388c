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


def part_size(mesh):
    """A length for pairing parts: the cube root of the part's volume (its bounding-box diagonal if flat)."""
    vol = abs(volume(mesh))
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
    its bent polygons itself. ``angle`` should be pipcore.COPLANAR_TOLERANCE. Cost O(loops).
    """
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
    normals = np.add.reduceat(np.cross(relative, relative[next_loop(mesh.face_sizes)]), starts, axis=0)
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
