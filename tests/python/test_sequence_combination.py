"""pipcore.sequence: Σ wᵢ·Pᵢ for neighbour weights (at most wᵢ and wᵢ₊₁ non-zero, a PIP Sequence's hat weights)
against the union-of-convex-pieces oracle (nonconvex.CombinationOracle, no pipcore).

For such weights the combination is the PIP of two neighbours, so only each neighbouring pair's superset is
needed, every other shape completing a tuple with one supporting feature: the faces grow as the sum of the pairs'
supersets, not their product (#13). Checked at keys and inside every segment: (a) coverage of the true boundary,
(b) containment, (c) orientation, with test_general_pip.py's checks and tolerances; and that the structure really
is for neighbour weights only (at equal weights it misses boundary, which combine's does not).
"""
import functools
import math

import numpy as np
import pytest

import checks
import nonconvex as N
import pipcore
import shapes as S
from test_general_pip import MARGIN, N_BOUNDARY, TOL, check_containment, check_coverage, check_orientation


def cube():
    return N.convex_shape("cube", S.cube(1.0))


def turned(make, seed):
    return lambda: make().transformed(S.random_rotation(np.random.default_rng(seed)))


#: name -> the shapes P₀ … Pₙ of a sequence, non-convex ones in general position and exactly degenerate
SEQUENCES = {
    "L,torus8,U": (N.l_shape, lambda: N.torus(8), N.u_shape),
    "torus8,cube,cross_rot,L": (lambda: N.torus(8), cube, turned(N.cross_shape, 3), N.l_shape),
    "comb,L_rot90z,torus8_rot,U": (N.comb, lambda: N.l_shape().transformed(N.exact_quarter_turn(2), (1.0, 1.0, 0.0)),
                                   turned(lambda: N.torus(8, 1.0, 0.4), 8), N.u_shape),
}
SEGMENT_POINTS = (0.0, 0.3, 0.5, 0.85)


def neighbour_weights(k, segment, s):
    w = [0.0] * k
    w[segment], w[segment + 1] = 1.0 - s, s
    return w


CASES = [(name, seg, s) for name, makes in SEQUENCES.items() for seg in range(len(makes) - 1)
         for s in SEGMENT_POINTS] + [(name, len(makes) - 2, 1.0) for name, makes in SEQUENCES.items()]


@functools.lru_cache(maxsize=None)
def shapes_of(name):
    return tuple(make() for make in SEQUENCES[name])


@functools.lru_cache(maxsize=None)
def polyhedra(name):
    return tuple(pipcore.Polyhedron(*s.mesh) for s in shapes_of(name))


@functools.lru_cache(maxsize=None)
def sequence(name):
    return pipcore.sequence(list(polyhedra(name)), method="general")


@functools.lru_cache(maxsize=None)
def oracle(name, weights):
    return N.CombinationOracle([s.pieces for s in shapes_of(name)], list(weights))


def faces_at(c, weights):
    return N.FaceSet(pipcore.Combination.positions(c, list(weights)), checks.faces_of(c), c.face_normals)


def case(name, seg, s):
    w = tuple(neighbour_weights(len(SEQUENCES[name]), seg, s))
    orc = oracle(name, w)
    rng = np.random.default_rng([int(1000 * s), seg] + [ord(ch) for ch in name])
    bp, bn, _ = orc.sample_boundary(rng, N_BOUNDARY, MARGIN * orc.diag)
    return w, orc, bp, bn, rng


@pytest.mark.parametrize("name,seg,s", CASES)
def test_covers_contains_and_points_out_for_neighbour_weights(name, seg, s):
    w, orc, bp, bn, rng = case(name, seg, s)
    c = sequence(name)
    faces = faces_at(c, w)
    what = f"{name} segment {seg} at {s}"
    hits = check_coverage(orc, faces, bp, what)
    check_containment(orc, faces, pipcore.Combination.positions(c, list(w)), rng, what)
    check_orientation(orc, faces, bp, bn, hits, what)


@pytest.mark.parametrize("name", SEQUENCES)
def test_size_is_the_pairs_sum_not_their_product(name):
    ps = polyhedra(name)
    pairs = sum(len(pipcore.interpolate(a, b, method="general").face_sizes) for a, b in zip(ps, ps[1:]))
    seq, full = len(sequence(name).face_sizes), len(pipcore.combine(list(ps), method="general").face_sizes)
    # Each neighbouring pair's faces once, the other shapes adding a point each (fewer where two pairs share one).
    assert seq <= pairs, (seq, pairs)
    assert seq < full, (seq, full)


def test_two_shapes_give_the_general_pip():
    a, b = polyhedra("L,torus8,U")[:2]
    seq, pip = pipcore.sequence([a, b], method="general"), pipcore.interpolate(a, b, method="general")
    assert np.array_equal(seq.face_sizes, pip.face_sizes) and np.array_equal(seq.face_indices, pip.face_indices)
    assert np.array_equal(seq.controls[0], pip.v0) and np.array_equal(seq.controls[1], pip.v1)


def test_convex_shapes_give_combines_exact_result():
    shapes = [pipcore.Polyhedron(*m) for m in (S.cube(1.0), S.octahedron(0.8), S.icosphere(1, 0.7), S.cone(9))]
    seq, full = pipcore.sequence(shapes), pipcore.combine(shapes)
    assert seq.exact and np.array_equal(seq.face_indices, full.face_indices)


def test_only_for_neighbour_weights():
    """At equal weights three non-convex shapes' combination has boundary the sequence structure lacks (it is
    not made for them) while combine's covers it: the restriction is real, and the coverage check can fail."""
    name = "L,torus8,U"
    w = (1 / 3, 1 / 3, 1 / 3)
    orc = oracle(name, w)
    bp, _, _ = orc.sample_boundary(np.random.default_rng(5), N_BOUNDARY, MARGIN * orc.diag)
    full = pipcore.combine(list(polyhedra(name)), method="general")
    check_coverage(orc, faces_at(full, w), bp, "combine at equal weights")
    with pytest.raises(pytest.fail.Exception):
        check_coverage(orc, faces_at(sequence(name), w), bp, "sequence at equal weights")
