"""general_boundary(a, b, pip, t) against OpenSCAD's minkowski() of the same non-convex pairs, computed once and
stored (#12: "against OpenSCAD minkowski() results computed once and stored (volume to 1e-6, symmetric Hausdorff
distance ≤ 1e-6 of the size) at several t").

The references (tests/data/openscad_nonconvex.npz, made by cpp/bench/make_openscad_boundary_reference.py with
OpenSCAD 2021.01; what made them in openscad_nonconvex.json) hold the operands exactly as OpenSCAD got them, their
convex pieces (nonconvex.py's) and OpenSCAD's result as float32 triangles.

What the Hausdorff check shows. For two non-convex surfaces the farthest point of one from the other need not be a
vertex (a face over a valley of the other is farthest inside), so each surface is sampled on a grid: every
triangle of it is cut into n×n similar triangles (n = ⌈longest edge / h⌉), and their corners, every vertex among
them, are measured against the other surface's triangles (exact point–triangle distances). Every point of a
triangle whose longest edge is L lies within L/√3 of one of its corners, so every point of the sampled surface is
within δ = h/√3 of a sample, and since the distance to a set is 1-Lipschitz the true one-sided distance is at
most the largest sampled one plus δ. The test asserts the sampled maximum is at most 1e-6 of the diagonal; δ is
SAMPLE_STEP/√3 of it (much larger), so what is proved is: no point of either surface is farther than
1e-6·diag + δ from the other, and no sample or vertex is farther than 1e-6·diag. A difference missed between
samples would be a feature narrower than 2δ with no vertex of either mesh in it; the volume, to 1e-6, bounds
how much such a thin feature can hold. The union-of-pieces oracle (nonconvex.SumOracle, Qhull's half-spaces of
the pieces' sums) checks the reference itself: every OpenSCAD vertex on ∂C(t).
"""
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

import checks
import nonconvex as N
import pipcore
import test_general_boundary as GB  # its triangulation of the faces (merged pieces may be non-convex)
import test_openscad_boundary as OB  # its point–triangle distance and volume (tested there against closed forms)

DATA = Path(__file__).resolve().parents[1] / "data"
REFERENCE = np.load(DATA / "openscad_nonconvex.npz")
INFO = json.loads((DATA / "openscad_nonconvex.json").read_text())
PAIRS = sorted({key.split("/")[0] for key in REFERENCE.files})
CASES = [(pair, t) for pair in PAIRS for t in INFO["ts"]]

#: The issue's bounds. OpenSCAD's float32 output rounds each coordinate by 6e-8 of its size, which moves a vertex
#: by about 4e-8 of the diagonal and the volume by far less than 1e-6 relative (the roundings mostly cancel).
VOLUME_RTOL = 1e-6
HAUSDORFF_OF_DIAGONAL = 1e-6
#: Grid step of the surface samples, of the diagonal (see the module: δ = step/√3 ≈ 1.2 % of the diagonal;
#: 20,000-60,000 samples a surface). Every vertex is a sample whatever the step.
SAMPLE_STEP = 0.02
#: Cases general_boundary cannot do reliably yet: (pair, t) → reason (xfails that may only raise GeometryError: a
#: wrong answer still fails; where the pieces happen to close, every check runs and passes).
NOT_YET = {}


def case(pair, t):
    """The test's parameters for (pair, t), with its xfail mark."""
    marks = []
    if (pair, t) in NOT_YET:
        marks = [pytest.mark.xfail(strict=False, raises=pipcore.GeometryError, reason=NOT_YET[pair, t])]
    return pytest.param(pair, t, marks=marks, id=f"{pair}-{t}")


def operand(pair, label):
    vertices = REFERENCE[f"{pair}/{label}_vertices"]
    faces = checks.split_faces(REFERENCE[f"{pair}/{label}_sizes"], REFERENCE[f"{pair}/{label}_indices"])
    return pipcore.Polyhedron(vertices, faces)


def pieces(pair, label):
    """The operand's convex pieces (vertex arrays) as the generator took them from nonconvex.py."""
    ends = np.cumsum(REFERENCE[f"{pair}/{label}_piece_sizes"])
    points = REFERENCE[f"{pair}/{label}_pieces"]
    return [points[end - size:end] for size, end in zip(REFERENCE[f"{pair}/{label}_piece_sizes"], ends)]


