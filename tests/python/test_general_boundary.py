"""general_boundary(a, b, pip, t): the exact solid of a PIP of non-convex shapes at one t (#12).

References, none of them pipcore: the shapes of nonconvex.py are unions of convex pieces, so C(t) is the union
of the hulls of (1-t)·Aᵢ ⊕ t·Bⱼ (SumOracle, Qhull's half-spaces), and for the rectilinear prisms ⊕ a box it
is a union of boxes whose volume inclusion-exclusion gives exactly. Checked: a closed, oriented 2-manifold;
every point sampled on its faces on ∂C(t) (the oracle's depth within 1e-9 of the diagonal); every point
sampled on the true boundary within 1e-9 of the mesh (so nothing of ∂C(t) is missing); the volume.
"""
import numpy as np
import pytest

import nonconvex as N
import pipcore
import shapes as S

DIST_TOL = 1e-9  # of the oracle's diagonal: rounded sums of coordinates of size ~1 (1e-16), far below
VOLUME_RTOL = 1e-9


def polyhedron(shape):
    return pipcore.Polyhedron(np.asarray(shape.vertices, dtype=np.float64), [list(f) for f in shape.faces])


def box(lo, hi):
    v, f = S.cube(1.0, (0.0, 0.0, 0.0))
    v = np.asarray(v, dtype=np.float64)
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    v = lo + (v + 0.5) * (hi - lo)
    return N.Shape("box", v, [list(x) for x in f], [v], float(np.prod(hi - lo)))


def faces_of(bd):
    sizes, index = np.asarray(bd.face_sizes), np.asarray(bd.face_indices)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    return [list(index[s:s + n]) for s, n in zip(starts, sizes)]


def ear_clip(v, face):
    """Triangles of a planar polygon (any simple one, corners on straight sides included): cut off a corner
    whose triangle turns the polygon's way and holds no other corner, until three are left. Turns are judged
    by their angle (1e-12 rad, far above the rounding of doubles), not their area: the exact solid of a float32
    pair has corners 1e-8 apart on faces of size 1."""
    p = v[face]
    n = np.cross(p - p.mean(0), np.roll(p, -1, axis=0) - p.mean(0)).sum(0)  # Newell: the polygon's normal
    n = n / max(np.linalg.norm(n), 1e-300)  # (0 on a face of no area: no turns)
    ring, out = list(range(len(face))), []
    eps = 1e-12

    def turn(a, b, c):  # the sine of the turn at b, times |ab|·|bc|, and its tolerance
        ab, bc = p[b] - p[a], p[c] - p[b]
        return np.dot(np.cross(ab, bc), n), eps * np.linalg.norm(ab) * np.linalg.norm(bc)

    while len(ring) > 3:
        for k in range(len(ring)):
            a, b, c = ring[k - 1], ring[k], ring[(k + 1) % len(ring)]
            s, tol = turn(a, b, c)
            if abs(s) <= tol and np.dot(p[b] - p[a], p[c] - p[b]) > 0:
                break  # a corner on a straight side: a triangle with no area
            if s <= 0:
                continue
            others = [q for q in ring if q not in (a, b, c)]
            inside = [all(turn(x, y, q)[0] >= -turn(x, y, q)[1] for x, y in ((a, b), (b, c), (c, a)))
                      for q in others]
            if not any(inside):
                break
        else:
            raise AssertionError(f"no ear in a face of {len(face)} corners: not a simple polygon")
        out.append((face[a], face[b], face[c]))
        ring.pop(k)
    out.append(tuple(face[q] for q in ring))
    return out


def triangles(bd):
    v = np.asarray(bd.vertices)
    tris = [t for f in faces_of(bd) for t in (ear_clip(v, f) if len(f) > 3 else [tuple(f)])]
    return v, np.asarray(tris)


def volume(bd):
    v, t = triangles(bd)
    return float(np.einsum("ij,ij->i", v[t[:, 0]], np.cross(v[t[:, 1]], v[t[:, 2]])).sum() / 6.0)


