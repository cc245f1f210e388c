"""The add-on's bpy-free core (python/pip_addon/core) on plain arrays, against independent references.

References are closed forms (boxes, tetrahedra, Bernstein polynomials, screw motions), Qhull volumes of
pairwise sums (scipy.spatial.ConvexHull) and scipy rotations; no expected value is taken from the core.
The core finds pipcore through the PIPCORE_PATH environment variable (see pip_addon/__init__.py).
"""
import itertools
import math
import os
import pathlib
import re

import numpy as np
import pytest
from scipy.spatial import ConvexHull, Delaunay
from scipy.spatial.transform import Rotation

os.environ.setdefault("PIPCORE_PATH", str(pathlib.Path(__file__).resolve().parents[2] / "build" / "cpp"))

import shapes  # noqa: E402  (tests/python, on sys.path by conftest)
from reference import convex_hull_shape, hull_volume, pairwise_sums  # noqa: E402
from pip_addon.core import alignment, combine, estimate, interpolate, motion, pipeline, solids  # noqa: E402
from pip_addon.core.interpolate import MeshArrays, build_polyhedron, native  # noqa: E402

#: Float64 arithmetic on unit-sized shapes: sums of a few dozen products round to ~1e-15; 1e-9 leaves room
#: for rounding in pipcore's conditioning and still catches every error a wrong formula makes (≥ 1e-3 here).
TOL = 1e-9


def mesh(*parts):
    """MeshArrays of one or more (vertices, faces) shapes from shapes.py, vertices and faces in the order given."""
    offsets = np.cumsum([0] + [len(v) for v, _ in parts[:-1]])
    faces = [[i + o for i in f] for (_, fs), o in zip(parts, offsets) for f in fs]
    return MeshArrays(vertices=np.vstack([np.asarray(v, np.float64) for v, _ in parts]),
                      face_sizes=np.array([len(f) for f in faces], np.int32),
                      face_indices=np.array([i for f in faces for i in f], np.int32))


def box_cov(extents, rotation=np.eye(3)):
    """Covariance of a uniform box: R·diag(e²/12)·Rᵀ (closed form)."""
    return rotation @ np.diag(np.square(extents) / 12.0) @ rotation.T


def same_points(p, q, tol=TOL):
    """Every point of p is within tol of a point of q and vice versa."""
    d = np.linalg.norm(np.asarray(p)[:, None] - np.asarray(q)[None], axis=2)
    return d.min(axis=1).max() < tol and d.min(axis=0).max() < tol


def assert_rigid(matrix):
    """A 4×4 proper rigid transform: orthonormal rotation block (det +1), last row (0, 0, 0, 1)."""
    np.testing.assert_allclose(matrix[:3, :3] @ matrix[:3, :3].T, np.eye(3), atol=TOL)
    assert abs(np.linalg.det(matrix[:3, :3]) - 1.0) < TOL
    np.testing.assert_array_equal(matrix[3], [0, 0, 0, 1])


# ---------------------------------------------------------------------------------------------- pairing
def _random_cubes(rng, n):
    centres, sizes = rng.uniform(-1, 1, (n, 3)), rng.uniform(0.2, 3.0, n)  # sizes as spread as places
    return centres, sizes, [mesh(shapes.cube(s, c)) for c, s in zip(centres, sizes)]


@pytest.mark.parametrize("n_a, n_b", [(3, 3), (4, 4), (3, 4), (4, 3)])
def test_auto_pairs_is_the_brute_force_optimum(rng, n_a, n_b):
    ca, sa, parts_a = _random_cubes(rng, n_a)
    cb, sb, parts_b = _random_cubes(rng, n_b)
    # documented cost: centroid distance + size difference; a cube's centroid is its centre, its size its edge
    cost = np.linalg.norm(ca[:, None] - cb[None], axis=2) + np.abs(sa[:, None] - sb[None])
    # every matching of all parts of the smaller side to distinct parts of the larger one
    candidates = ([tuple(zip(range(n_a), c)) for c in itertools.permutations(range(n_b), n_a)] if n_a <= n_b else
                  [tuple(zip(r, range(n_b))) for r in itertools.permutations(range(n_a), n_b)])
    best = min(candidates, key=lambda pairs: sum(cost[i, j] for i, j in pairs))
    pairs = pipeline.auto_pairs(parts_a, parts_b)
    assigned = [p for p in pairs if -1 not in p]
    assert sorted(assigned) == sorted(best)  # random reals: the optimum is unique
    left_a = sorted(set(range(n_a)) - {i for i, _ in best})
    left_b = sorted(set(range(n_b)) - {j for _, j in best})
    assert pairs[len(assigned):] == [(i, -1) for i in left_a] + [(-1, j) for j in left_b]


def test_auto_pairs_hand_made_cases():
    parts_a = [mesh(shapes.cube(1, (0, 0, 0))), mesh(shapes.cube(1, (50, 0, 0))), mesh(shapes.cube(1, (3, 0, 0)))]
    parts_b = [mesh(shapes.cube(1, (3.2, 0, 0))), mesh(shapes.cube(1, (0.1, 0, 0)))]
    assert pipeline.auto_pairs(parts_a, parts_b) == [(0, 1), (2, 0), (1, -1)]
    assert pipeline.auto_pairs(parts_b, parts_a) == [(0, 2), (1, 0), (-1, 1)]
    # nearest centroids would pair 0-0 and 1-1 (cost 0.1), but the sizes differ by 2 there: crossed is 0.5
    parts_a = [mesh(shapes.cube(1, (0, 0, 0))), mesh(shapes.cube(3, (0.2, 0, 0)))]
    parts_b = [mesh(shapes.cube(3, (0, 0, 0))), mesh(shapes.cube(1, (0.3, 0, 0)))]
    assert pipeline.auto_pairs(parts_a, parts_b) == [(0, 1), (1, 0)]


@pytest.mark.parametrize("pairs, expected", [
    ([(0, 1), (1, 0)], [(0, 1), (1, 0)]),
    ([[0, 0], [1, -1], [-1, 1]], [(0, 0), (1, -1), (-1, 1)]),  # lists (from a property) come back as tuples
    ([(0, 0)], None),  # part 1 of each unused
    ([(0, 0), (0, 1), (1, -1)], None),  # part 0 of A twice
    ([(0, 0), (1, 1), (-1, -1)], None),  # a pair of two points
    ([(0, 0), (1, 2)], None),  # B has no part 2
    ([], None), (None, None)])
