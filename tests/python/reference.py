"""Independent references for convex PIPs: Qhull (scipy.spatial.ConvexHull) on all pairwise vertex sums.

Qhull returns a triangulated hull ("Qt"): a polygonal face of C(t) comes back as several simplices with the
same plane. ``merged_hull`` groups them back into faces and counts the true corners, so its face and vertex
counts can be compared with a polygonal mesh. Nothing here calls pipcore.
"""
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull

#: Angle (radians) under which two neighbouring Qhull simplices count as one face. For exact float64 input
#: the simplices of one face agree to ~1e-13 rad (rounding of the sums, divided by a face size >= 1e-3 of
#: the diagonal), while the smallest dihedral angle between true faces in the test sums is ~2.5e-4 rad
#: (icosphere(3) ⊕ rotated UV sphere 24×12). 1e-7 rad sits between the two with >3 decades of margin each side.
EXACT_ANGLE_TOL = 1e-7

#: For inputs rounded to float32 (relative error 6e-8) a "planar" quad is only planar up to ~1e-7 rad, and
#: pipcore merges faces within COPLANAR_TOLERANCE (2e-5 rad); 1e-4 rad covers both. It is used only for
#: float32 cubes and boxes, whose sums have dihedral angles > 0.1 rad.
FLOAT32_ANGLE_TOL = 1e-4

#: Distance (fraction of the bounding-box diagonal) under which a point counts as lying on a plane:
#: float64 rounding of a sum of coordinates of size ~1 is ~1e-16, so 1e-9 is generous and still far below
#: any real vertex-to-plane distance in the test shapes.
EXACT_DIST_TOL = 1e-9
#: The same for float32-rounded inputs (noise 6e-8 relative): 1e-6.
FLOAT32_DIST_TOL = 1e-6


def diagonal(points):
    p = np.asarray(points, dtype=np.float64)
    return float(np.linalg.norm(p.max(axis=0) - p.min(axis=0)))


def pairwise_sums(a_vertices, b_vertices, t):
    """All (1-t)·a + t·b, shape (len(a)·len(b), 3)."""
    a = (1.0 - t) * np.asarray(a_vertices, dtype=np.float64)
    b = t * np.asarray(b_vertices, dtype=np.float64)
    return (a[:, None, :] + b[None, :, :]).reshape(-1, 3)


def hull_volume(points):
    return float(ConvexHull(np.asarray(points, dtype=np.float64)).volume)


class _UnionFind:
    def __init__(self, n):
        self.parent = np.arange(n)

    def find(self, i):
        root = i
        while self.parent[root] != root:
            root = self.parent[root]
        while self.parent[i] != root:
            self.parent[i], i = root, self.parent[i]
        return root

    def union(self, i, j):
        ri, rj = self.find(i), self.find(j)
        if ri != rj:
            self.parent[max(ri, rj)] = min(ri, rj)


@dataclass
class MergedHull:
    volume: float
    num_vertices: int          # true corners (points on >= 3 merged faces)
    num_faces: int             # merged coplanar facets
    normals: np.ndarray        # (F,3) unit outward normals of the merged faces
    offsets: np.ndarray        # (F,) plane offsets: n·x = offset on the face
    corners: np.ndarray        # (V,3) corner positions
    qhull_vertices: int        # Qhull's own vertex count (may include points on edges when inexact)
    min_dihedral: float        # smallest angle between normals of neighbouring merged faces (radians)


def merged_hull(points, angle_tol=EXACT_ANGLE_TOL, dist_tol=EXACT_DIST_TOL):
    """Convex hull of ``points`` with coplanar simplices merged into faces.

    Two neighbouring simplices are one face when their unit normals differ by less than ``angle_tol`` radians
    AND their plane offsets differ by less than ``dist_tol``·diagonal (both conditions: parallel but distinct
    planes cannot be neighbours of a convex hull, the offset test guards the union against drift). A hull
    vertex is a corner when it lies (within ``dist_tol``·diagonal) on at least three merged faces; a point in
    the middle of an edge lies on two, one inside a face on one.
    """
    pts = np.asarray(points, dtype=np.float64)
    hull = ConvexHull(pts)
    scale = diagonal(pts)
    eq = hull.equations                      # n·x + d <= 0 inside, n unit outward
    normals, offsets = eq[:, :3], -eq[:, 3]
    # |n_i - n_j| is the chord, equal to the angle to O(angle^3); cos() would round to 1 below 1e-8 rad.
    uf = _UnionFind(len(eq))
    for i, nbrs in enumerate(hull.neighbors):
        for j in nbrs:
            if (j > i and np.linalg.norm(normals[i] - normals[j]) < angle_tol
                    and abs(offsets[i] - offsets[j]) < dist_tol * scale):
                uf.union(i, j)
    roots = np.array([uf.find(i) for i in range(len(eq))])
    groups, label = np.unique(roots, return_inverse=True)
    g_normals = np.zeros((len(groups), 3))
    np.add.at(g_normals, label, normals)
    g_normals /= np.linalg.norm(g_normals, axis=1)[:, None]
    g_offsets = np.zeros(len(groups))
    np.add.at(g_offsets, label, offsets)
    g_offsets /= np.bincount(label)

    # Corners: the vertices of the simplices of a face are candidates; count the faces each lies on.
    cand = pts[hull.vertices]
    dist = np.abs(cand @ g_normals.T - g_offsets[None, :])
    on_faces = (dist < dist_tol * scale).sum(axis=1)
    corners = cand[on_faces >= 3]
    corners = _unique_points(corners, dist_tol * scale)

    min_dihedral = np.pi
    for i, nbrs in enumerate(hull.neighbors):
        for j in nbrs:
            if label[i] != label[j]:
                c = np.clip(g_normals[label[i]] @ g_normals[label[j]], -1.0, 1.0)
                min_dihedral = min(min_dihedral, float(np.arccos(c)))
    return MergedHull(float(hull.volume), len(corners), len(groups), g_normals, g_offsets, corners,
                      len(hull.vertices), min_dihedral)


def _unique_points(points, tol):
    """Points with near-duplicates (closer than ``tol``) removed."""
    if len(points) == 0:
        return points
    from scipy.spatial import cKDTree
    tree = cKDTree(points)
    keep = np.ones(len(points), dtype=bool)
    for i, j in sorted(tree.query_pairs(tol)):
        if keep[i]:
            keep[j] = False
    return points[keep]


def support(points, directions):
    """h(n) = max over points of n·x for each row n of ``directions``."""
    return (np.asarray(directions) @ np.asarray(points, dtype=np.float64).T).max(axis=1)


def random_directions(rng, n):
    d = rng.standard_normal((n, 3))
    return d / np.linalg.norm(d, axis=1)[:, None]


def convex_hull_shape(points):
    """A convex polyhedron (vertices, outward CCW triangles) from Qhull, for general-position test inputs."""
    pts = np.asarray(points, dtype=np.float64)
    hull = ConvexHull(pts)
    used = np.unique(hull.simplices)
    remap = -np.ones(len(pts), dtype=int)
    remap[used] = np.arange(len(used))
    v = pts[used]
    faces = []
    for simplex, eq in zip(hull.simplices, hull.equations):
        a, b, c = pts[simplex]
        f = [int(remap[i]) for i in simplex]
        if np.cross(b - a, c - a) @ eq[:3] < 0:
            f.reverse()
        faces.append(f)
    return v, faces