def openscad(pair, t):
    """(vertices (V,3) float64, triangles (T,3)) of OpenSCAD's C(t)."""
    return REFERENCE[f"{pair}/t{t}/vertices"].astype(np.float64), REFERENCE[f"{pair}/t{t}/triangles"]


_SOLIDS = {}


def solid(pair, t):
    """(vertices, fan triangles) of general_boundary at t, a closed oriented 2-manifold. Kept for the module,
    and so is a GeometryError (raised again): two tests read each solid."""
    if (pair, t) not in _SOLIDS:
        a, b = operand(pair, "a"), operand(pair, "b")
        try:
            boundary = pipcore.general_boundary(a, b, pipcore.interpolate(a, b, method="general"), t)
        except pipcore.GeometryError as error:
            _SOLIDS[pair, t] = error
        else:
            _SOLIDS[pair, t] = (np.asarray(boundary.vertices, dtype=np.float64),
                                GB.triangles(boundary)[1],
                                N.directed_edge_problems(checks.faces_of(boundary)))
    if isinstance(_SOLIDS[pair, t], Exception):
        raise _SOLIDS[pair, t]
    vertices, triangles, problems = _SOLIDS[pair, t]
    assert problems == []
    return vertices, triangles


def grid_samples(vertices, triangles, step):
    """Corners of each triangle cut into n×n similar ones, n = ⌈longest edge / step⌉ (its vertices included)."""
    corners = vertices[triangles]
    longest = np.max([np.linalg.norm(corners[:, i] - corners[:, (i + 1) % 3], axis=1) for i in range(3)], axis=0)
    cuts = np.maximum(1, np.ceil(longest / step)).astype(int)
    out = []
    for n in np.unique(cuts):
        i, j = np.array([(i, j) for i in range(n + 1) for j in range(n + 1 - i)]).T / n
        c = corners[cuts == n]
        out.append((c[:, None, 0] + i[None, :, None] * (c[:, None, 1] - c[:, None, 0])
                    + j[None, :, None] * (c[:, None, 2] - c[:, None, 0])).reshape(-1, 3))
    return np.concatenate(out)


def distance_to_surface(points, vertices, triangles, enough=0.0, near=4, chunk=4096):
    """(P,) for each point an upper bound on its distance to the surface of the triangles, exact wherever it
    exceeds ``enough`` (enough = 0: exact everywhere). The triangles are grouped by radius (around their
    centroid, in powers of 2, the smallest together), with a k-d tree of each group's centroids. The bound u is
    the nearest of the triangles whose centroids are the ``near`` nearest in each group; where u exceeds
    ``enough`` every triangle that can be nearer is measured: one within u has its centroid within u + its
    radius, so in each group the centroids within u + the group's largest radius."""
    corners = vertices[triangles]
    centroids = corners.mean(axis=1)
    radii = np.linalg.norm(corners - centroids[:, None, :], axis=2).max(axis=1)
    level = np.floor(np.log2(np.maximum(radii, radii.max() / 16)))  # at most 5 groups: one pass each
    groups = [np.flatnonzero(level == value) for value in np.unique(level)]
    trees = [(cKDTree(centroids[g]), g, radii[g].max()) for g in groups]
    best = np.full(len(points), np.inf)
    for tree, members, _ in trees:
        k = min(near, len(members))
        for start in range(0, len(points), chunk):
            p = points[start:start + chunk]
            _, nearest = tree.query(p, k=k)
            ids = members[nearest.reshape(len(p), k)].ravel()
            d = OB.point_triangle_distance(np.repeat(p, k, axis=0), corners[ids]).reshape(len(p), k).min(axis=1)
            best[start:start + len(p)] = np.minimum(best[start:start + len(p)], d)
    far = np.flatnonzero(best > enough)
    for tree, members, reach in trees:
        for start in range(0, len(far), chunk):
            rows = far[start:start + chunk]
            lists = tree.query_ball_point(points[rows], best[rows] + reach)
            point = np.repeat(rows, [len(found) for found in lists])
            ids = members[np.concatenate(lists).astype(int)]
            np.minimum.at(best, point, OB.point_triangle_distance(points[point], corners[ids]))
    return best


def one_sided(mesh_a, mesh_b, step, enough):
    """The largest distance from mesh_a's grid samples (its vertices among them) to mesh_b's surface: exact when
    it exceeds ``enough``, else an upper bound at most ``enough``."""
    return distance_to_surface(grid_samples(*mesh_a, step), *mesh_b, enough=enough).max()