def test_valid_pairs(pairs, expected):
    assert pipeline._valid_pairs(pairs, 2, 2) == expected


# ---------------------------------------------------------------------------------------------- alignment
def _hull_mid_volume(a, b):
    """The alignment objective, independently: Qhull volume of ½A ⊕ ½(R·(B - c_B) + c_A) for convex A, B."""
    ca, cb = a.vertices.mean(axis=0), b.vertices.mean(axis=0)  # vertex mean = solid centroid: boxes, tetrahedra
    return lambda r: hull_volume(pairwise_sums(a.vertices, (b.vertices - cb) @ r.T + ca, 0.5))


def test_centroid_alignment_moves_b_centroid_onto_a():
    a, b = mesh(shapes.box((1, 2, 3), (1, -2, 0.5))), mesh(shapes.box((3, 1, 1), (7, 4, -3)))
    matrix, note = alignment.align("CENTROIDS", a, b, mid_volume=None)
    np.testing.assert_allclose(matrix[:3, :3], np.eye(3), atol=TOL)
    np.testing.assert_allclose(matrix[:3, :3] @ [7, 4, -3] + matrix[:3, 3], [1, -2, 0.5], atol=TOL)
    assert note == "" and np.array_equal(alignment.align("NONE", a, b, None)[0], np.eye(4))


def test_principal_axes_undo_a_known_rotation():
    extents = (1.0, 2.0, 3.0)  # distinct, so the principal axes are defined
    rotation = Rotation.from_euler("xyz", [30, 50, 70], degrees=True).as_matrix()
    a = mesh(shapes.box(extents))
    b = mesh(shapes.transformed(shapes.box(extents), rotation, (4, 5, 6)))
    objective = _hull_mid_volume(a, b)
    matrix, _ = alignment.align("PRINCIPAL", a, b, objective)
    assert_rigid(matrix)
    moved = b.vertices @ matrix[:3, :3].T + matrix[:3, 3]
    assert same_points(moved, a.vertices, 1e-7)  # eigh of the covariance: eigenvector error ~1e-15/gap
    cov = box_cov(extents, matrix[:3, :3] @ rotation)  # B' inertia in A's (world) frame, closed form
    np.testing.assert_allclose(cov, np.diag(np.square(extents) / 12.0), atol=TOL)
    aligned = objective(matrix[:3, :3])
    assert aligned <= objective(np.eye(3)) and abs(aligned - np.prod(extents)) < 1e-7  # ½A ⊕ ½A = A


def test_candidate_rotations_are_24_distinct_rotations(rng):
    a = mesh(shapes.box((1, 2, 3)))
    b = mesh(shapes.transformed(shapes.box((3, 1, 2)), shapes.random_rotation(rng)))
    for group in (alignment.proper_signed_permutations(), alignment.principal_candidates(a, b)):
        assert len(group) == 24
        assert len({tuple(np.round(r, 6).ravel()) for r in group}) == 24
        for r in group:
            assert_rigid(alignment.rigid(r, rng.normal(size=3), rng.normal(size=3)))


def test_optimise_is_not_worse_than_principal_and_falls_back_when_non_convex():
    a = mesh(shapes.box((1, 2, 3)))
    b = mesh(shapes.transformed(shapes.tetrahedron(), shapes.rotation_about((1, 2, 3), 0.4), (2, 0, 0)))
    objective = _hull_mid_volume(a, b)
    principal, _ = alignment.align("PRINCIPAL", a, b, objective)
    optimised, note = alignment.align("OPTIMISE", a, b, objective)
    assert_rigid(optimised)
    assert note == ""
    assert objective(optimised[:3, :3]) <= objective(principal[:3, :3])
    fallback, note = alignment.align("OPTIMISE", a, b, objective, convex=False)
    np.testing.assert_allclose(fallback, principal)
    assert "principal" in note
    # an objective whose minimum is a known rotation 0.2 rad off a candidate: the optimiser lands on it
    target = Rotation.from_rotvec([0.1, -0.1, 0.1]) * Rotation.from_matrix(principal[:3, :3])
    distance = lambda r: 1 + (target.inv() * Rotation.from_matrix(r)).magnitude() ** 2
    found, _ = alignment.align("OPTIMISE", a, b, distance)
    assert (target.inv() * Rotation.from_matrix(found[:3, :3])).magnitude() < 0.02  # xatol 1e-3 rad; 20x slack


# ---------------------------------------------------------------------------------------------- solids
def test_box_moments(rng):
    extents, centre, rotation = np.array([1.0, 2.5, 0.4]), np.array([3.0, -1.0, 2.0]), shapes.random_rotation(rng)
    volume, centroid, cov = solids.moments(mesh(shapes.transformed(shapes.box(extents), rotation, centre)))
    assert abs(volume - extents.prod()) < TOL
    np.testing.assert_allclose(centroid, centre, atol=TOL)
    np.testing.assert_allclose(cov, box_cov(extents, rotation), atol=TOL)


def test_tetrahedron_moments(rng):
    volume, centroid, cov = solids.moments(mesh(shapes.tetrahedron(2.0)))
    assert abs(volume - shapes.tetrahedron_volume(2.0)) < TOL
    np.testing.assert_allclose(centroid, 0, atol=TOL)
    np.testing.assert_allclose(cov, 4 / 5 * np.eye(3), atol=TOL)  # (1/20)·Σ(vᵢ-c)(vᵢ-c)ᵀ = (1/20)·16·I
    v = rng.normal(size=(4, 3))  # a general one: |det|/6, vertex mean, (1/20)·Σ(vᵢ-c)(vᵢ-c)ᵀ
    volume, centroid, cov = solids.moments(mesh(convex_hull_shape(v)))
    assert abs(volume - abs(np.linalg.det(v[1:] - v[0])) / 6) < TOL
    np.testing.assert_allclose(centroid, v.mean(axis=0), atol=TOL)
    np.testing.assert_allclose(cov, (v - v.mean(0)).T @ (v - v.mean(0)) / 20, atol=TOL)


