"""Property checks on pipcore results. Each function asserts one property and says where it fails.

Tolerances are relative to the bounding-box diagonal of the positions (``scale``), plus the rounding noise of
the coordinates' magnitude (``noise_of``) for objects far from the origin; each one has its reason next to it.
``exact_inputs=False`` selects the looser bounds for inputs rounded to float32.
"""
from collections import Counter

import numpy as np
from scipy.spatial import cKDTree

import shapes as S

#: Face normals against the Newell normal of the polygon at some t: rounding of a normal from coordinates of
#: size 1 on a face no smaller than 1e-3 of the diagonal is ~1e-13 rad; 1e-8 rad is a generous bound.
EXACT_NORMAL_TOL = 1e-8
#: float32 input: faces are planar only to ~6e-8 relative and pipcore merges neighbours within
#: COPLANAR_TOLERANCE = 2e-5 rad, so a conditioned face's vertices may stray from its plane by about that.
FLOAT32_NORMAL_TOL = 1e-4
#: Planarity: max distance of a face's vertices to its plane, as a fraction of the face's diameter.
EXACT_PLANARITY_TOL = 1e-9
FLOAT32_PLANARITY_TOL = 1e-4
#: Vertices closer than this fraction of the diagonal count as the same point (rounding is ~1e-16).
DISTINCT_TOL = 1e-9
#: A face must have at least this area, as a fraction of diagonal² (the smallest face in the test sums
#: is ~1e-5 of diagonal²).
MIN_AREA = 1e-12

FACE_KINDS = {2: (0, 2), 4: (1, 1), 5: (1, 2), 6: (2, 0), 7: (2, 1), 8: (2, 2)}  # value -> (dim A, dim B)


def split_faces(face_sizes, face_indices):
    sizes = np.asarray(face_sizes, dtype=np.int64)
    idx = np.asarray(face_indices, dtype=np.int64)
    assert sizes.sum() == len(idx), f"sum(face_sizes)={sizes.sum()} but len(face_indices)={len(idx)}"
    return [list(map(int, f)) for f in np.split(idx, np.cumsum(sizes)[:-1])] if len(sizes) else []


def faces_of(obj):
    """Polygons of a pipcore.Polyhedron or pipcore.PIP as lists of vertex indices."""
    return split_faces(obj.face_sizes, obj.face_indices)


def scale_of(points):
    p = np.asarray(points)
    return float(np.linalg.norm(p.max(axis=0) - p.min(axis=0)))


def noise_of(points):
    """Rounding noise of positions far from the origin: 16 ulps of the largest coordinate (a position is a
    handful of rounded operations; an object at 1e7 has coordinates known only to ~1e-9)."""
    return 16.0 * np.finfo(np.float64).eps * float(np.abs(np.asarray(points)).max())


def pip_volume(pip, t):
    return S.signed_volume(pip.positions(t), faces_of(pip))


def newell(points):
    return S.newell_normal(points)


# ---------------------------------------------------------------------------------------------- arrays

def assert_arrays_well_formed(pip):
    m, f = pip.num_vertices, pip.num_faces
    for name, shape, dtype in [("v0", (m, 3), np.float64), ("v1", (m, 3), np.float64),
                               ("sources", (m, 2), np.int32), ("face_sizes", (f,), np.int32),
                               ("face_normals", (f, 3), np.float64), ("face_kinds", (f,), np.int8),
                               ("face_sources", (f, 2), np.int32)]:
        arr = getattr(pip, name)
        assert isinstance(arr, np.ndarray), f"{name} is {type(arr).__name__}, not ndarray"
        assert arr.shape == shape, f"{name}.shape = {arr.shape}, expected {shape}"
        assert arr.dtype == dtype, f"{name}.dtype = {arr.dtype}, expected {np.dtype(dtype)}"
    fi = pip.face_indices
    assert fi.dtype == np.int32 and fi.ndim == 1 and len(fi) == int(pip.face_sizes.sum())
    assert np.all(np.isfinite(pip.v0)) and np.all(np.isfinite(pip.v1))
    assert np.all(pip.face_sizes >= 3), f"faces with < 3 vertices: {np.flatnonzero(pip.face_sizes < 3)}"
    assert fi.min() >= 0 and fi.max() < m, "face_indices out of range"


