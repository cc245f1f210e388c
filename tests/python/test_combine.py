"""pipcore.combine / bezier / bilinear on convex shapes, against Qhull of all weighted sums of vertices."""
import itertools
import math

import numpy as np
import pytest

import pipcore
import reference as ref
import shapes as S


def poly(shape):
    return pipcore.Polyhedron(shape[0], shape[1])


def weighted_sums(polys, weights):
    """All Σ wᵢ·vᵢ over one vertex vᵢ of each shape: the brute-force reference (k-tuples enumerated)."""
    acc = np.zeros((1, 3))
    for p, w in zip(polys, weights):
        acc = (acc[:, None, :] + w * p.vertices[None, :, :]).reshape(-1, 3)
    return acc


def rotated(shape, seed):
    return S.transformed(shape, S.random_rotation(np.random.default_rng(seed)))


FAMILIES = {
    # Axis-aligned: parallel faces and edges everywhere (exact degenerate position).
    "cube+octahedron+cylinder": lambda: [S.cube(), S.octahedron(), S.cylinder(12)],
    "cube+box+cube": lambda: [S.cube(), S.box((3.0, 1.0, 0.5)), S.cube(1.0)],
    "tetra+cube+prism+cylinder": lambda: [S.tetrahedron(), S.cube(), S.cylinder(5), S.cylinder(16)],
    # Generic rotations.
    "rotated prisms": lambda: [rotated(S.cylinder(5), 1), rotated(S.cylinder(7), 2), rotated(S.cylinder(3), 3)],
    "icosphere+rotated cube+cone": lambda: [S.icosphere(2), rotated(S.cube(), 4), S.cone(10)],
}


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_bezier_volume_and_counts_match_qhull(name):
    polys = [poly(s) for s in FAMILIES[name]()]
    bz = pipcore.bezier(polys)
    assert bz.degree == len(polys) - 1 and bz.k == len(polys)
    n = bz.degree
    for t in (0.25, 0.5, 0.75):
        weights = [math.comb(n, i) * t**i * (1 - t) ** (n - i) for i in range(n + 1)]
        hull = ref.merged_hull(weighted_sums(polys, weights))
        x = bz.positions(t)
        # Volumes agree to rounding (1e-9 relative); counts exactly, as the structure is the same for all t.
        assert ref.hull_volume(x) == pytest.approx(hull.volume, rel=1e-9)
        assert (bz.num_vertices, bz.num_faces) == (hull.num_vertices, hull.num_faces)


@pytest.mark.parametrize("name", ["cube+octahedron+cylinder", "tetra+cube+prism+cylinder", "rotated prisms"])
def test_positions_follow_the_weights(name):
    polys = [poly(s) for s in FAMILIES[name]()]
    c = pipcore.combine(polys)
    for i, p in enumerate(polys):  # controls are the shapes' own vertices
        np.testing.assert_array_equal(c.controls[i], p.vertices[c.sources[:, i]])
    w = np.random.default_rng(0).random(len(polys))
    np.testing.assert_allclose(c.positions(list(w)), np.einsum("i,ivx->vx", w, c.controls), rtol=0, atol=1e-12)
    bz = pipcore.bezier(polys)
    n = len(polys) - 1
    t = 0.3
    bern = [math.comb(n, i) * t**i * (1 - t) ** (n - i) for i in range(n + 1)]
    np.testing.assert_allclose(bz.positions(t), np.einsum("i,ivx->vx", bern, bz.controls), rtol=0, atol=1e-12)


def test_bezier_endpoints_are_the_first_and_last_shapes():
    polys = [poly(s) for s in FAMILIES["cube+octahedron+cylinder"]()]
    bz = pipcore.bezier(polys)
    assert ref.hull_volume(bz.positions(0.0)) == pytest.approx(polys[0].volume, rel=1e-12)
    assert ref.hull_volume(bz.positions(1.0)) == pytest.approx(polys[-1].volume, rel=1e-12)


def test_degree_one_equals_interpolate():
    for a, b in [(S.cube(), S.octahedron()), (S.cube(), S.cylinder(32)), (rotated(S.cube(), 5), S.cone(12))]:
        pa, pb = poly(a), poly(b)
        bz, pip = pipcore.bezier([pa, pb]), pipcore.interpolate(pa, pb)
        assert (bz.num_vertices, bz.num_faces) == (pip.num_vertices, pip.num_faces)
        assert sorted(map(tuple, bz.sources)) == sorted(map(tuple, pip.sources))
        for t in (0.2, 0.7):
            key = lambda x: sorted(map(tuple, np.round(x, 9)))
            assert key(bz.positions(t)) == key(pip.positions(t))