@pytest.mark.parametrize("seed", range(3))
def test_convex_hull_moments_match_a_delaunay_decomposition(seed):
    points = np.random.default_rng(seed).normal(size=(40, 3)) * [1, 2, 0.5]
    volume, centroid, cov = solids.moments(mesh(convex_hull_shape(points)))
    tets = points[Delaunay(points).simplices]  # independent split into tetrahedra, each summed in closed form
    vols = np.abs(np.linalg.det(tets[:, 1:] - tets[:, :1])) / 6
    cents = tets.mean(axis=1)
    mean = vols @ cents / vols.sum()
    local = np.einsum("tki,tkj->tij", tets - cents[:, None], tets - cents[:, None]) / 20
    second = np.einsum("t,tij->ij", vols, local + np.einsum("ti,tj->tij", cents - mean, cents - mean))
    assert abs(volume - ConvexHull(points).volume) < TOL
    np.testing.assert_allclose(centroid, mean, atol=TOL)
    np.testing.assert_allclose(cov, second / vols.sum(), atol=TOL)


def test_split_parts_of_two_disjoint_cubes():
    # B's vertices come first but its faces last: parts are ordered by lowest vertex index
    small, big = shapes.cube(1.0, (5, 0, 0)), shapes.cube(2.0)
    vertices = np.vstack([small[0], big[0]])
    faces = [[i + 8 for i in f] for f in big[1]] + small[1]
    parts = solids.split_parts(mesh((vertices, faces)))
    assert [list(ids) for _, ids in parts] == [list(range(6, 12)), list(range(6))]
    for (part, _), (size, centre) in zip(parts, [(1.0, (5, 0, 0)), (2.0, (0, 0, 0))]):
        assert len(part.vertices) == 8 and len(part.face_sizes) == 6
        assert abs(solids.volume(part) - size ** 3) < TOL and abs(solids.part_size(part) - size) < TOL
        np.testing.assert_allclose(solids.moments(part)[1], centre, atol=TOL)
    assert solids.split_parts(MeshArrays(np.zeros((0, 3)), np.zeros(0, np.int32), np.zeros(0, np.int32))) == []


def tessellated(arrays, apexes=None, triangles_of=None):
    """``arrays`` with a tessellation as Blender gives it: each polygon fanned from its corner ``apexes[f]``
    (default 0), or the explicit triangles ``triangles_of[f]`` (vertex index triples) where given."""
    triangles, owners = [], []
    for f, polygon in enumerate(arrays.faces()):
        if triangles_of and f in triangles_of:
            tris = triangles_of[f]
        else:
            p = np.roll(polygon, -(apexes or {}).get(f, 0))
            tris = [(p[0], p[i], p[i + 1]) for i in range(1, len(p) - 1)]
        triangles += [tuple(t) for t in tris]
        owners += [f] * len(tris)
    return MeshArrays(arrays.vertices, arrays.face_sizes, arrays.face_indices,
                      triangles=np.array(triangles, np.int32), triangle_polygons=np.array(owners, np.int32))


def triangle_volume(vertices, triangles):
    """Signed volume of a closed triangle soup, by signed tetrahedra from the vertex mean (the closed form)."""
    p = np.asarray(vertices, np.float64) - np.mean(vertices, axis=0)
    t = np.asarray(triangles)
    return float(np.einsum("ij,ij->i", p[t[:, 0]], np.cross(p[t[:, 1]], p[t[:, 2]])).sum() / 6.0)


def test_split_bent_leaves_meshes_without_a_tessellation_to_pipcore():
    v, f = shapes.cube()
    v = v.copy()
    v[int(np.flatnonzero((v == 1).all(axis=1))[0])] *= 1.3
    bent = mesh((v, f))
    same, ids = solids.split_bent(bent, native().COPLANAR_TOLERANCE)
    assert same is bent and list(ids) == list(range(6))


@pytest.mark.parametrize("ridge", [True, False])
def test_split_bent_follows_the_given_tessellation_either_way_it_folds(ridge):
    # a cube corner dragged outward bends its three quads; Blender may fold each along either diagonal, and the
    # solid is the one it draws: the diagonal through the corner makes a ridge (the convex hull), the other one
    # a valley (less volume)
    v, f = shapes.cube()
    v = v.copy()
    corner = int(np.flatnonzero((v == 1).all(axis=1))[0])
    v[corner] *= 1.3
    bent = [k for k, face in enumerate(f) if corner in face]
    apexes = {k: f[k].index(corner) + (0 if ridge else 1) for k in bent}
    arrays = tessellated(mesh((v, f)), apexes=apexes)
    split, ids = solids.split_bent(arrays, native().COPLANAR_TOLERANCE)
    assert sorted(split.face_sizes.tolist()) == [3] * 6 + [4] * 3
    assert ids.tolist() == sorted(list(range(6)) + bent)  # polygon order kept
    expected = triangle_volume(v, arrays.triangles)
    assert (abs(expected - ConvexHull(v).volume) < TOL) == ridge and expected <= ConvexHull(v).volume + TOL
    assert abs(solids.volume(split) - expected) < TOL
    polyhedron = build_polyhedron(split)  # pipcore keeps the fold it is given
    assert abs(polyhedron.volume - expected) < TOL and polyhedron.is_convex == ridge


def test_split_bent_keeps_planar_concave_polygons():
    # the L-shaped caps are flat: no fan from any corner may cut them (a fan from a reflex corner turns over)
    l_prism = mesh(shapes.l_prism())
    arrays = tessellated(l_prism, apexes={k: 3 for k in range(8)})
    split, ids = solids.split_bent(arrays, native().COPLANAR_TOLERANCE)
    assert split.face_sizes.tolist() == l_prism.face_sizes.tolist() and list(ids) == list(range(8))
    np.testing.assert_array_equal(split.face_indices, l_prism.face_indices)