def surface_samples(bd, rng, n):
    v, t = triangles(bd)
    area = 0.5 * np.linalg.norm(np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]), axis=1)
    k = rng.choice(len(t), size=n, p=area / area.sum())
    r1, r2 = rng.random(n), rng.random(n)
    flip = r1 + r2 > 1
    r1[flip], r2[flip] = 1 - r1[flip], 1 - r2[flip]
    a, b, c = v[t[k, 0]], v[t[k, 1]], v[t[k, 2]]
    return a + r1[:, None] * (b - a) + r2[:, None] * (c - a)


def distance_to_triangles(points, v, t, chunk=64):
    """The distance from each point to the nearest triangle (brute force, exact formula per region)."""
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    out = np.empty(len(points))
    for s in range(0, len(points), chunk):
        p = points[s:s + chunk, None, :]
        best = np.full(p.shape[0], np.inf)
        n = np.cross(b - a, c - a)
        nn = np.linalg.norm(n, axis=1)
        n = np.divide(n, nn[:, None], out=np.zeros_like(n), where=nn[:, None] > 0)
        d_plane = np.einsum("pti,ti->pt", p - a[None], n)
        proj = p - d_plane[..., None] * n[None]
        inside = np.broadcast_to(nn > 0, d_plane.shape).copy()  # a fan's triangle of collinear corners: edges only
        for u, w in ((a, b), (b, c), (c, a)):
            inside &= np.einsum("pti,ti->pt", np.cross(w - u, proj - u[None]), n) >= 0
        cand = np.where(inside, np.abs(d_plane), np.inf)
        for u, w in ((a, b), (b, c), (c, a)):  # distances to the edges
            e = w - u
            s_ = np.clip(np.einsum("pti,ti->pt", p - u[None], e) / np.einsum("ti,ti->t", e, e), 0, 1)
            q = u[None] + s_[..., None] * e[None]
            cand = np.minimum(cand, np.linalg.norm(p - q, axis=2))
        best = np.minimum(best, cand.min(axis=1))
        out[s:s + chunk] = best
    return out


def check_solid(bd, oracle, rng, samples=400, dist_tol=DIST_TOL):
    assert N.directed_edge_problems(faces_of(bd)) == []
    assert volume(bd) > 0
    tol = dist_tol * oracle.diag
    on_faces = surface_samples(bd, rng, 4 * samples)
    depth = oracle.depth(on_faces)
    assert np.abs(depth).max() <= tol, f"a face point is {np.abs(depth).max() / oracle.diag:.2e} off ∂C(t)"
    truth, _, _ = oracle.sample_boundary(rng, samples, margin=1e-7 * oracle.diag)
    v, t = triangles(bd)
    gap = distance_to_triangles(truth, v, t)
    assert gap.max() <= tol, f"a point of ∂C(t) is {gap.max() / oracle.diag:.2e} from the solid"


RECTILINEAR = {"L": N.l_shape, "U": N.u_shape, "cross": N.cross_shape, "comb": N.comb}


@pytest.mark.parametrize("name", sorted(RECTILINEAR))
@pytest.mark.parametrize("t", [0.25, 0.5, 0.8])
def test_rectilinear_prism_and_box_volume_is_the_union_of_boxes(name, t):
    shape, other = RECTILINEAR[name](), box((-0.3, -0.2, -0.1), (0.4, 0.5, 0.45))
    a, b = polyhedron(shape), polyhedron(other)
    bd = pipcore.general_boundary(a, b, pipcore.interpolate(a, b, method="general"), t)
    lo, hi = np.asarray(other.vertices).min(0), np.asarray(other.vertices).max(0)
    boxes = [((1 - t) * p.min(0) + t * lo, (1 - t) * p.max(0) + t * hi) for p in map(np.asarray, shape.pieces)]
    assert volume(bd) == pytest.approx(N.union_volume_of_boxes(boxes), rel=VOLUME_RTOL)
    check_solid(bd, N.SumOracle(shape.pieces, other.pieces, t), np.random.default_rng(7), samples=200)
    assert same_face_neighbours(bd) == [], "pieces of one PIP face left apart across an edge"