def test_bilinear_patch_matches_qhull_and_corners():
    # The paper's figure 11: a tetrahedron, a block, a pentagonal prism and a cylinder.
    shapes = [S.tetrahedron(), S.box((2.0, 1.0, 1.0)), S.cylinder(5), S.cylinder(24)]
    polys = [poly(s) for s in shapes]
    patch = pipcore.bilinear(*polys)
    for u, v in itertools.product((0.25, 0.5, 0.75), repeat=2):
        w = [(1 - u) * (1 - v), (1 - u) * v, u * (1 - v), u * v]
        hull = ref.merged_hull(weighted_sums(polys, w))
        assert ref.hull_volume(patch.positions(u, v)) == pytest.approx(hull.volume, rel=1e-9)
        assert (patch.num_vertices, patch.num_faces) == (hull.num_vertices, hull.num_faces)
    for (u, v), p in zip([(0, 0), (0, 1), (1, 0), (1, 1)], polys):  # S(0,0)=a, S(0,1)=b, S(1,0)=c, S(1,1)=d
        assert ref.hull_volume(patch.positions(u, v)) == pytest.approx(p.volume, rel=1e-12)


def test_face_dims_name_each_shapes_feature():
    polys = [poly(S.cube()), poly(S.cube()), poly(S.cube())]
    c = pipcore.combine(polys)
    assert (c.num_vertices, c.num_faces) == (8, 6)
    assert (np.asarray(c.face_dims) == 2).all()  # every face is F⊕F⊕F
    closed = ref.merged_hull(weighted_sums(polys, [1, 1, 1]))
    assert closed.num_faces == 6


def test_errors():
    cube = poly(S.cube())
    l_shape = poly(S.l_prism())
    with pytest.raises(pipcore.GeometryError, match="shape 1 is not convex"):
        pipcore.combine([cube, l_shape], method="convex")
    assert pipcore.combine([cube, l_shape]).exact is False  # "auto": the general method
    with pytest.raises(ValueError, match="method"):
        pipcore.combine([cube, cube], method="exactly")
    with pytest.raises(ValueError):
        pipcore.bezier([cube])
    with pytest.raises(ValueError):
        pipcore.combine([])
    with pytest.raises(ValueError, match="weights"):
        pipcore.combine([cube, cube]).positions([1.0])


def test_auto_falls_back_to_the_general_method_where_a_partial_sum_is_unresolvable():
    """Random float32 triples of primitives, half of them turned: where the exact method finds a partial sum
    convex only within tolerance (thin faces whose rounded normals make a cone non-convex), "auto" takes the
    general method instead of failing, and its faces still enclose the hull of all weighted sums."""
    rng = np.random.default_rng(1)
    prims = [lambda: S.cube(), lambda: S.cylinder(16), lambda: S.octahedron(), lambda: S.icosphere(1),
             lambda: S.box((1, 0.5, 0.3)), lambda: S.cylinder(5)]
    unresolved = 0
    for _ in range(600):
        ps = []
        for _ in range(3):
            v, f = prims[rng.integers(len(prims))]()
            if rng.random() < 0.5:
                v = np.asarray(v) @ S.random_rotation(rng).T
            ps.append(pipcore.Polyhedron(S.to_float32(np.asarray(v)), f))
        try:
            pipcore.combine(ps, method="convex")
            continue
        except pipcore.GeometryError as e:
            assert "convex only within tolerance" in str(e)
        unresolved += 1
        c = pipcore.combine(ps)
        assert c.exact is False
        w = [0.2, 0.5, 0.3]
        sums = np.zeros((1, 3))
        for wi, p in zip(w, ps):
            sums = (sums[:, None, :] + wi * np.asarray(p.vertices)[None]).reshape(-1, 3)
        x = c.positions(w)
        faces = np.split(np.asarray(c.face_indices), np.cumsum(c.face_sizes)[:-1])
        volume = sum(np.dot(x[f[0]], np.cross(x[f[j]], x[f[j + 1]])) for f in faces for j in range(1, len(f) - 1)) / 6
        # 1e-8: normals within kParallelAngle are welded, leaving faces ~1e-9 of the size off planar
        assert volume == pytest.approx(ref.hull_volume(sums), rel=1e-8)
    assert unresolved >= 1, "no unresolvable triple: this test no longer tests the fallback"