def test_split_bent_l_prism_with_a_lifted_corner_has_the_volume_blender_draws():
    # the case: one top corner of the L prism lifted by 1e-3 bends the top cap and two side quads; the
    # old fan split turned a cap triangle over (volume 3.0010 against 3.00033)
    v, f = shapes.l_prism()
    v = np.array(v, np.float64)
    top = [k for k, face in enumerate(f) if all(v[i, 2] == 1.0 for i in face)][0]
    lifted = f[top][2]  # a convex corner of the cap
    v[lifted, 2] += 1e-3
    cap = f[top]
    # a triangulation of the L-shaped cap with no triangle outside it: ears at the convex corners
    reflex = [i for i in cap if tuple(v[i, :2]) == (1.0, 1.0)][0]
    k = cap.index(reflex)
    c = cap[k:] + cap[:k]  # the cap from its reflex corner: fans from a reflex corner see the whole L
    cap_triangles = [(c[0], c[i], c[i + 1]) for i in range(1, len(c) - 1)]
    arrays = tessellated(mesh((v, f)), triangles_of={top: cap_triangles})
    split, ids = solids.split_bent(arrays, native().COPLANAR_TOLERANCE)
    expected = triangle_volume(v, arrays.triangles)
    assert 3.0 < expected < 3.001  # a lift of 1e-3 over part of the unit-height L
    assert abs(solids.volume(split) - expected) < TOL
    assert abs(build_polyhedron(split).volume - expected) < TOL
    assert (ids == top).sum() == 4  # the cap as its four triangles


def test_split_parts_carries_the_tessellation_of_each_part():
    small, big = shapes.cube(1.0, (5, 0, 0)), shapes.cube(2.0)
    arrays = tessellated(mesh(big, small), apexes={k: 1 for k in range(12)})
    for part, ids in solids.split_parts(arrays):
        assert len(part.triangles) == 12 and sorted(set(part.triangle_polygons.tolist())) == list(range(6))
        np.testing.assert_allclose(triangle_volume(part.vertices, part.triangles), solids.volume(part), atol=TOL)
        # each part's triangles are the whole mesh's triangles of its polygons, renumbered
        whole = arrays.triangles[np.isin(arrays.triangle_polygons, ids)]
        np.testing.assert_allclose(part.vertices[part.triangles], arrays.vertices[whole])


# ---------------------------------------------------------------------------------------------- weights
@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_bezier_weights_are_bernstein(rng, n):
    for t in rng.uniform(0, 1, 5):
        w = combine.weights("BEZIER", n + 1, {"t": t})
        expected = [math.comb(n, i) * t ** i * (1 - t) ** (n - i) for i in range(n + 1)]
        np.testing.assert_allclose(w, expected, atol=1e-14)  # a few float products: ~1e-16
        assert abs(w.sum() - 1) < 1e-14


def test_patch_weights(rng):
    for (u, v), i in zip(combine.PATCH_CORNERS, range(4)):
        np.testing.assert_array_equal(combine.weights("PATCH", 4, {"u": u, "v": v}), np.eye(4)[i])
    u, v = rng.uniform(0, 1, 2)
    np.testing.assert_allclose(combine.weights("PATCH", 4, {"u": u, "v": v}),
                               [(1 - u) * (1 - v), (1 - u) * v, u * (1 - v), u * v], atol=1e-15)  # 2 products


@pytest.mark.parametrize("kind, k", [("BEZIER", 2), ("BEZIER", 3), ("BEZIER", 4), ("BEZIER", 5), ("PATCH", 4)])
def test_expressions_evaluate_to_the_values(rng, kind, k):
    for term in combine.weight_terms(kind, k):
        text = term.expression()
        assert "**" not in text
        for values in rng.uniform(0, 1, (5, 3)):
            names = dict(zip("tuv", values))
            got = eval(text, {"__builtins__": {}}, {**names, "pow": pow})
            assert abs(got - term.value(names)) < 1e-14  # same arithmetic in another order


@pytest.mark.parametrize("k", [2, 3, 5])
def test_sequence_weights_are_hats(rng, k):
    for s in np.concatenate([np.arange(k), rng.uniform(0, k - 1, 10)]):
        w = combine.weights("SEQUENCE", k, {"s": s})
        i = min(int(np.floor(s)), k - 2)  # the segment s lies in
        expected = np.zeros(k)
        expected[i], expected[i + 1] = 1 - (s - i), s - i  # PIP(Pᵢ, Pᵢ₊₁) at t = s - i
        np.testing.assert_allclose(w, expected, atol=1e-15)
    np.testing.assert_allclose(combine.weights("SEQUENCE", k, {"s": -1.0}), np.eye(k)[0])  # clamped to P0
    assert combine.middle("SEQUENCE") == {"s": 0.5}


def test_sequence_of_boxes_is_each_pair_pip_and_takes_non_convex_shapes():
    result = combine.build("SEQUENCE", [mesh(shapes.box(*b)) for b in BOXES[:3]])
    assert result.exact and result.mesh.controls.shape[0] == 3
    for s, (i, t) in ((0.5, (0, 0.5)), (1.25, (1, 0.25)), (2.0, (1, 1.0))):
        # (1-t)·boxᵢ ⊕ t·boxᵢ₊₁ of axis-aligned boxes is the box of the blended extents and centres
        box = [(1 - t) * np.array(BOXES[i][n], float) + t * np.array(BOXES[i + 1][n], float) for n in (0, 1)]
        assert same_points(result.mesh.positions({"s": s}), shapes.box(*box)[0])
    np.testing.assert_allclose(result.mesh.interior_positions(), result.mesh.controls.mean(axis=0))
    # A non-convex shape takes the general method (pipcore.sequence): a superset that starts and ends on the shapes.
    ends = [mesh(shapes.cube()), mesh(shapes.l_prism())]
    result = combine.build("SEQUENCE", ends, labels=["Start", "End"])
    assert not result.exact
    for s, end in ((0.0, ends[0]), (1.0, ends[1])):
        assert same_points(np.unique(result.mesh.positions({"s": s}), axis=0), end.vertices)


def test_middle_and_material_shapes():
    assert combine.middle("BEZIER") == {"t": 0.5} and combine.middle("PATCH") == {"u": 0.5, "v": 0.5}
    dims = np.array([[2, 0, 0], [0, 2, 2], [1, 1, 0], [0, 1, 2], [0, 0, 0], [0, 1, 1], [1, 0, 2]])
    # first face-contributing shape, else the first edge-contributing one, else 0
    np.testing.assert_array_equal(combine.material_shapes(dims), [0, 1, 0, 2, 0, 1, 2])


# ---------------------------------------------------------------------------------------------- extended PIPs

