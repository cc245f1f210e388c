"""general_boundary on random non-convex pairs against the union-of-convex-pieces oracle (nonconvex.SumOracle).

Each seed picks two shapes (L, U and cross prisms, a comb, 8×6 and 12×6 tori in float64 or float32, a box), turns
and moves the second (a random rotation, or an exact quarter turn, or neither) and a t; the solid must be closed
and oriented, every face point within 1e-7 of the diagonal of ∂C(t), and every sampled point of ∂C(t) as near the
solid (1e-7: the oracle's pieces are hulls of the float32 tori's rounded cross-sections). Session 11's search over
seeds 0-53 found one pair that the faster cutting of flat stacks did not close (seed 7: the fallback closes it) and
four that no version closed (seeds 12, 14, 47: join put cut points 1e-17 apart in the wrong order along an edge, or
missed one on an edge whose ends have one approximation; 50: the general PIP had no face on the solid's flat top,
a turned float32 torus's top vertex failing its cone test; both fixed in session 12). NOT_YET is xfail only as
GeometryError (a wrong solid still fails). Session 12 searched on to seed 120 (PIP_RANDOM_SEEDS=121): all close and
match but seed 100 (NOT_YET). Tori against tori took 7-30 s (seeds 0, 17, 96, 104) in a pass without a weld that
failed: session 13 runs that pass last where the exact sums make stacks of faces flat within the hair but not in
one plane (solid.cpp, stacked_within), and seed 0 now takes about 2 s (96 took 1 s after session 12's speed-ups);
17 and 104 still take 4-6 s of CPU (most of it cutting flat stacks in the hair-welded pass) and are left out of
the default run. Session 14 closed seed 100 (a float64 12×6 torus ⊕ the same torus in float32, t = ½: its flat
bottom and top are stacks of faces 1e-17 apart, with the true C(t) at the lowest, around needles 1e-8 long) in the
hair-welded pass: a thin edge ⊕ edge strip lying in the stack is flat with it (before, its plane, turned by 1e-9,
stood in front of the stack's pieces and sent their points in front below the hair, inside C(t)); a piece is a
sliver only where it is narrower than the weld (by area, pieces up to four welds wide went and left needle holes);
and join drops the spikes the weld makes at a needle's tip (a face running out to a point and straight back).
Every solid must also be free of faces of no area in doubles (faces_of_no_area): seeds 67, 73 and 83 had needle
faces, slivers ~1e-17 wide that the weld-free pass leaves (solid.cpp, without_needles, now drops them).
"""
import os

import numpy as np
import pytest

import nonconvex as N
import pipcore
import shapes as S
import test_general_boundary as G

MAKERS = [lambda r: N.l_shape(), lambda r: N.u_shape(), lambda r: N.cross_shape(), lambda r: N.comb(),
          lambda r: N.round_torus(8, 6, float32=bool(r.integers(2))),
          lambda r: N.round_torus(12, 6, float32=bool(r.integers(2))),
          lambda r: G.box((-0.3, -0.2, -0.25), (0.3, 0.2, 0.25))]
#: Seeds no version of general_boundary closes yet (xfail as GeometryError only): none since session 14.
NOT_YET = set()
#: Tori against tori, 3-6 s of CPU each and 30-45 s of the oracle's checks: left out of the default run (seeds
#: 0-53), run when PIP_RANDOM_SEEDS is set.
SLOW = {17, 100, 104}
#: Seeds 0..SEEDS-1; PIP_RANDOM_SEEDS=121 runs session 12's longer search (about 5 minutes more: the oracle's checks).
SEEDS = int(os.environ.get("PIP_RANDOM_SEEDS", "54"))
LONG = "PIP_RANDOM_SEEDS" in os.environ


def pair(seed):
    """(A, B, t, rng) of one seed."""
    r = np.random.default_rng(seed)
    ia, ib = r.integers(len(MAKERS), size=2)
    sa, sb = MAKERS[ia](r), MAKERS[ib](r)
    if r.integers(2):
        sb = sb.transformed(S.random_rotation(r), tuple(r.normal(size=3) * 0.3))
    elif r.integers(2):
        sb = sb.transformed(N.exact_quarter_turn(int(r.integers(3))), (0.5, 0.0, 0.25))
    return sa, sb, float(r.choice([0.3, 1 / 3, 0.5, 0.71, 0.125])), r


def seeds():
    for seed in range(SEEDS):
        if seed in SLOW and not LONG:
            continue
        marks = [pytest.mark.xfail(strict=False, raises=pipcore.GeometryError, reason="does not close yet")] \
            if seed in NOT_YET else []
        yield pytest.param(seed, marks=marks, id=f"seed{seed}")


@pytest.mark.parametrize("seed", seeds())
def test_random_pair_matches_the_oracle(seed):
    sa, sb, t, rng = pair(seed)
    a, b = G.polyhedron(sa), G.polyhedron(sb)
    bd = pipcore.general_boundary(a, b, pipcore.interpolate(a, b, method="general"), t)
    assert N.directed_edge_problems(G.faces_of(bd)) == []
    G.check_solid(bd, N.SumOracle(sa.pieces, sb.pieces, t), rng, samples=150, dist_tol=1e-7)
    assert faces_of_no_area(bd) == []


def faces_of_no_area(bd, width=1e-13):
    """The faces narrower than `width` of the solid's diagonal, in doubles: twice the area over the longest
    distance from the first corner (float32 inputs make real features 1e-10 wide, far above)."""
    v = np.asarray(bd.vertices)
    diagonal = np.linalg.norm(v.max(axis=0) - v.min(axis=0))
    out = []
    for f, face in enumerate(G.faces_of(bd)):
        p = v[face] - v[face[0]]
        area = np.linalg.norm(np.cross(p[1:-1], p[2:]).sum(axis=0)) / 2
        if 2 * area <= width * diagonal * np.linalg.norm(p, axis=1).max():
            out.append(f)
    return out


def test_turned_float32_torus_top_vertex_supports_straight_up():
    """Seed 50's B (a float32 12×6 torus, turned) has one highest vertex, strictly above its neighbours: a box's top
    face ⊕ that vertex must be a face of their general PIP (two of its faces are coplanar quads whose snapped normals
    differ by a hair; the cone test once rejected straight up there, and the solid had no top)."""
    _, sb, _, _ = pair(50)
    b = G.polyhedron(sb)
    box = G.polyhedron(G.box((-0.3, -0.2, -0.25), (0.3, 0.2, 0.25)))
    top = int(np.argmax(np.asarray(b.vertices)[:, 2]))  # brute force: the highest vertex
    pip = pipcore.interpolate(box, b, method="general")
    sizes, index, sources = pip.face_sizes, pip.face_indices, pip.sources
    starts = np.concatenate([[0], np.cumsum(sizes)])
    up = [f for f in range(pip.num_faces) if pip.face_normals[f][2] > 1 - 1e-12]
    assert any(set(sources[index[starts[f]:starts[f + 1]], 1]) == {top} for f in up)
