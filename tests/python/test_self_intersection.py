"""pipcore.self_intersections and Polyhedron's refusal of self-intersecting meshes (issue #11).

Before: a vertex pushed through the opposite face, two overlapping cubes in one mesh and a spindle torus were
accepted, and a prism over a doubly wound heptagram was even reported convex. The reference for the pairs is a
brute-force triangle-triangle test in exact rationals (fractions.Fraction, separating axes), written here
without pipcore, on pairs of random convex hulls from scipy (Qhull) that overlap, touch or stand apart.
"""
import functools
import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.spatial import ConvexHull

import nonconvex as N
import pipcore
import shapes as S

GeometryError = pipcore.GeometryError


def loops(vertices, faces):
    v = np.asarray(vertices, dtype=np.float64)
    return v, np.array([len(f) for f in faces], np.int32), np.array([i for f in faces for i in f], np.int32)


def pairs(vertices, faces, limit=10**6):
    return [tuple(p) for p in pipcore.self_intersections(*loops(vertices, faces), limit=limit).tolist()]


def joined(a, b):
    """Two meshes as one, the second's vertices and faces numbered after the first's."""
    (va, fa), (vb, fb) = a, b
    n = len(va)
    return np.vstack([va, vb]), [list(f) for f in fa] + [[i + n for i in f] for f in fb]


# ---------------------------------------------------------------------------------------------- reference

def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _normal(t):
    return _cross(_sub(t[1], t[0]), _sub(t[2], t[0]))


def closed_triangles_meet(t, u):
    """Exact: two closed, non-degenerate triangles (3-tuples of Fraction 3-tuples) share a point. By the
    separating axis theorem they are disjoint iff their projections on one of these axes do not overlap: the
    two normals, the nine cross products of an edge of each, and the in-plane edge normals (n × e) of each,
    which decide coplanar pairs."""
    et = [_sub(t[(i + 1) % 3], t[i]) for i in range(3)]
    eu = [_sub(u[(i + 1) % 3], u[i]) for i in range(3)]
    nt, nu = _normal(t), _normal(u)
    axes = [nt, nu] + [_cross(a, b) for a in et for b in eu] + [_cross(nt, e) for e in et] + [_cross(nu, e) for e in eu]
    for axis in axes:
        if axis == (0, 0, 0):
            continue
        pt = [_dot(axis, p) for p in t]
        pu = [_dot(axis, p) for p in u]
        if max(pt) < min(pu) or max(pu) < min(pt):
            return False
    return True


def reference_pairs(points, tris_a, tris_b):
    """Pairs (i, len(tris_a) + j) of a triangle of A and one of B that meet: O(n²), exact. A and B share no
    vertex, so any common point counts."""
    q = [tuple(Fraction(x) for x in p) for p in points]
    ta = [tuple(q[i] for i in t) for t in tris_a]
    tb = [tuple(q[i] for i in t) for t in tris_b]
    return sorted((i, len(ta) + j) for i, t in enumerate(ta) for j, u in enumerate(tb) if closed_triangles_meet(t, u))


def random_hull(rng, lo, hi, n, offset):
    """The triangles of the hull of n random points on the integer grid of [lo, hi]³ moved by ``offset``, or None
    when Qhull gives a flat hull or a zero-area triangle (a hull with a T-junction is no mesh to test)."""
    p = rng.integers(lo, hi + 1, size=(n, 3)).astype(np.float64) + offset
    try:
        hull = ConvexHull(p)
    except Exception:  # all points coplanar: Qhull refuses
        return None
    for s in hull.simplices:
        if not any(_normal(tuple(tuple(Fraction(x) for x in p[i]) for i in s))):
            return None
    return p, [list(map(int, s)) for s in hull.simplices]