def same_face_neighbours(bd):
    """Edges whose two faces come from one PIP face (merged pieces have none, unless a hole kept them apart)."""
    origin, side = np.asarray(bd.face_origins), {}
    for f, face in enumerate(faces_of(bd)):
        for a, b in zip(face, face[1:] + face[:1]):
            side[(a, b)] = f
    return [(a, b) for (a, b), f in side.items() if (b, a) in side and origin[side[(b, a)]] == origin[f]]


def test_rotated_prism_and_box():
    rng = np.random.default_rng(3)
    shape = N.u_shape().transformed(S.random_rotation(rng), (0.2, -0.1, 0.3))
    other = box((-0.25, -0.25, -0.25), (0.25, 0.25, 0.25)).transformed(S.random_rotation(rng))
    a, b = polyhedron(shape), polyhedron(other)
    bd = pipcore.general_boundary(a, b, pipcore.interpolate(a, b, method="general"), 0.4)
    check_solid(bd, N.SumOracle(shape.pieces, other.pieces, 0.4), rng)


@pytest.mark.parametrize("t", [0.5, 0.3])
def test_blender_torus_and_cube(t):
    """The issue's case: a 24×12 torus as Blender makes it ⊕ a cube; its faces are bent by rounding."""
    torus, cube = N.round_torus(24, 12), box((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5))
    a, b = polyhedron(torus), polyhedron(cube)
    pip = pipcore.interpolate(a, b, method="general")
    bd = pipcore.general_boundary(a, b, pip, t)
    check_solid(bd, N.SumOracle(torus.pieces, cube.pieces, t), np.random.default_rng(11))
    assert set(np.asarray(bd.face_origins)) <= set(range(pip.num_faces))


@pytest.mark.parametrize("segments, turn", [(3, 0.3), (6, 0.0)])
def test_flat_topped_torus_and_parallel_cube(segments, turn):
    """A torus with 6 minor segments has flat rings on top and bottom, bent in the last bit (sin 60° ≠ sin 120° in
    double): with a cube's parallel faces the superset holds stacks of faces coplanar but for rounding."""
    c, s = np.cos(turn), np.sin(turn)
    torus = N.round_torus(segments, 6)
    cube = box((-1, -1, -1), (1, 1, 1)).transformed(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]), (3, 0, 0.2))
    a, b = polyhedron(torus), polyhedron(cube)
    bd = pipcore.general_boundary(a, b, pipcore.interpolate(a, b, method="general"), 0.5)
    check_solid(bd, N.SumOracle(torus.pieces, cube.pieces, 0.5), np.random.default_rng(13))


def test_two_tori():
    rng = np.random.default_rng(5)
    ta, tb = N.round_torus(12, 8), N.round_torus(12, 8, rotation=S.random_rotation(rng))
    a, b = polyhedron(ta), polyhedron(tb)
    bd = pipcore.general_boundary(a, b, pipcore.interpolate(a, b, method="general"), 0.5)
    check_solid(bd, N.SumOracle(ta.pieces, tb.pieces, 0.5), rng)


@pytest.mark.parametrize("t", [0.25, 0.5, 0.8])
@pytest.mark.parametrize("segments", [(6, 4), (12, 8)])
def test_float32_tori(segments, t):
    """Two tori rounded to float32 as Blender stores them (quads bent by ~1e-8, far above the weld): the general
    method's superset, decided within its tolerances, misses the exact sum's thin strips there, and the solid
    closes only with the exact sums near_sums adds (GeometryError before). The oracle's pieces are hulls of the
    rounded cross-sections, which differ from the rounded quads by their bend: 1e-7 of the diagonal is checked."""
    rng = np.random.default_rng(5)
    ta = N.round_torus(*segments, float32=True)
    tb = N.round_torus(*segments, 0.5, 0.2, float32=True, rotation=S.random_rotation(rng))
    a, b = polyhedron(ta), polyhedron(tb)
    bd = pipcore.general_boundary(a, b, pipcore.interpolate(a, b, method="general"), t)
    check_solid(bd, N.SumOracle(ta.pieces, tb.pieces, t), rng, samples=200, dist_tol=1e-7)


