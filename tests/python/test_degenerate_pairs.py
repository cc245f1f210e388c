"""Exactly degenerate convex pairs, generated: every face, edge and vertex coincidence a real model has.

Integer polytopes have many exactly parallel faces and edges; rotating one of them about a coordinate axis
keeps that axis' coordinate exact, so faces and edges stay exactly parallel to the axis while everything else
becomes irrational. Each seed is its own test so a failure names a reproducible input (``build(seed)``).
Reference: Qhull of all pairwise sums with coplanar simplices merged (reference.merged_hull); these inputs
are exact in float64, so the reference's tolerances are far from any real angle (see reference.py).
"""
import numpy as np
import pytest

import checks
import pipcore
import reference as ref
import shapes as S

T = 0.5


def integer_hull(g):
    """Convex hull of 5..13 random integer points in [-3, 3]^3 with volume > 1/2."""
    while True:
        pts = g.integers(-3, 4, (int(g.integers(5, 14)), 3)).astype(np.float64)
        if np.linalg.matrix_rank(pts - pts[0]) < 3:
            continue
        shape = ref.convex_hull_shape(pts)
        if S.signed_volume(*shape) > 0.5:
            return shape


def library_shape(g):
    """A shape from the library with random parameters (polygonal faces, exact float64 coordinates)."""
    k = int(g.integers(9))
    if k == 0:
        return S.cube()
    if k == 1:
        return S.cylinder(int(g.integers(3, 20)))
    if k == 2:
        return S.cone(int(g.integers(3, 20)))
    if k == 3:
        return S.icosphere(int(g.integers(1, 3)))
    if k == 4:
        return S.uv_sphere(int(g.integers(3, 16)), int(g.integers(2, 8)))
    if k == 5:
        return S.octahedron()
    if k == 6:
        return S.tetrahedron()
    if k == 7:
        return S.triangulated_cube()
    return S.box(g.uniform(0.2, 3.0, 3))


def axis_rotation(g):
    return S.rotation_about(np.eye(3)[int(g.integers(3))], g.uniform(0.05, 3.0))


def build_integer(seed):
    g = np.random.default_rng(seed)
    return integer_hull(g), S.transformed(integer_hull(g), axis_rotation(g))


def build_integer_unrotated(seed):
    g = np.random.default_rng(seed)
    return integer_hull(g), integer_hull(g)


def build_library(seed):
    g = np.random.default_rng(seed)
    a, b = library_shape(g), library_shape(g)
    return a, S.transformed(b, axis_rotation(g), g.uniform(-2.0, 2.0, 3))


def check_pair(sa, sb):
    a, b = pipcore.Polyhedron(*sa), pipcore.Polyhedron(*sb)
    pip = pipcore.interpolate(a, b)
    h = ref.merged_hull(ref.pairwise_sums(a.vertices, b.vertices, T))
    checks.assert_closed_manifold(pip)
    # Volume: rounding only (see test_convex_pip.test_volume_matches_qhull).
    assert checks.pip_volume(pip, T) == pytest.approx(h.volume, rel=1e-9)
    checks.assert_outward_and_convex(pip, T)
    # Two neighbouring faces with one normal are one face of C(t): the E⊕F / F⊕E / F⊕F rule (DESIGN §2).
    checks.assert_no_coplanar_neighbours(pip, ref.EXACT_ANGLE_TOL)
    assert (pip.num_vertices, pip.num_faces) == (h.num_vertices, h.num_faces)
    checks.assert_face_kinds(pip, a, b)


@pytest.mark.parametrize("seed", range(40))
def test_integer_hulls(seed):
    check_pair(*build_integer_unrotated(seed))


@pytest.mark.parametrize("seed", range(60))
def test_integer_hull_and_axis_rotated_integer_hull(seed):
    check_pair(*build_integer(seed))


@pytest.mark.parametrize("seed", range(120))
def test_library_shape_and_axis_rotated_library_shape(seed):
    check_pair(*build_library(seed))


# ---------------------------------------------------------------------------------------------- near-degenerate

#: pipcore takes normals of A and B closer than kParallelAngle (= COPLANAR_TOLERANCE, 2e-5 rad) as parallel.
#: Snapping a normal by at most that angle tilts a face plane by at most that angle across the face, so the
#: result differs from the exact C(t) by O(angle · size): 5·COPLANAR_TOLERANCE = 1e-4 relative bounds it.
SNAP_BOUND = 1e-4
#: Rotations this far above the parallel tolerance (50×) must give the exact structure: a rotation by θ moves
#: a normal by θ·sin(its angle to the axis), and for the shapes below that sine is ≥ 0.21 (icosphere(2)
#: about (1,2,3)), so every normal that moves at all moves by ≥ 2.1e-4 rad, 10× the tolerance.
EXACT_FROM = 1e-3

NEAR = {
    "cube+cube_random_axis": (S.cube, lambda ang: S.transformed(S.cube(), S.rotation_about((1, 2, 3), ang))),
    "cube+cube_about_z": (S.cube, lambda ang: S.transformed(S.cube(), S.rotation_about((0, 0, 1), ang))),
    "cylinder16+cylinder16_phase": (lambda: S.cylinder(16), lambda ang: S.cylinder(16, phase=ang)),
    "icosphere2+icosphere2_rotated": (lambda: S.icosphere(2),
                                      lambda ang: S.transformed(S.icosphere(2), S.rotation_about((1, 2, 3), ang))),
    "octahedron+cube_random_axis": (S.octahedron,
                                    lambda ang: S.transformed(S.cube(), S.rotation_about((1, 2, 3), ang))),
}
ANGLES = [1e-1, 1e-2, 1e-3, 1e-4, 3e-5, 2.1e-5, 2e-5, 1.9e-5, 1e-5, 1e-6, 1e-8, 1e-10, 1e-13]


@pytest.mark.parametrize("angle", ANGLES)
@pytest.mark.parametrize("name", list(NEAR))
def test_near_parallel_features(name, angle, rng):
    """Across the parallel tolerance the result may snap, but it is always a closed convex solid within
    SNAP_BOUND of C(t); well above the tolerance it is exact."""
    build_a, build_b = NEAR[name]
    sa, sb = build_a(), build_b(angle)
    a, b = pipcore.Polyhedron(*sa), pipcore.Polyhedron(*sb)
    pip = pipcore.interpolate(a, b)
    checks.assert_arrays_well_formed(pip)
    checks.assert_sources(pip, a, b)
    checks.assert_closed_manifold(pip)
    p = pip.positions(T)
    scale = checks.scale_of(p)
    hull_volume = ref.hull_volume(ref.pairwise_sums(a.vertices, b.vertices, T))
    assert checks.pip_volume(pip, T) == pytest.approx(hull_volume, rel=SNAP_BOUND)
    dirs = ref.random_directions(rng, 200)
    h = (1 - T) * ref.support(a.vertices, dirs) + T * ref.support(b.vertices, dirs)
    assert np.abs(ref.support(p, dirs) - h).max() < SNAP_BOUND * scale
    faces = checks.faces_of(pip)
    for i, f in enumerate(faces):
        height = (p - p[f].mean(axis=0)) @ pip.face_normals[i]
        assert height.max() < SNAP_BOUND * scale, f"face {i}: vertex {height.max():.2e} outside its plane"
    if angle >= EXACT_FROM:
        check_pair(sa, sb)