def assert_sources(pip, a, b):
    """sources index A's and B's conditioned vertices, are unique, and v0/v1 are exactly those vertices."""
    src = pip.sources
    assert src[:, 0].min() >= 0 and src[:, 0].max() < a.num_vertices, "sources[:,0] out of range"
    assert src[:, 1].min() >= 0 and src[:, 1].max() < b.num_vertices, "sources[:,1] out of range"
    assert len(np.unique(src, axis=0)) == len(src), "duplicate (a, b) pairs in sources"
    assert np.array_equal(pip.v0, a.vertices[src[:, 0]]), "v0 != A.vertices[sources[:,0]]"
    assert np.array_equal(pip.v1, b.vertices[src[:, 1]]), "v1 != B.vertices[sources[:,1]]"


def assert_positions_linear(pip, ts=(0.0, 0.25, 0.5, 0.75, 1.0)):
    for t in ts:
        p = pip.positions(t)
        assert p.shape == (pip.num_vertices, 3) and p.dtype == np.float64
        expected = (1.0 - t) * pip.v0 + t * pip.v1
        # Same formula up to evaluation order: a few ulps of the coordinates.
        assert np.allclose(p, expected, rtol=0, atol=1e-14 * max(1.0, np.abs(expected).max())), f"t={t}"
    assert np.array_equal(pip.positions(0.0), pip.v0)
    assert np.array_equal(pip.positions(1.0), pip.v1)


# ---------------------------------------------------------------------------------------------- topology

def assert_closed_manifold(pip):
    """Every directed edge appears once and its reverse once; V - E + F = 2; faces have distinct vertices;
    every vertex is used and lies on >= 3 faces (no vertex in the middle of an edge)."""
    faces = faces_of(pip)
    for i, f in enumerate(faces):
        assert len(set(f)) == len(f), f"face {i} repeats a vertex: {f}"
    directed = Counter((f[k], f[(k + 1) % len(f)]) for f in faces for k in range(len(f)))
    twice = [e for e, c in directed.items() if c != 1]
    assert not twice, f"directed edges used more than once (orientation/manifold): {twice[:5]}"
    open_edges = [e for e in directed if (e[1], e[0]) not in directed]
    assert not open_edges, f"{len(open_edges)} boundary edges, e.g. {open_edges[:5]}"
    v, e, f = pip.num_vertices, len(directed) // 2, len(faces)
    assert v - e + f == 2, f"Euler characteristic V-E+F = {v}-{e}+{f} = {v - e + f}, expected 2"
    valence = Counter(i for f in faces for i in f)
    unused = sorted(set(range(v)) - set(valence))
    assert not unused, f"vertices on no face: {unused[:10]}"
    low = [i for i, c in valence.items() if c < 3]
    assert not low, f"vertices on fewer than 3 faces (not corners): {low[:10]}"


# ---------------------------------------------------------------------------------------------- geometry

def assert_distinct_positions(pip, t):
    p = pip.positions(t)
    pairs = cKDTree(p).query_pairs(DISTINCT_TOL * scale_of(p) + noise_of(p))
    assert not pairs, f"t={t}: coincident vertices {sorted(pairs)[:5]}"


def assert_outward_and_convex(pip, t, exact_inputs=True):
    """Every face plane supports the vertex set (all vertices on its inner side) and the normal points away
    from an interior point: the mesh is the boundary of a convex solid with outward normals."""
    p = pip.positions(t)
    scale = scale_of(p)
    interior = p.mean(axis=0)
    faces = faces_of(pip)
    normals = pip.face_normals
    # rounding of the sums vs. float32 face non-planarity
    tol = (1e-12 if exact_inputs else 1e-6) * scale + noise_of(p)
    for i, f in enumerate(faces):
        c = p[f].mean(axis=0)
        assert normals[i] @ (c - interior) > 0, f"t={t}: face {i} normal points inwards"
        height = (p - c) @ normals[i]
        assert height.max() < tol, (f"t={t}: vertex {int(height.argmax())} is {height.max():.3e} outside the "
                                    f"plane of face {i} (not convex / wrong normal)")