@functools.lru_cache(maxsize=None)
def hull_pair_cases(count=60):
    """(points, triangles of A, triangles of B) for random hulls: A on the integer grid, B on the grid moved by
    a half (so they share no vertex, yet their faces can lie in one plane, touch at a point, or overlap), placed
    to overlap, to touch or to stand apart."""
    rng = np.random.default_rng(11)
    out = []
    while len(out) < count:
        a = random_hull(rng, 0, 4, 8, 0.0)
        shift = (rng.integers(-2, 5), rng.integers(-2, 3), rng.integers(-2, 3))
        b = random_hull(rng, 0, 3, 7, np.array(shift, dtype=np.float64) + 0.5)
        if a is None or b is None:
            continue
        (pa, ta), (pb, tb) = a, b
        out.append((np.vstack([pa, pb]), ta, [[i + len(pa) for i in t] for t in tb]))
    return out


@pytest.mark.parametrize("case", range(60))
def test_pairs_match_exact_brute_force_on_random_hulls(case):
    points, ta, tb = hull_pair_cases()[case]
    expected = reference_pairs(points, ta, tb)
    assert pairs(points, ta + tb) == expected  # nothing within one hull, every crossing or contact between


def test_random_hull_cases_cover_contact_and_separation():
    """The cases above are not all of one kind: some meet, some do not, some only touch in a plane."""
    kinds = set()
    for points, ta, tb in hull_pair_cases():
        kinds.add(len(reference_pairs(points, ta, tb)) > 0)
    assert kinds == {True, False}


def test_pairs_match_brute_force_on_random_real_hulls():
    """Hulls of points with arbitrary double coordinates, overlapping by various amounts: generic crossings."""
    rng = np.random.default_rng(5)
    for _ in range(15):
        pa, pb = rng.standard_normal((9, 3)), rng.standard_normal((9, 3)) + rng.uniform(0, 3, 3)
        ta, tb = ConvexHull(pa).simplices.tolist(), ConvexHull(pb).simplices.tolist()
        points = np.vstack([pa, pb])
        tb = [[i + len(pa) for i in t] for t in tb]
        assert pairs(points, ta + tb) == reference_pairs(points, ta, tb)


# ---------------------------------------------------------------------------------------------- refused

def _pushed_through():
    """A triangulated cube whose corner (1, 1, 1) is pushed to (0.9, 0.9, -1.5), through the bottom face."""
    v, f = S.triangulated_cube()
    v = np.array(v, dtype=np.float64)
    v[int(np.argmax(v.sum(axis=1)))] = (0.9, 0.9, -1.5)
    return v, f


def _heptagram_prism():
    """A prism over the star {7/2}: every edge and corner bends outward (it was reported convex), but the cap
    winds twice and side faces k and k + 3 cross."""
    poly = S.regular_polygon(7)
    return S.prism([poly[(2 * k) % 7] for k in range(7)])


def _overlapping_cubes():
    return joined(S.cube(), S.cube(center=(1.0, 0.5, 0.25)))


def _spindle_torus():
    """Blender's torus with minor radius 1.3 > major radius 1: the inner part passes through the axis."""
    t = N.round_torus(24, 12, major=1.0, minor=1.3)
    return t.vertices, t.faces


@pytest.mark.parametrize("make", [_pushed_through, _heptagram_prism, _overlapping_cubes, _spindle_torus],
                         ids=["vertex_pushed_through", "heptagram_prism", "overlapping_cubes", "spindle_torus"])
def test_self_intersecting_meshes_are_refused(make):
    v, f = make()
    found = pairs(v, f)
    assert found
    with pytest.raises(GeometryError) as error:
        pipcore.Polyhedron(v, f)
    first = found[0]
    assert str(error.value) == (f"the polyhedron intersects itself: {len(found)} pairs of faces cross, "
                                f"e.g. faces {first[0]} and {first[1]}")


def test_no_pip_from_a_mesh_pushed_through_itself():
    """Building any PIP starts with the Polyhedron, so every method stops at the GeometryError."""
    v, f = _pushed_through()
    for method in ("auto", "convex", "general"):
        with pytest.raises(GeometryError, match="intersects itself"):
            pipcore.interpolate(pipcore.Polyhedron(v, f), pipcore.Polyhedron(*S.cube()), method=method)