@pytest.mark.parametrize("segments, cube, t", [((24, 12), 1.0, 0.25), ((24, 12), 1.0, 0.5), ((24, 12), 1.0, 0.8),
                                               ((12, 6), 2.0, 0.5)])
def test_float32_torus_and_axis_aligned_cube(segments, cube, t):
    """A float32 torus ⊕ an axis-aligned cube: level rings tilted by rounding against the cube's faces, flat stacks
    (the 12×6 torus's rings are flat), pieces narrower than a double's rounding; closed by the exact pass (a weld
    of 1e-15 of the size, or none). GeometryError before (t = 0.25 until joining stopped taking a point whose
    distance to an edge rounds to 0 for a point on it). No two vertices may be one point in doubles: the solid
    must be a mesh its doubles can hold (with no weld first, t = 0.5 gave a face with corners 1e-17 apart)."""
    torus = N.round_torus(*segments, float32=True)
    shift = (3, 0, 0.2) if segments == (12, 6) else (0, 0, 0)
    box_ = box((-cube / 2,) * 3, (cube / 2,) * 3).transformed(np.eye(3), shift)
    a, b = polyhedron(torus), polyhedron(box_)
    bd = pipcore.general_boundary(a, b, pipcore.interpolate(a, b, method="general"), t)
    check_solid(bd, N.SumOracle(torus.pieces, box_.pieces, t), np.random.default_rng(17), samples=200, dist_tol=1e-7)
    vertices = np.asarray(bd.vertices)
    assert len(np.unique(vertices, axis=0)) == len(vertices)


def test_float32_torus_turned_against_a_box():
    """A float32 8×6 torus turned and moved against a box, t = ½ (found by a random search against the oracle):
    with flat stacks cut the short way (the higher of two coplanar faces along the lower's edges only) no pass
    closes, sub-double slivers of the exact sums leaving two edges open; general_boundary then cuts them both
    ways, as it always did (GeometryError without that fallback)."""
    turn = np.array([[0.24036255, -0.78842979, -0.56621932], [0.86947019, 0.43421889, -0.23553247],
                     [0.43156394, -0.43569763, 0.78988615]])
    torus = N.round_torus(8, 6, float32=True).transformed(turn, (0.10706610, 0.03162427, -0.27914041))
    box_ = box((-0.3, -0.2, -0.25), (0.3, 0.2, 0.25))
    a, b = polyhedron(box_), polyhedron(torus)
    bd = pipcore.general_boundary(a, b, pipcore.interpolate(a, b, method="general"), 0.5)
    assert N.directed_edge_problems(faces_of(bd)) == []
    check_solid(bd, N.SumOracle(box_.pieces, torus.pieces, 0.5), np.random.default_rng(19), samples=200, dist_tol=1e-7)


def test_convex_pair_matches_the_convex_boundary():
    iv, if_ = S.icosphere(2)
    ico = pipcore.Polyhedron(np.asarray(iv, dtype=np.float64), [list(x) for x in if_])
    v, f = S.cube(1.0, (0.1, 0.0, 0.0))
    cube = pipcore.Polyhedron(np.asarray(v, dtype=np.float64), [list(x) for x in f])
    exact = pipcore.interpolate(ico, cube, method="convex").boundary(0.4)
    bd = pipcore.general_boundary(ico, cube, pipcore.interpolate(ico, cube, method="general"), 0.4)
    assert N.directed_edge_problems(faces_of(bd)) == []
    assert volume(bd) == pytest.approx(volume(exact), rel=VOLUME_RTOL)