BOXES = [((1, 2, 3), (0, 0, 0)), ((2, 1, 1), (3, 0, 0)), ((3, 3, 1), (0, 4, 0)), ((1, 1, 2), (2, 2, 5))]


def _closed_weights(kind, p):
    """Bernstein weights of degree 2, or the bilinear ones in PATCH_CORNERS order, in closed form."""
    if kind == "BEZIER":
        return np.array([(1 - p["t"]) ** 2, 2 * p["t"] * (1 - p["t"]), p["t"] ** 2])
    return np.array([(1 - p["u"]) * (1 - p["v"]), (1 - p["u"]) * p["v"], p["u"] * (1 - p["v"]), p["u"] * p["v"]])


@pytest.mark.parametrize("kind, k", [("BEZIER", 3), ("PATCH", 4)])
def test_extended_pip_of_boxes(rng, kind, k):
    result = combine.build(kind, [mesh(shapes.box(*b)) for b in BOXES[:k]])
    assert result.exact and result.mesh.controls.shape[0] == k
    names = combine.parameters_of(kind)
    ends = [dict(t=t) for t in (0, 0.5, 1)] if kind == "BEZIER" else [dict(u=u, v=v) for u, v in combine.PATCH_CORNERS]
    for params in ends + [dict(zip(names, x)) for x in rng.uniform(0, 1, (3, len(names)))]:
        # Σ wᵢ·boxᵢ of axis-aligned boxes is the box of extents Σ wᵢeᵢ centred at Σ wᵢcᵢ
        w = _closed_weights(kind, params)
        box = [sum(wi * np.array(b[n], float) for wi, b in zip(w, BOXES)) for n in (0, 1)]
        assert same_points(result.mesh.positions(params), shapes.box(*box)[0])
    # mid extents ¼e₁ + ½e₂ + ¼e₃ = (2, 1.75, 1.5), and for the patch ¼Σeᵢ = (1.75, 1.75, 1.75)
    assert abs(result.mid_volume - (2 * 1.75 * 1.5 if kind == "BEZIER" else 1.75 ** 3)) < TOL


def test_extended_pip_errors_name_the_shape():
    cube = mesh(shapes.cube())
    with pytest.raises(ValueError, match="at least two"):
        combine.build("BEZIER", [cube])
    with pytest.raises(ValueError, match="exactly four"):
        combine.build("PATCH", [cube] * 3)
    with pytest.raises(ValueError, match="unknown"):
        combine.build("SPLINE", [cube] * 2)
    empty = MeshArrays(np.zeros((0, 3)), np.zeros(0, np.int32), np.zeros(0, np.int32))
    with pytest.raises(ValueError, match="^Middle has no faces"):
        combine.build("BEZIER", [cube, empty, cube], labels=["Start", "Middle", "End"])
    two = mesh(shapes.cube(), shapes.cube(1, (5, 0, 0)))
    with pytest.raises(ValueError, match=r"^Middle \(part 2 of 2\) is not convex"):
        cube_and_l = mesh(shapes.cube(), shapes.transformed(shapes.l_prism(), None, (5, 0, 0)))
        combine.build("BEZIER", [cube, cube_and_l, cube],
                      labels=["Start", "Middle", "End"], method="convex")
    with pytest.raises(ValueError, match="^End is not convex"):
        combine.build("BEZIER", [cube, cube, mesh(shapes.l_prism())], labels=["Start", "Middle", "End"],
                      method="convex")


def box_corners_at(result, parameters):
    """The extreme points of the family at ``parameters``: its axis-aligned bounding box (min, max)."""
    x = result.mesh.positions(parameters)
    return x.min(axis=0), x.max(axis=0)


def test_bezier_of_multi_part_controls_pairs_the_parts():
    """Two far-apart cubes in P0 and P2, one cube in P1 near the first: the middle control's part goes with
    the near cube, the far cube's tuple has P1 at a point (its own centroid), so at t = ½ the far piece is
    ¼·far ⊕ ½·point ⊕ ¼·far = ½ far cube (closed form: Minkowski sums of boxes are boxes)."""
    p0 = mesh(shapes.cube(2.0), shapes.cube(2.0, (20, 0, 0)))
    p1 = mesh(shapes.cube(4.0, (1, 0, 0)))
    p2 = mesh(shapes.cube(2.0), shapes.cube(2.0, (20, 0, 0)))
    result = combine.build("BEZIER", [p0, p1, p2])
    assert result.pairs == [(0, 0, 0), (1, -1, 1)] and result.parts == (2, 1, 2)
    assert result.exact and len(result.face_pairs) == len(result.mesh.face_sizes)
    # near piece: ¼·cube2 ⊕ ½·cube4 (at x=1) ⊕ ¼·cube2 is a cube of edge 0.5+2+0.5 = 3; far piece: of edge 1
    assert result.mid_volume == pytest.approx(3.0 ** 3 + 1.0 ** 3, rel=1e-9)  # double rounding only
    lo, hi = box_corners_at(result, {"t": 0.0})
    np.testing.assert_allclose([lo, hi], [[-1, -1, -1], [21, 1, 1]], atol=TOL)  # t = 0 is P0 exactly
    far = result.face_pairs == 1
    assert (result.mesh.face_polygons[far, 1] == -1).all() and (result.mesh.face_dims[far, 1] == 0).all()


def test_patch_aligns_every_control_onto_the_first():
    """Four copies of a 1×2×3 box, three turned and moved: PRINCIPAL maps each onto the first, so every
    (u, v) of the family is that box (volume 6) at control 0's place."""
    box = shapes.box((1, 2, 3))
    turns = [Rotation.from_rotvec(v).as_matrix() for v in ((0, 0, 0), (0, 0, 0.7), (0.4, 0, 0), (0.2, 0.9, -0.3))]
    controls = [mesh(shapes.transformed(box, r, (5 * i, 1, 0))) for i, r in enumerate(turns)]
    result = combine.build("PATCH", controls, alignment_method="PRINCIPAL")
    assert result.alignment.shape == (4, 4, 4)
    for m in result.alignment:
        assert_rigid(m)
    for uv in ({"u": 0.5, "v": 0.5}, {"u": 0.2, "v": 0.9}):
        x = result.mesh.positions(uv)
        volume = solids.volume(MeshArrays(x, result.mesh.face_sizes, result.mesh.face_indices))
        assert volume == pytest.approx(6.0, rel=1e-7)  # eigh of the inertia tensor is good to ~1e-12
    unaligned = combine.build("PATCH", controls)
    assert unaligned.mid_volume > result.mid_volume