def test_heptagram_prism_side_faces_cross():
    found = set(pairs(*_heptagram_prism()))
    for k in range(7):  # faces 0, 1 are the caps; side face k is face 2 + k
        f, g = 2 + k, 2 + (k + 3) % 7
        assert (min(f, g), max(f, g)) in found


def _face_key(v, face):
    return tuple(sorted(tuple(v[i]) for i in face))


def test_coincident_cubes_from_a_mirror():
    """A Mirror modifier on a cube centred on the mirror plane: a second, reflected cube on the first. Welded,
    every face is there twice: refused (not 2-manifold); the pairs are each face and its twin, found by position."""
    v, f = S.cube()
    mirrored = (np.asarray(v) * (-1.0, 1.0, 1.0), [list(reversed(face)) for face in f])
    mv, mf = joined((np.asarray(v, dtype=np.float64), f), mirrored)
    with pytest.raises(GeometryError):
        pipcore.Polyhedron(mv, mf)
    twins = sorted((i, j) for i, j in itertools.combinations(range(len(mf)), 2)
                   if _face_key(mv, mf[i]) == _face_key(mv, mf[j]))
    assert len(twins) == 6
    assert pairs(mv, mf) == twins


def test_cubes_touching_along_a_face():
    """Decided: two solids sharing a face are a non-manifold union, refused. Their two faces on the shared
    square touch (coincide); the others meet them only along its edges, which welding shares."""
    mv, mf = joined(S.cube(), S.cube(center=(2.0, 0.0, 0.0)))
    with pytest.raises(GeometryError, match="not 2-manifold"):
        pipcore.Polyhedron(mv, mf)
    on_plane = [i for i, face in enumerate(mf) if np.all(mv[face][:, 0] == 1.0)]
    assert len(on_plane) == 2
    assert tuple(on_plane) in pairs(mv, mf)
    # 1e-6 apart (beyond the weld distance, 1.2e-7 of the diagonal) they do not touch.
    assert pairs(*joined(S.cube(), S.cube(center=(2.0 + 1e-6, 0.0, 0.0)))) == []


# ---------------------------------------------------------------------------------------------- accepted

@functools.lru_cache(maxsize=None)
def _library_shapes_cached():
    return _library_shapes()


def _library_shapes():
    rot = S.random_rotation(np.random.default_rng(3))
    out = {
        "cube": S.cube(), "triangulated_cube": S.triangulated_cube(), "cylinder": S.cylinder(48),
        "cone": S.cone(24), "l_prism": S.l_prism(), "tetrahedron": S.tetrahedron(), "octahedron": S.octahedron(),
        "uv_sphere": S.uv_sphere(), "icosphere": S.icosphere(3), "box": S.box((3.0, 1.0, 0.5)),
        "rotated_cube_f32": S.rotated_cube(rot), "cylinder_f32": S.transformed(S.cylinder(64), rot, float32=True),
        "torus": N.torus(12).mesh, "round_torus": N.round_torus().mesh,
        "round_torus_f32": N.round_torus(32, 16, rotation=rot, float32=True).mesh,
        "comb": N.comb().mesh, "cross": N.cross_shape().mesh, "u_shape": N.u_shape().mesh,
        "sphere_10k": S.uv_sphere(125, 81),
    }
    # A cube with its top face bent: one top corner lifted by 0.3 (the kernel splits that quad in two).
    v, f = S.cube()
    v = np.array(v, dtype=np.float64)
    v[int(np.argmax(v.sum(axis=1)))] += (0.0, 0.0, 0.3)
    out["cube_bent_face"] = (v, f)
    return out


@pytest.mark.parametrize("name", sorted(_library_shapes()))
def test_valid_solids_have_no_self_intersections(name):
    v, f = _library_shapes_cached()[name]
    assert pairs(v, f) == []
    pipcore.Polyhedron(v, f)  # and construction accepts them


def test_sphere_10k_has_10k_faces():
    v, f = S.uv_sphere(125, 81)
    assert len(f) == 125 * 81


# ---------------------------------------------------------------------------------------------- arguments