@pytest.mark.parametrize("t", [0.0, 1.0, -0.5, float("nan")])
def test_t_must_be_inside(t):
    a = polyhedron(N.l_shape())
    b = polyhedron(box((0, 0, 0), (1, 1, 1)))
    with pytest.raises(ValueError, match="strictly between 0 and 1"):
        pipcore.general_boundary(a, b, pipcore.interpolate(a, b, method="general"), t)



def test_family_arrays_give_the_same_solid():
    """general_family_boundary reads the PIP back from arrays, as Apply at Frame reads it from a mesh."""
    shape, other = N.u_shape(), box((-0.3, -0.2, -0.1), (0.4, 0.5, 0.45))
    a, b = polyhedron(shape), polyhedron(other)
    pip = pipcore.interpolate(a, b, method="general")
    kinds = np.asarray(pip.face_kinds, dtype=np.int32)
    bd = pipcore.general_family_boundary(a, b, np.stack([pip.v0, pip.v1]), pip.sources, pip.face_sizes,
                                         pip.face_indices, np.stack([kinds // 3, kinds % 3], axis=1), 0.6)
    direct = pipcore.general_boundary(a, b, pip, 0.6)
    assert N.directed_edge_problems(faces_of(bd)) == []
    assert volume(bd) == pytest.approx(volume(direct), rel=VOLUME_RTOL)
    assert sorted(np.asarray(bd.face_origins)) == sorted(np.asarray(direct.face_origins))
    with pytest.raises(ValueError, match=r"\(2, M, 3\)"):
        pipcore.general_family_boundary(a, b, np.stack([pip.v0, pip.v1, pip.v0]), np.c_[pip.sources, pip.sources[:, 0]],
                                        pip.face_sizes, pip.face_indices, np.zeros((pip.num_faces, 3), np.int32), 0.6)


def test_progress_and_cancel():
    torus, cube = N.round_torus(24, 12), box((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5))
    a, b = polyhedron(torus), polyhedron(cube)
    pip = pipcore.interpolate(a, b, method="general")
    token = pipcore.CancelToken()
    token.cancel()
    with pytest.raises(pipcore.Cancelled):
        pipcore.general_boundary(a, b, pip, 0.5, cancel=token)
    seen = []
    with pytest.raises(pipcore.Cancelled):
        pipcore.general_boundary(a, b, pip, 0.5, progress=lambda n: seen.append(n) or len(seen) < 2)
    assert len(seen) == 2 and 0 < seen[0] < seen[1]


@pytest.mark.parametrize("float32", [False, True])
def test_the_solid_is_a_valid_polyhedron_again(float32):
    """The solid of a float32 torus 12×6 ⊕ cube, as it is and rounded to float32 as Blender stores Apply at Frame's
    mesh, is taken as a shape for another PIP (or a Bézier PIP's next pair step). Its merged faces have runs of
    corners along a shared edge that are straight only up to rounding; the self-intersection test's ear clipping
    took the same sliver ear (three corners of the run) in both faces and refused it ("faces 16 and 82 cross")."""
    torus, cube = N.round_torus(12, 6, float32=True), box((-0.5,) * 3, (0.5,) * 3)
    a, b = polyhedron(torus), polyhedron(cube)
    pip = pipcore.interpolate(a, b, method="general")
    for t in (0.3, 0.5):
        bd = pipcore.general_boundary(a, b, pip, t)
        vertices = np.asarray(bd.vertices)
        if float32:
            vertices = vertices.astype(np.float32).astype(np.float64)
        again = pipcore.Polyhedron.from_arrays(vertices, np.asarray(bd.face_sizes, dtype=np.int32),
                                               np.asarray(bd.face_indices, dtype=np.int32))
        assert again.volume == pytest.approx(volume(bd), rel=1e-6)