# ---------------------------------------------------------------------------------------------- estimate
def test_gauss_arc_lengths():
    # arccos of exact unit normals' dot products: ~1e-16 per edge, so 1e-12 is tight and still generous
    assert estimate.gauss_arc_length(mesh(shapes.cube())) == pytest.approx(12 * np.pi / 2, abs=1e-12)
    dihedral = math.acos(1 / 3)  # regular tetrahedron: exterior angle π - arccos(1/3) on each of 6 edges
    assert estimate.gauss_arc_length(mesh(shapes.tetrahedron())) == pytest.approx(6 * (np.pi - dihedral), abs=1e-12)


def test_estimated_faces(rng):
    cube = mesh(shapes.cube())  # its Gauss arcs: 12 edges of π/2, 6π in all (test_gauss_arc_lengths)
    _exact_faces = lambda a, b: len(native().interpolate(build_polyhedron(a), build_polyhedron(b)).face_sizes)
    # aligned cubes merge every face pair: the estimate 6 + 6 + (6π)²/(2π²) = 30 is then an upper bound
    assert estimate.estimated_faces(cube, cube) == 30 and _exact_faces(cube, cube) == 6
    for _ in range(3):
        turned = mesh(shapes.rotated_cube(shapes.random_rotation(rng), float32=False))
        exact, guess = _exact_faces(cube, turned), estimate.estimated_faces(cube, turned)
        assert exact / 2 <= guess <= 2 * exact  # exact in expectation over rotations; one draw within 2x
    assert estimate.estimated_faces_of([cube, cube, cube]) == 18 + 3 * 18  # Σ Fᵢ + 3 pairs of (6π)²/(2π²)


# ---------------------------------------------------------------------------------------------- motion
@pytest.mark.parametrize("kind", ["RIGID", "SCREW"])
def test_motion_ends_and_rigidity(rng, kind):
    end, pivot = alignment.rigid(shapes.random_rotation(rng), np.zeros(3), rng.normal(size=3)), rng.normal(size=3)
    np.testing.assert_allclose(motion.motion_matrix(kind, end, pivot, 0.0), np.eye(4), atol=TOL)
    np.testing.assert_allclose(motion.motion_matrix(kind, end, pivot, 1.0), end, atol=TOL)
    for t in np.linspace(0, 1, 7):
        assert_rigid(motion.motion_matrix(kind, end, pivot, t))
    assert np.array_equal(motion.motion_matrix("NONE", end, pivot, 0.5), np.eye(4))


def test_screw_motion_about_a_vertical_axis():
    theta, slide, p = 2.0, 1.5, np.array([1.0, -2.0, 0.0])  # rotation θ about the z line through p, slide along z
    def closed_form(t):
        r = Rotation.from_rotvec([0, 0, t * theta]).as_matrix()
        return alignment.rigid(r, p, p + [0, 0, t * slide])
    for t in np.linspace(0, 1, 5):
        m = motion.motion_matrix("SCREW", closed_form(1.0), np.array([4.0, 4.0, 4.0]), t)  # pivot unused
        np.testing.assert_allclose(m, closed_form(t), atol=TOL)
        on_axis = p + [0, 0, 3.0]
        np.testing.assert_allclose(m[:3, :3] @ on_axis + m[:3, 3], on_axis + [0, 0, t * slide], atol=TOL)


def test_rigid_motion_angle_grows_linearly(rng):
    axis, theta = np.array([1.0, 2.0, 2.0]) / 3, 2.5  # below π, so the rotation vector is unambiguous
    end = alignment.rigid(Rotation.from_rotvec(theta * axis).as_matrix(), np.zeros(3), [1, 2, 3])
    pivot = rng.normal(size=3)
    target = end[:3, :3] @ pivot + end[:3, 3]
    for t in np.linspace(0, 1, 6):
        m = motion.motion_matrix("RIGID", end, pivot, t)
        np.testing.assert_allclose(Rotation.from_matrix(m[:3, :3]).as_rotvec(), t * theta * axis, atol=TOL)
        np.testing.assert_allclose(m[:3, :3] @ pivot + m[:3, 3], pivot + t * (target - pivot), atol=TOL)


# ---------------------------------------------------------------------------------------------- pipeline
def _assert_faces_consistent(result):
    pip = result.mesh
    assert pip.kind == "PIP" and pip.k == 2
    assert len(result.face_pairs) == len(pip.face_sizes) == len(pip.face_dims) == len(pip.face_polygons)
    assert pip.face_sizes.sum() == len(pip.face_indices) and pip.face_indices.max() < pip.controls.shape[1]
    assert set(result.face_pairs.tolist()) == set(range(len(result.pairs)))


@pytest.mark.parametrize("b_shape", [shapes.box((2, 1, 0.5), (3, 1, -2)),
                                     shapes.transformed(shapes.tetrahedron(), shapes.rotation_about((1, 1, 0), 0.3),
                                                        (1, 0, 2))])
def test_pipeline_single_pair(b_shape):
    a, b = mesh(shapes.box((1, 2, 3))), mesh(b_shape)
    result = pipeline.build(a, b, pipeline.BuildOptions())
    assert result.exact and result.parts == (1, 1) and result.pairs == [(0, 0)]
    _assert_faces_consistent(result)
    # Qhull rounds facets to ~1e-12 of the scale; the sums are exact to ~1e-15
    assert result.mid_volume == pytest.approx(hull_volume(pairwise_sums(a.vertices, b.vertices, 0.5)), rel=1e-9)
    # convex: every vertex is a vertex of A plus a vertex of B
    for ends, source in ((result.mesh.controls[0], a.vertices), (result.mesh.controls[1], b.vertices)):
        assert np.linalg.norm(ends[:, None] - source[None], axis=2).min(axis=1).max() < TOL
    np.testing.assert_allclose(result.pivot, 0, atol=TOL)  # A's centroid
    assert np.array_equal(result.alignment, np.eye(4))


