"""Self-tests of the shape library and the Qhull reference (no pipcore needed).

If these fail, the pipcore tests that use the shapes mean nothing; they run first for that reason.
"""
import math
from collections import Counter

import numpy as np
import pytest

import reference as ref
import shapes as S

# (name, shape builder, closed-form volume, expected vertex count, expected face count)
CASES = [
    ("cube", lambda: S.cube(), 8.0, 8, 6),
    ("box", lambda: S.box((1.0, 2.0, 3.0), (0.5, -1.0, 2.0)), 6.0, 8, 6),
    ("octahedron", lambda: S.octahedron(1.5), S.octahedron_volume(1.5), 6, 8),
    ("tetrahedron", lambda: S.tetrahedron(), S.tetrahedron_volume(), 4, 4),
    ("tetrahedron_reflected", lambda: S.point_reflection(S.tetrahedron()), S.tetrahedron_volume(), 4, 4),
    ("cylinder32", lambda: S.cylinder(32), S.cylinder_volume(32), 64, 34),
    ("cylinder7", lambda: S.cylinder(7, 0.5, 3.0), S.cylinder_volume(7, 0.5, 3.0), 14, 9),
    ("cone16", lambda: S.cone(16), S.cone_volume(16), 17, 17),
    ("uv_sphere_16x8", lambda: S.uv_sphere(16, 8), None, 16 * 7 + 2, 16 * 8),
    ("uv_sphere_64x32", lambda: S.uv_sphere(64, 32), None, 64 * 31 + 2, 64 * 32),
    ("icosphere1", lambda: S.icosphere(1), None, 12, 20),
    ("icosphere2", lambda: S.icosphere(2), None, 42, 80),
    ("icosphere3", lambda: S.icosphere(3), None, 162, 320),
]


def _directed_edges(faces):
    return Counter((f[i], f[(i + 1) % len(f)]) for f in faces for i in range(len(f)))


@pytest.mark.parametrize("name,build,volume,nv,nf", CASES, ids=[c[0] for c in CASES])
def test_shape_is_closed_outward_convex(name, build, volume, nv, nf):
    v, faces = build()
    assert v.dtype == np.float64 and v.shape == (nv, 3)
    assert len(faces) == nf
    edges = _directed_edges(faces)
    assert all(c == 1 for c in edges.values()), "a directed edge is used twice"
    assert all(edges[(b, a)] == 1 for (a, b) in edges), "a directed edge has no reverse"
    assert nv - len(edges) // 2 + nf == 2
    vol = S.signed_volume(v, faces)
    hull = ref.merged_hull(v)
    # Volumes by fan triangulation and by Qhull agree to rounding (~1e-15); 1e-12 is a generous bound.
    assert vol == pytest.approx(hull.volume, rel=1e-12)
    if volume is not None:
        assert vol == pytest.approx(volume, rel=1e-12)
    # Convex, and the polygons are exactly the hull's faces (cylinder caps and UV quads stay one face).
    assert hull.num_vertices == nv
    assert hull.num_faces == nf
    c = v.mean(axis=0)
    for f in faces:
        p = v[f]
        n = S.newell_normal(p)
        assert n @ (p.mean(axis=0) - c) > 0, "face not outward"


def test_icosphere_counts_like_blender():
    for k in range(1, 6):
        v, f = S.icosphere(k)
        assert len(f) == 20 * 4 ** (k - 1)
        assert len(v) == 10 * 4 ** (k - 1) + 2
        assert np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-15)


def test_triangulate_and_flip_keep_volume_sign():
    cube = S.cube()
    assert S.signed_volume(*S.triangulate(cube)) == pytest.approx(8.0, rel=1e-15)
    assert S.signed_volume(*S.flipped(cube)) == pytest.approx(-8.0, rel=1e-15)


def test_random_rotation_is_proper():
    rng = np.random.default_rng(1)
    for _ in range(20):
        r = S.random_rotation(rng)
        assert np.allclose(r @ r.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-14)


def test_rotation_float32_rounding_is_real_noise():
    r = S.rotation_about((1.0, 2.0, 3.0), 0.7)
    v64, _ = S.rotated_cube(r, float32=False)
    v32, _ = S.rotated_cube(r, float32=True)
    err = np.abs(v32 - v64).max()
    assert 0 < err < 1e-7


def test_l_prism_is_not_convex():
    v, f = S.l_prism()
    assert S.signed_volume(v, f) == pytest.approx(3.0 * 1.0 * 1.0, rel=1e-15)
    assert ref.hull_volume(v) > S.signed_volume(v, f) * (1 + 1e-3)


def test_merged_hull_reference_on_known_sums():
    # Cube ⊕ cube is a cube (8 corners, 6 faces) even though the 64 sums include edge and face points.
    cube = S.cube()[0]
    h = ref.merged_hull(ref.pairwise_sums(cube, cube, 0.25))
    assert (h.num_vertices, h.num_faces) == (8, 6)
    assert h.volume == pytest.approx(8.0, rel=1e-14)
    # Cube ⊕ octahedron is a rhombicuboctahedron-like solid: 24 vertices, 6+8+12 faces.
    h = ref.merged_hull(ref.pairwise_sums(cube, S.octahedron()[0], 0.5))
    assert (h.num_vertices, h.num_faces) == (24, 26)
    # Tetrahedron ⊕ its point reflection: 12 vertices, 4+4 triangles and 6 parallelograms.
    tet = S.tetrahedron()[0]
    h = ref.merged_hull(ref.pairwise_sums(tet, -tet, 0.3))
    assert (h.num_vertices, h.num_faces) == (12, 14)
    # At t = 1/2 it is half the cuboctahedron T ⊕ -T, whose edge is the tetrahedron's edge 2·sqrt(2).
    h = ref.merged_hull(ref.pairwise_sums(tet, -tet, 0.5))
    edge = 2.0 * math.sqrt(2.0)
    assert h.volume == pytest.approx(5.0 * math.sqrt(2.0) / 3.0 * edge ** 3 / 8.0, rel=1e-12)