def test_result_is_sorted_int32_pairs_cut_at_limit():
    v, f = _overlapping_cubes()
    everything = pipcore.self_intersections(*loops(v, f))
    assert everything.dtype == np.int32 and everything.ndim == 2 and everything.shape[1] == 2
    assert np.all(everything[:, 0] < everything[:, 1])
    assert [tuple(p) for p in everything.tolist()] == sorted(set(map(tuple, everything.tolist())))
    two = pipcore.self_intersections(*loops(v, f), limit=2)
    assert two.tolist() == everything[:2].tolist()
    assert pipcore.self_intersections(*loops(v, f), limit=0).shape == (0, 2)


def test_argument_errors():
    v, s, i = loops(*S.cube())
    with pytest.raises(ValueError, match="limit"):
        pipcore.self_intersections(v, s, i, limit=-1)
    bad = i.copy()
    bad[3] = 99
    with pytest.raises(GeometryError, match="99"):
        pipcore.self_intersections(v, s, bad)
    nan = v.copy()
    nan[2, 1] = math.nan
    with pytest.raises(GeometryError, match="vertex 2"):
        pipcore.self_intersections(nan, s, i)
    with pytest.raises(ValueError, match="integers"):
        pipcore.self_intersections(v, s, i.astype(np.float64))
    with pytest.raises(ValueError):
        pipcore.self_intersections(v[:, :2], s, i)


# ------------------------------------------------------------------- ear clipping of non-convex caps (#11)
# A cap that is not strictly convex is cut by ear clipping that tests each ear only against the corners that are
# not convex (through a grid). A triangle outside the cap would cross the prism's side walls and a region of the
# cap left uncovered would let a needle through unseen: both are checked on random star-shaped caps, in float32
# as Blender stores them, and on a 24,000-gon whose float32 rim wobbles (the case that was O(n²), 15 s).

def prism(ring):
    """A prism of height 2 over the simple counter-clockwise polygon `ring`, in float32 as Blender stores it."""
    ring = np.asarray(ring, np.float32).astype(np.float64)
    if np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1]) < 0:
        ring = ring[::-1]
    n = len(ring)
    v = np.concatenate([np.c_[ring, -np.ones(n)], np.c_[ring, np.ones(n)]])
    faces = [list(range(n))[::-1], list(range(n, 2 * n))] + [[i, (i + 1) % n, n + (i + 1) % n, n + i] for i in range(n)]
    return v, faces, ring