def assert_normals(pip, ts=(0.25, 0.5, 0.75), exact_inputs=True):
    """face_normals are unit, constant in t, and equal the Newell normal of the polygon (so CCW outside)."""
    tol = EXACT_NORMAL_TOL if exact_inputs else FLOAT32_NORMAL_TOL
    normals = pip.face_normals
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-12), "face_normals not unit"
    faces = faces_of(pip)
    for t in ts:
        p = pip.positions(t)
        noise = noise_of(p)
        for i, f in enumerate(faces):
            q = p[f]
            n = newell(q)
            n = n / np.linalg.norm(n)
            err = np.linalg.norm(n - normals[i])
            size = np.linalg.norm(q.max(axis=0) - q.min(axis=0))
            assert err < tol + noise / size, (f"t={t}: face {i} Newell normal {n} vs face_normals {normals[i]} "
                                              f"({err:.2e})")


def assert_faces_planar_positive(pip, t, exact_inputs=True):
    tol = EXACT_PLANARITY_TOL if exact_inputs else FLOAT32_PLANARITY_TOL
    p = pip.positions(t)
    scale, noise = scale_of(p), noise_of(p)
    for i, f in enumerate(faces_of(pip)):
        q = p[f]
        area = 0.5 * np.linalg.norm(newell(q))
        assert area > MIN_AREA * scale ** 2, f"t={t}: face {i} has area {area:.3e}"
        n = pip.face_normals[i]
        dev = np.abs((q - q.mean(axis=0)) @ n).max()
        size = np.linalg.norm(q.max(axis=0) - q.min(axis=0))
        assert dev <= tol * size + noise, f"t={t}: face {i} not planar: {dev:.3e} off its plane, size {size:.3e}"


def assert_no_coplanar_neighbours(pip, angle):
    """Faces sharing an edge have normals more than ``angle`` apart (coplanar neighbours must be one face)."""
    faces = faces_of(pip)
    owner = {}
    for i, f in enumerate(faces):
        for k in range(len(f)):
            owner[(f[k], f[(k + 1) % len(f)])] = i
    n = pip.face_normals
    for (u, w), i in owner.items():
        j = owner.get((w, u))
        if j is not None and i < j:
            d = np.linalg.norm(n[i] - n[j])
            assert d > angle, f"faces {i} and {j} share edge ({u},{w}) and are coplanar ({d:.2e} rad)"


# ---------------------------------------------------------------------------------------------- features

def assert_face_kinds(pip, a, b, exact_inputs=True):
    """face_kinds/face_sources name features of A and B that (1) exist, (2) are exactly the A and B vertices
    of the face (F_A(n) and F_B(n) for the face's normal n), and (3) agree with the normal: a face feature has
    that normal, an edge feature is perpendicular to it."""
    tol = EXACT_NORMAL_TOL if exact_inputs else FLOAT32_NORMAL_TOL
    faces = faces_of(pip)
    kinds = pip.face_kinds
    bad = sorted(set(kinds.tolist()) - set(FACE_KINDS))
    assert not bad, f"unknown face kinds {bad}"
    fs = pip.face_sources
    polys = [(a, faces_of(a)), (b, faces_of(b))]
    for i, f in enumerate(faces):
        dims = FACE_KINDS[int(kinds[i])]
        n = pip.face_normals[i]
        for side, (poly, poly_faces) in enumerate(polys):
            dim, fid = dims[side], int(fs[i, side])
            used = set(pip.sources[f, side].tolist())
            if dim == 0:
                assert 0 <= fid < poly.num_vertices, f"face {i}: vertex id {fid} out of range"
                feature = {fid}
            elif dim == 1:
                assert 0 <= fid < len(poly.edges), f"face {i}: edge id {fid} out of range"
                u, w = map(int, poly.edges[fid])
                feature = {u, w}
                d = poly.vertices[w] - poly.vertices[u]
                assert abs(n @ d) < tol * np.linalg.norm(d) + noise_of(poly.vertices), \
                    f"face {i}: edge {fid} of {'AB'[side]} not perpendicular to the normal"
            else:
                assert 0 <= fid < poly.num_faces, f"face {i}: face id {fid} out of range"
                feature = set(poly_faces[fid])
                m = newell(poly.vertices[poly_faces[fid]])
                m = m / np.linalg.norm(m)
                assert np.linalg.norm(m - n) < tol, f"face {i}: normal differs from {'AB'[side]} face {fid}"
            assert used == feature, (f"face {i} (kind {int(kinds[i])}): its {'AB'[side]} vertices {sorted(used)} "
                                     f"!= feature {fid} vertices {sorted(feature)}")