def test_pipeline_part_without_partner_shrinks_to_a_point():
    a = mesh(shapes.cube(2.0), shapes.cube(1.0, (10, 0, 0)))
    b = mesh(shapes.cube(1.5, (10, 0, 0)))
    result = pipeline.build(a, b, pipeline.BuildOptions())
    # pairing superposes the centroids (A's at x = 10/9): costs 10/9 + 0.5 for part 0, 80/9 + 0.5 for part 1
    assert result.parts == (2, 1) and result.pairs == [(0, 0), (1, -1)]
    _assert_faces_consistent(result)
    pip, lone = result.mesh, result.face_pairs == 1
    assert sorted(pip.face_polygons[lone, 0]) == list(range(6, 12)) and (pip.face_polygons[lone, 1] == -1).all()
    starts = np.cumsum(pip.face_sizes) - pip.face_sizes
    corners = pip.face_indices[np.concatenate([np.arange(starts[f], starts[f] + pip.face_sizes[f])
                                               for f in np.flatnonzero(lone)])]
    assert same_points(pip.controls[0][corners], shapes.cube(1.0, (10, 0, 0))[0])  # starts as the small cube...
    # ...and ends as a point
    np.testing.assert_allclose(pip.controls[1][corners], np.tile([10, 0, 0], (len(corners), 1)), atol=TOL)
    # ½(cube 2) ⊕ ½(cube 1.5 at x=10) is the cube of edge 1.75 at x=5, disjoint from the halved small cube
    assert result.mid_volume == pytest.approx(1.75 ** 3 + 0.5 ** 3, rel=1e-9)  # double rounding only


def test_pipeline_explicit_pairs():
    a = mesh(shapes.cube(2.0), shapes.cube(1.0, (10, 0, 0)))
    b = mesh(shapes.cube(1.0, (0.2, 6, 0)), shapes.cube(2.0, (10, 0, 0)))
    chosen = pipeline.build(a, b, pipeline.BuildOptions(pairs=[(0, 1), (1, 0)]))
    assert chosen.pairs == [(0, 1), (1, 0)] and chosen.note == ""
    _assert_faces_consistent(chosen)
    for k, (i, j) in enumerate(chosen.pairs):  # equal aligned cubes: every face is face ⊕ face of the pair's parts
        for polygons, part in ((chosen.mesh.face_polygons[:, 0], i), (chosen.mesh.face_polygons[:, 1], j)):
            assert sorted(polygons[chosen.face_pairs == k]) == list(range(6 * part, 6 * part + 6))
    # the chosen pairs sum equal cubes (edges 2 and 1), so the disjoint mid shapes are cubes of edges 2 and 1
    assert chosen.mid_volume == pytest.approx(2 ** 3 + 1 ** 3, rel=1e-9)  # double rounding only
    fallback = pipeline.build(a, b, pipeline.BuildOptions(pairs=[(0, 0)]))  # part 1 of each unused
    assert "automatic" in fallback.note
    assert fallback.pairs == pipeline.build(a, b, pipeline.BuildOptions()).pairs


def test_pipeline_principal_alignment_of_a_rotated_box():
    extents = (1.0, 2.0, 3.0)
    rotation = Rotation.from_euler("zyx", [40, -25, 60], degrees=True).as_matrix()
    a = mesh(shapes.box(extents))
    b = mesh(shapes.transformed(shapes.box(extents), rotation, (4, 5, 6)))
    result = pipeline.build(a, b, pipeline.BuildOptions(alignment="PRINCIPAL"))
    assert_rigid(result.alignment)
    assert result.mid_volume == pytest.approx(np.prod(extents), rel=1e-7)  # B' = A (up to eigh's ~1e-12)
    plain = pipeline.build(a, b, pipeline.BuildOptions(alignment="CENTROIDS"))
    assert plain.mid_volume > result.mid_volume


def test_pipeline_aligns_for_the_pairs_given():
    x_long, y_long = shapes.box((4, 1, 1)), shapes.box((1, 4, 1), (0, 0, 8))
    a = b = mesh(x_long, y_long)
    result = pipeline.build(a, b, pipeline.BuildOptions(alignment="PRINCIPAL", pairs=[(0, 1), (1, 0)]))
    # a quarter turn of B about z (a candidate) makes each chosen partner a copy: two ½X ⊕ ½X = X of volume 4
    assert result.mid_volume == pytest.approx(2 * 4.0, rel=1e-9)  # double rounding only


def random_rigid(rng, angle=1.0):
    """A 4×4 rigid transform: a rotation of up to ``angle`` radians and a translation of a few units."""
    m = np.eye(4)
    m[:3, :3] = Rotation.from_rotvec(rng.uniform(-angle, angle, 3) / np.sqrt(3)).as_matrix()
    m[:3, 3] = rng.normal(scale=3.0, size=3)
    return m


@pytest.mark.parametrize("kind", ["RIGID", "SCREW"])
def test_blended_motion_of_two_controls_is_the_plain_motion(rng, kind):
    end, pivot = random_rigid(rng), rng.normal(size=3)
    for t in (0.0, 0.3, 0.8, 1.0):
        np.testing.assert_allclose(motion.blended_motion(kind, [np.eye(4), end], pivot, [1 - t, t]),
                                   motion.motion_matrix(kind, end, pivot, t), atol=TOL)


def test_blended_motion_of_k_controls(rng):
    ends = [np.eye(4)] + [random_rigid(rng) for _ in range(3)]
    pivot = rng.normal(size=3)
    for i in range(4):  # one weight 1: exactly that control's place
        np.testing.assert_allclose(motion.blended_motion("RIGID", ends, pivot, np.eye(4)[i]), ends[i], atol=1e-9)
    weights = np.array([0.1, 0.2, 0.3, 0.4])
    m = motion.blended_motion("RIGID", ends, pivot, weights)
    assert_rigid(m)
    target = sum(w * (e[:3, :3] @ pivot + e[:3, 3]) for w, e in zip(weights, ends))
    np.testing.assert_allclose(m[:3, :3] @ pivot + m[:3, 3], target, atol=1e-9)  # the pivot's blended place
    # rotations about one axis: the mean is the weighted mean angle (closed form)
    about_z = [np.eye(4)] + [np.eye(4) for _ in range(2)]
    for i, angle in ((1, 0.6), (2, 1.5)):
        about_z[i][:3, :3] = Rotation.from_rotvec([0, 0, angle]).as_matrix()
    w = np.array([0.25, 0.5, 0.25])
    mean = motion.blended_motion("RIGID", about_z, np.zeros(3), w)
    np.testing.assert_allclose(Rotation.from_matrix(mean[:3, :3]).as_rotvec(), [0, 0, 0.5 * 0.6 + 0.25 * 1.5],
                               atol=1e-9)
    assert np.array_equal(motion.blended_motion("NONE", ends, pivot, weights), np.eye(4))