def spiral(rng, n):
    """A spiral arm of random width winding 1.5 to 4 turns: far from star-shaped, so that late ears span turns."""
    turns = rng.uniform(1.5, 4.0)
    theta = np.linspace(0, 2 * np.pi * turns, n // 2)
    r = 0.2 + 0.15 * theta / (2 * np.pi)
    width = 0.1 * rng.uniform(0.3, 0.9) * (1 + 0.2 * rng.uniform(-1, 1, len(theta)))  # turns are 0.15 apart
    outer = np.c_[(r + width) * np.cos(theta), (r + width) * np.sin(theta)]
    inner = np.c_[r * np.cos(theta), r * np.sin(theta)]
    return np.concatenate([inner, outer[::-1]])[::-1]


def comb(rng, n):
    """A comb of n // 4 teeth of random heights and widths on a bar."""
    teeth = max(2, n // 4)
    x = (np.arange(2 * teeth) + rng.uniform(0.1, 0.9, 2 * teeth)) / (2 * teeth)  # teeth and gaps of random width
    top = rng.uniform(0.3, 1.0, teeth)
    pts = [(1.0, -0.1), (1.0, 0.0)]
    for k in range(teeth - 1, -1, -1):
        slant = top[k] * rng.uniform(0.9, 1.0)
        pts += [(x[2 * k + 1], 0.0), (x[2 * k + 1], top[k]), (x[2 * k], slant), (x[2 * k], 0.0)]
    pts += [(0.0, 0.0), (0.0, -0.1)]
    return np.array(pts)


def star(rng, n):
    angle = np.sort(rng.uniform(0, 2 * np.pi, n))
    return np.stack([np.cos(angle), np.sin(angle)], 1) * rng.uniform(0.3, 1.0, n)[:, None]


def inside(ring, p):
    """p strictly inside the polygon (crossing number), in double."""
    x, y = ring[:, 0], ring[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = (y > p[1]) != (yn > p[1])
    at = x + (p[1] - y) * (xn - x) / np.where(yn != y, yn - y, 1)
    return np.count_nonzero(cross & (p[0] < at)) % 2 == 1


def needle_through_top(rng, ring):
    """A thin tetrahedron crossing the top cap (z = 1) at a random point inside the cap, clear of its edges."""
    lo, hi = ring.min(0), ring.max(0)
    e = 1e-6 * np.linalg.norm(hi - lo)
    while True:
        p = rng.uniform(lo, hi)
        if all(inside(ring, p + d) for d in e * 3 * np.array([[0, 0], [1, 1], [-1, 1], [1, -1], [-1, -1]])):
            break
    v = np.array([[p[0] - e, p[1] - e, 0.99], [p[0] + e, p[1] - e, 0.99], [p[0], p[1] + e, 0.99], [p[0], p[1], 1.01]])
    return v, [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]


def needles_in_dents(ring):
    """A thin tetrahedron crossing z = 1 just outside every reflex corner of the cap, in its dent (along the
    bisector of the two edges, whose smaller angle is outside there): outside the prism, and inside any triangle
    that would hold the corner."""
    n, out = len(ring), []
    for i in range(n):
        a, b, c = ring[i - 1], ring[i], ring[(i + 1) % n]
        turn = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
        if turn < -1e-9:
            ua, uc = (a - b) / np.linalg.norm(a - b), (c - b) / np.linalg.norm(c - b)
            d = 1e-4 * min(np.linalg.norm(a - b), np.linalg.norm(c - b))
            half = np.arccos(np.clip(ua @ uc, -1, 1)) / 2  # half the angle outside: p is d·sin(half) off each edge
            p, e = b + d * (ua + uc) / np.linalg.norm(ua + uc), d * np.sin(half) / 10
            out.append(np.array([[p[0] - e, p[1] - e, 0.99], [p[0] + e, p[1] - e, 0.99], [p[0], p[1] + e, 0.99],
                                 [p[0], p[1], 1.01]]))
    return out


@pytest.mark.parametrize("shape", [star, spiral, comb])
@pytest.mark.parametrize("seed", range(6))
def test_non_convex_caps_are_cut_inside_and_whole(shape, seed):
    rng = np.random.default_rng(seed)
    n = int(rng.choice([8, 12, 40, 300, 1000]))
    v, faces, ring = prism(shape(rng, n))
    assert pairs(v, faces) == []
    tet = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]
    dents = needles_in_dents(ring)
    assert dents
    mesh = (v, faces)
    for d in dents:
        mesh = joined(mesh, (d, tet))
    # No cap triangle reaches into a dent (needles of neighbouring dents may cross each other; that is theirs).
    assert [p for p in pairs(*mesh) if p[0] < len(faces)] == []
    nv, nf = needle_through_top(rng, ring)
    found = pairs(*joined((v, faces), (nv, nf)))
    top, needle = 1, set(range(len(faces), len(faces) + 4))
    assert any(a == top and b in needle for a, b in found), (n, found)


def test_float32_24000_gon_cap_is_cut_inside_and_whole():
    rng = np.random.default_rng(7)
    angle = np.arange(24000) * 2 * np.pi / 24000
    v, faces, ring = prism(np.stack([np.cos(angle), np.sin(angle)], 1))
    assert pairs(v, faces) == []
    # Close to the rim, where float32 rounding makes corners reflex.
    for angle in rng.uniform(0, 2 * np.pi, 3):
        p = 0.99999 * np.array([np.cos(angle), np.sin(angle)])
        e = 1e-6
        nv = np.array([[p[0] - e, p[1] - e, 0.99], [p[0] + e, p[1] - e, 0.99], [p[0], p[1] + e, 0.99],
                       [p[0], p[1], 1.01]])
        nf = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]
        found = pairs(*joined((v, faces), (nv, nf)))
        assert any(a == 1 and b >= len(faces) for a, b in found)