def test_the_reference_covers_the_cases():
    assert PAIRS == ["tori6x4_turned", "torus12x8_cube", "torus24x12_f32_cube", "u_prism_turned_box"]
    assert INFO["ts"] == [0.25, 0.5, 0.8] and INFO["openscad"].startswith("OpenSCAD version")


@pytest.mark.parametrize("pair, t", CASES)
def test_the_reference_is_on_the_union_of_pieces(pair, t):
    """OpenSCAD's vertices lie on ∂C(t) by the oracle (depth 0 on the boundary; inside, minus a lower bound on
    the distance to it; outside, a lower bound on the distance to C(t))."""
    vertices, _ = openscad(pair, t)
    oracle = N.SumOracle(pieces(pair, "a"), pieces(pair, "b"), t)
    assert np.abs(oracle.depth(vertices)).max() <= HAUSDORFF_OF_DIAGONAL * oracle.diag


@pytest.mark.parametrize("pair, t", [case(pair, t) for pair, t in CASES])
def test_volume_is_openscads(pair, t):
    want = OB.triangle_volume(*openscad(pair, t))
    assert OB.triangle_volume(*solid(pair, t)) == pytest.approx(want, rel=VOLUME_RTOL)


@pytest.mark.parametrize("pair, t", [case(pair, t) for pair, t in CASES])
def test_surface_is_openscads(pair, t):
    reference = openscad(pair, t)
    diagonal = OB.diagonal(reference[0])
    ours = solid(pair, t)
    step, tol = SAMPLE_STEP * diagonal, HAUSDORFF_OF_DIAGONAL * diagonal
    assert one_sided(ours, reference, step, tol) <= tol, "a point of ours is off OpenSCAD's surface"
    assert one_sided(reference, ours, step, tol) <= tol, "a point of OpenSCAD's is off our surface"


@pytest.mark.parametrize("pair", [pair for pair in PAIRS if (pair, 0.5) not in NOT_YET])
def test_the_comparison_sees_a_wrong_t(pair):
    """The checks tell C(0.5) from C(0.502): a check that cannot fail checks nothing. (OpenSCAD's vertices alone
    are enough to show a large distance: they are among the samples, and their exact distances are a lower
    bound on the largest.)"""
    a, b = operand(pair, "a"), operand(pair, "b")
    boundary = pipcore.general_boundary(a, b, pipcore.interpolate(a, b, method="general"), 0.502)
    wrong = GB.triangles(boundary)
    reference = openscad(pair, 0.5)
    diagonal = OB.diagonal(reference[0])
    assert distance_to_surface(reference[0], *wrong).max() > 100 * HAUSDORFF_OF_DIAGONAL * diagonal
    assert OB.triangle_volume(*wrong) != pytest.approx(OB.triangle_volume(*reference), rel=VOLUME_RTOL)


def test_grid_samples_cover_every_triangle_within_the_bound():
    """Random points on the triangles are within step/√3 of a sample (the bound the module relies on)."""
    rng = np.random.default_rng(2)
    vertices, triangles = openscad("torus12x8_cube", 0.5)
    step = 0.05
    samples = grid_samples(vertices, triangles, step)
    r = rng.random((3000, 2))
    r[r.sum(axis=1) > 1] = 1 - r[r.sum(axis=1) > 1]
    c = vertices[triangles[rng.integers(len(triangles), size=len(r))]]
    points = c[:, 0] + r[:, :1] * (c[:, 1] - c[:, 0]) + r[:, 1:] * (c[:, 2] - c[:, 0])
    gap, _ = cKDTree(samples).query(points)
    assert gap.max() <= step / np.sqrt(3.0)
    assert np.isin(vertices.view("f8,f8,f8"), samples.view("f8,f8,f8")).all()


def test_distance_to_surface_is_the_brute_force_minimum():
    rng = np.random.default_rng(4)
    vertices, triangles = openscad("tori6x4_turned", 0.5)
    points = rng.normal(size=(60, 3))
    brute = [OB.point_triangle_distance(np.repeat(p[None], len(triangles), axis=0), vertices[triangles]).min()
             for p in points]
    assert distance_to_surface(points, vertices, triangles, chunk=16) == pytest.approx(brute, abs=0)
    bounds = distance_to_surface(points, vertices, triangles, enough=0.3, near=2)
    assert (bounds >= np.asarray(brute)).all()
    assert bounds[bounds > 0.3] == pytest.approx(np.asarray(brute)[bounds > 0.3], abs=0)