# ---------------------------------------------------------------------------------------------- walls
def _glued_cubes():
    """Two unit cubes sharing the face x = 1 (one vertex set, as an Array modifier with Merge makes them):
    each cube keeps its own face there, the two in opposite order."""
    v0, f0 = shapes.cube(2.0, (1.0, 0.0, 0.0))
    v1, f1 = shapes.cube(2.0, (3.0, 0.0, 0.0))
    vertices = np.vstack([v0, v1])
    # the second cube's x = 2 corners are the first's: renumber them onto the first cube's vertices
    same = {j + len(v0): int(np.flatnonzero((v0 == v1[j]).all(axis=1))[0])
            for j in range(len(v1)) if (v0 == v1[j]).all(axis=1).any()}
    faces = f0 + [[same.get(i + len(v0), i + len(v0)) for i in f] for f in f1]
    return vertices, faces


def test_cancel_opposite_faces_removes_the_wall_between_glued_cubes():
    vertices, faces = _glued_cubes()
    arrays = mesh((vertices, faces))
    with pytest.raises(ValueError, match="2-manifold"):
        build_polyhedron(arrays)  # the wall: four edges with four faces each
    walled, kept = solids.cancel_opposite_faces(arrays)
    wall = [k for k, f in enumerate(faces) if all(vertices[i][0] == 2.0 for i in f)]
    assert len(wall) == 2 and sorted(set(range(12)) - set(kept.tolist())) == wall
    polyhedron = build_polyhedron(walled)
    assert abs(polyhedron.volume - 16.0) < TOL and polyhedron.is_convex  # the 4 x 2 x 2 box, the union


def test_cancel_opposite_faces_keeps_everything_else():
    for shape in (shapes.cube(), shapes.l_prism(), shapes.icosphere(2), shapes.cylinder(12)):
        arrays = mesh(shape)
        same, kept = solids.cancel_opposite_faces(arrays)
        assert same is arrays and kept.tolist() == list(range(len(shape[1])))
    # the same face twice in the same order (coincident copies, a centred Mirror) is no wall: left alone
    v, f = shapes.cube()
    arrays = mesh((v, f + [f[0]]))
    assert solids.cancel_opposite_faces(arrays)[0] is arrays


def test_errors_use_the_source_meshs_numbers():
    # the second loose part has a hole: its vertex numbers in the message are the whole mesh's, not the part's
    cube, (v, f) = shapes.cube(), shapes.cube(2.0, (5.0, 0.0, 0.0))
    arrays = mesh(cube, (v, f[1:]))
    parts = pipeline.planar_parts(arrays)
    with pytest.raises(ValueError) as info:
        pipeline._checked(parts[1], "A", 1, 2)
    message = str(info.value)
    numbers = [int(n) for n in re.findall(r"vertices (\d+) and (\d+)", message)[0]]
    assert message.startswith("A (part 2 of 2) is not a valid polyhedron") and "To fix" in message
    assert all(n >= 8 for n in numbers)  # the second cube's vertices are 8..15 in the whole mesh
    hole = set(f[0])
    assert {n - 8 for n in numbers} <= hole  # an edge of the missing face
    assert info.value.operand == 0
    assert info.value.elements["edges"] == [tuple(numbers)] and info.value.elements["vertices"] == numbers


def test_problem_elements_reads_what_pipcore_names():
    found = interpolate.problem_elements("the polyhedron is not closed: 4 edges (used by only one face), e.g. "
                                         "between vertices 12 and 9; face 3 refers to vertex 40; faces 5 and 6")
    assert found == {"vertices": [12, 9, 40], "edges": [(12, 9)], "faces": [3, 5, 6]}
    assert interpolate.problem_elements("from vertex 3 to 7") == {"vertices": [3, 7], "edges": [(3, 7)], "faces": []}


def test_a_part_of_b_that_grows_from_a_point_is_checked_too():
    # A has one part, B two: the second part of B has no partner and grows from a point; it is open, so the
    # build must refuse it (it used to pass unchecked), naming B's own vertex numbers
    cube, (v, f) = shapes.cube(), shapes.cube(2.0, (5.0, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"B \(part 2 of 2\) is not a valid polyhedron.*not closed") as info:
        pipeline.build(mesh(shapes.icosphere(1)), mesh(cube, (v, f[1:])), pipeline.BuildOptions())
    assert info.value.operand == 1 and min(info.value.elements["vertices"]) >= 8


def test_coincident_parts_are_refused_and_touching_or_crossing_ones_kept():
    cube = shapes.cube()
    # a second copy on the first (a Mirror modifier over a mesh centred on its plane): refused, naming faces
    with pytest.raises(ValueError, match=r"A intersects itself: its loose parts 1 and 2 coincide") as info:
        pipeline.planar_parts(mesh(cube, cube), "A", 0)
    f, g = info.value.elements["faces"]
    assert info.value.operand == 0 and f < 6 <= g
    # face to face (an Array without Merge): two solids whose union is the box
    assert len(pipeline.planar_parts(mesh(cube, shapes.cube(2.0, (2.0, 0.0, 0.0))), "A", 0)) == 2
    # crossing (two cubes pushed into each other, Suzanne's eyes in her head): each part morphs on its own
    assert len(pipeline.planar_parts(mesh(cube, shapes.cube(2.0, (1.0, 0.5, 0.25))), "A", 0)) == 2
    # two clock hands on one plane: their top and bottom faces overlap facing the same way, but neither is a copy
    hands = shapes.box((2.0, 0.2, 0.1), (1.0, 0.0, 0.0)), shapes.box((0.2, 1.5, 0.1), (0.0, 0.75, 0.0))
    assert len(pipeline.planar_parts(mesh(*hands), "A", 0)) == 2
