"""The general k-shape superset leaves out tuples another tuple covers for all weights (#13, general.cpp
covered_by_a_face): a vertex that is a corner of its own shape's face with the event's normal.

References, none from pipcore's own output: the superset with every tuple (pipcore._testing.combine_all_tuples,
the same construction without the rule) for what was left out; the union-of-convex-pieces oracle
(tests/python/nonconvex.py) for the true boundary; and closed forms for k copies of a 48-face torus side by side
(the issue's case), whose top and bottom are 8 coplanar quads each, with 8 reflex corners on the inner top ring
that support the poles too (local_support.hpp): every tuple of those 16 features per torus but the 8^k of
corners alone makes a face at each pole, 2·(16^k - 8^k) in all, and the rule keeps the 2·8^k tuples of quads.

Checked at several t: (a) every left-out face lies on the kept faces (sampled points within tol of some kept face);
(b) the kept faces cover the oracle's true boundary; (c) the kept faces are a subset of all tuples' faces, with
the same polygons. Dropping also the quads-only tuples at the poles fails (a): the check can fail.
"""
import functools
import math

import numpy as np
import pytest

import checks
import nonconvex as N
import pipcore
from test_general_pip import MARGIN, TOL, check_coverage

TS = (0.05, 0.5, 0.95)   # each t takes ~30 s: the left-out faces are 6,144, mostly coplanar at the poles


def tori(k):
    return [N.round_torus(8, 6).transformed(None, (2.5 * j, 0.0, 0.0)) for j in range(k)]


def l_shapes(k):
    return [N.l_shape().transformed(None, (3.0 * j, 0.0, 0.0)) for j in range(k)]


CASES = {"3 tori side by side": lambda: tori(3), "3 L prisms side by side": lambda: l_shapes(3)}


@functools.lru_cache(maxsize=None)
def built(name):
    shapes = CASES[name]()
    ps = [pipcore.Polyhedron(*s.mesh) for s in shapes]
    return shapes, pipcore.bezier(ps, method="general"), pipcore._testing.combine_all_tuples(ps)


def weights(k, t):
    return [math.comb(k - 1, i) * t ** i * (1 - t) ** (k - 1 - i) for i in range(k)]


def keys(c):
    """Per face: (its features' dims and ids, its corners' source tuples in order): what names a face."""
    faces = checks.faces_of(c)
    src = np.asarray(c.sources)
    return [(tuple(np.asarray(c.face_dims)[f]), tuple(np.asarray(c.face_features)[f]),
             tuple(map(tuple, src[faces[f]]))) for f in range(len(faces))]


def left_out(name):
    """Indices (in the all-tuples superset) of the faces the rule left out."""
    _, kept, full = built(name)
    kept_keys = set(keys(kept))
    return np.array([i for i, key in enumerate(keys(full)) if key not in kept_keys], dtype=int)


def face_set(c, t, which=None):
    faces = checks.faces_of(c)
    which = range(len(faces)) if which is None else which
    normals = np.asarray(c.face_normals)
    return N.FaceSet(pipcore.Combination.positions(c, weights(c.k, t)), [faces[i] for i in which],
                     normals[list(which)])


@pytest.mark.parametrize("name", list(CASES))
def test_kept_faces_are_all_tuples_faces(name):
    """(c) every kept face is a face of the all-tuples superset (same features, same corners in order)."""
    _, kept, full = built(name)
    full_keys = set(keys(full))
    assert all(key in full_keys for key in keys(kept))
    assert kept.num_faces + len(left_out(name)) == full.num_faces


@pytest.mark.parametrize("k", (2, 3, 4))
def test_tori_side_by_side_closed_form(k):
    """At the poles all tuples make 2·(16^k - 8^k) faces (k >= 2), the rule keeps 2·8^k (k >= 3; a PIP keeps all)."""
    ps = [pipcore.Polyhedron(*s.mesh) for s in tori(k)]
    pole = lambda c: int((np.abs(np.asarray(c.face_normals)[:, 2]) > 1.0 - 1e-12).sum())  # noqa: E731
    assert pole(pipcore._testing.combine_all_tuples(ps)) == 2 * (16 ** k - 8 ** k)
    assert pole(pipcore.bezier(ps, method="general")) == (2 * (16 ** k - 8 ** k) if k == 2 else 2 * 8 ** k)


def uncovered(name, t, kept_rows=None):
    """Points sampled on the left-out faces at t that lie within tol of no kept face (kept_rows: of the kept
    superset's faces, which to use; default all)."""
    shapes, kept, full = built(name)
    gone = left_out(name)
    drop = face_set(full, t, gone)
    rng = np.random.default_rng(int(1000 * t) + len(name))
    pts, _ = drop.sample(rng, 2 * len(gone), 0.0)   # at least 2 per face, more on the large ones
    keep = face_set(kept, t, kept_rows)
    tol = TOL * checks.scale_of(np.vstack([s.vertices for s in shapes]))
    hits = keep.covering(pts, tol)
    return sum(1 for h in hits if not h), len(pts)


@pytest.mark.parametrize("t", TS)
def test_left_out_faces_lie_on_kept_faces(t):
    """(a) a left-out face is covered by kept faces at every t: its sampled points lie on some kept face."""
    name = "3 tori side by side"
    assert len(left_out(name)) > 0
    missed, total = uncovered(name, t)
    assert missed == 0, f"{name} at t={t:.3f}: {missed}/{total} points of left-out faces on no kept face"


def test_check_can_fail():
    """Leaving out the quads-only tuples at the poles too uncovers points of the left-out faces."""
    _, kept, _ = built("3 tori side by side")
    dims = np.asarray(kept.face_dims)
    pole = np.abs(np.asarray(kept.face_normals)[:, 2]) > 1.0 - 1e-12
    rows = np.flatnonzero(~(pole & (dims == 2).all(axis=1)))
    missed, total = uncovered("3 tori side by side", 0.5, rows)
    assert missed > total // 10


@functools.lru_cache(maxsize=None)
def oracle(name, t):
    shapes, _, _ = built(name)
    return N.CombinationOracle([s.pieces for s in shapes], weights(len(shapes), t))


@pytest.mark.parametrize("t", (0.05, 0.3, 0.5, 0.8, 0.95))
@pytest.mark.parametrize("name", ["3 tori side by side", "3 L prisms side by side"])
def test_kept_faces_cover_true_boundary(name, t):
    """(b) the true boundary (oracle samples) lies on the kept faces."""
    orc = oracle(name, t)
    rng = np.random.default_rng(int(100 * t) + len(name))
    bp, _, _ = orc.sample_boundary(rng, 1000, MARGIN * orc.diag)
    _, kept, _ = built(name)
    check_coverage(orc, face_set(kept, t), bp, f"{name} at t={t}")
