"""The exact solid Σ wᵢ·Aᵢ of a general family of k non-convex shapes (pip_addon.core.exact_solid.combination_solid,
#12): the solid of a non-convex Bézier PIP, patch or PIP Sequence, folded into pair sums.

The families are what a PIP's mesh holds, made here by pipcore.bezier / bilinear / sequence of the rectilinear
prisms of nonconvex.py and boxes. References, none of them the add-on's: for axis-aligned shapes Σ wᵢ·Aᵢ is the
union of the boxes Σ wᵢ·Pᵢ over every choice of one convex piece Pᵢ of each shape, whose volume inclusion–exclusion
gives exactly; for turned ones, the union-of-convex-pieces oracle (nonconvex.CombinationOracle, Qhull); a sequence
inside a segment against pipcore.general_boundary of the segment's two shapes (a different kernel entry point).
"""
import itertools
import math

import numpy as np
import pytest

import nonconvex as N
import pipcore
import shapes as S
from pip_addon.core import exact_solid as X
from test_exact_solid_general import solid_faces, solid_volume
from test_general_boundary import box, check_solid, polyhedron

VOLUME_RTOL = 1e-9  # exact cut points rounded to double once per pair step, coordinates of size ~1
POSITION_ATOL = 1e-9  # of size ~1: the intermediate solids are rounded to doubles, a few ulps per step


def family_of(combination):
    """FamilyArrays of a pipcore Combination (one part), as the PIP's mesh holds it."""
    return X.FamilyArrays(controls=np.asarray(combination.controls), face_sizes=np.asarray(combination.face_sizes),
                          face_indices=np.asarray(combination.face_indices),
                          face_dims=np.asarray(combination.face_dims, dtype=np.int32),
                          face_pairs=np.zeros(combination.num_faces, dtype=np.int32))


def bernstein(k, t):
    """(k,) the Bernstein weights of degree k - 1 at t (a Bézier PIP's)."""
    n = k - 1
    return np.array([math.comb(n, i) * t ** i * (1 - t) ** (n - i) for i in range(k)])


def union_of_boxes(shapes, w):
    """Exact volume of Σ wᵢ·shapesᵢ for axis-aligned shapes made of boxes: the union over every tuple of pieces of
    the box Σ wᵢ·pieceᵢ (a sum of boxes is a box), by inclusion–exclusion; pieces of weight 0 left out."""
    chosen = [(wi, shape) for wi, shape in zip(w, shapes) if wi > 0]
    boxes = []
    for pieces in itertools.product(*[[np.asarray(p) for p in shape.pieces] for _, shape in chosen]):
        lo = sum(wi * p.min(0) for (wi, _), p in zip(chosen, pieces))
        hi = sum(wi * p.max(0) for (wi, _), p in zip(chosen, pieces))
        boxes.append((lo, hi))
    return N.union_volume_of_boxes(boxes)


def boxes_shapes():
    """Three axis-aligned non-convex or convex shapes: an L, a box, a U (shifted so no sum is trivially aligned)."""
    return [N.l_shape(), box((-0.3, -0.2, -0.1), (0.4, 0.5, 0.45)),
            N.u_shape().transformed(None, (0.5, -0.25, 0.2))]


def assert_matched_in_plane(solid, family, w):
    """Every solid face's vertices lie in the plane of the family face it was matched to, at the weights, and each
    corner's interpolation weights give back its position (the looks are read from there)."""
    at = np.tensordot(w, family.controls, axes=1)
    starts = np.cumsum(family.face_sizes) - family.face_sizes
    for f, face in enumerate(solid_faces(solid)):
        origin = solid.face_origins[f]
        corners = at[family.face_indices[starts[origin]:starts[origin] + family.face_sizes[origin]]]
        normal = np.cross(corners - corners.mean(0), np.roll(corners, -1, 0) - corners.mean(0)).sum(0)
        normal /= np.linalg.norm(normal)
        assert np.abs((solid.vertices[face] - corners[0]) @ normal).max() <= POSITION_ATOL
    corners, weights = X.corner_weights(solid, family, w)
    rebuilt = np.einsum("ln,lnw->lw", weights, at[family.face_indices[corners]])
    inside = np.isclose(weights.sum(1), 1.0)
    assert inside.all()
    # a corner outside its family face (a face merged across coplanar family faces) is clamped to its fan triangle
    off = np.linalg.norm(rebuilt - solid.vertices[solid.face_indices], axis=1)
    assert np.median(off) <= POSITION_ATOL


@pytest.mark.parametrize("t", [0.3, 0.5, 0.8])
def test_bezier_of_three_axis_aligned_shapes_is_the_union_of_boxes(t):
    shapes = boxes_shapes()
    family = family_of(pipcore.bezier([polyhedron(s) for s in shapes], method="general"))
    w = bernstein(3, t)
    solid = X.combination_solid(family, w)
    assert N.directed_edge_problems(solid_faces(solid)) == []
    assert solid_volume(solid) == pytest.approx(union_of_boxes(shapes, w), rel=VOLUME_RTOL)
    oracle = N.CombinationOracle([s.pieces for s in shapes], w)
    check_solid(solid, oracle, np.random.default_rng(3), samples=150)
    found = X.match_family_faces(solid.vertices, solid.face_sizes, solid.face_indices, family, w)
    assert found.fallbacks == 0
    assert_matched_in_plane(solid, family, w)


@pytest.mark.parametrize("u, v", [(0.25, 0.6), (0.5, 0.5)])
def test_patch_of_four_axis_aligned_shapes_is_the_union_of_boxes(u, v):
    shapes = boxes_shapes() + [N.cross_shape().transformed(None, (0.1, 0.2, -0.3))]
    family = family_of(pipcore.bilinear(*[polyhedron(s) for s in shapes], method="general"))
    w = np.array([(1 - u) * (1 - v), (1 - u) * v, u * (1 - v), u * v])  # any positive weights summing to 1
    solid = X.combination_solid(family, w)
    assert N.directed_edge_problems(solid_faces(solid)) == []
    assert solid_volume(solid) == pytest.approx(union_of_boxes(shapes, w), rel=VOLUME_RTOL)
    found = X.match_family_faces(solid.vertices, solid.face_sizes, solid.face_indices, family, w)
    assert found.fallbacks == 0
    assert_matched_in_plane(solid, family, w)


def test_turned_bezier_matches_the_union_of_pieces_oracle():
    rng = np.random.default_rng(8)
    shapes = [N.u_shape().transformed(S.random_rotation(rng)), box((-0.3, -0.3, -0.3), (0.3, 0.3, 0.3)).transformed(
        S.random_rotation(rng)), N.l_shape().transformed(S.random_rotation(rng), (0.2, 0.1, 0.0))]
    family = family_of(pipcore.bezier([polyhedron(s) for s in shapes], method="general"))
    w = bernstein(3, 0.4)
    solid = X.combination_solid(family, w)
    oracle = N.CombinationOracle([s.pieces for s in shapes], w)
    check_solid(solid, oracle, rng, samples=200)
    assert X.match_family_faces(solid.vertices, solid.face_sizes, solid.face_indices, family, w).fallbacks == 0


@pytest.mark.parametrize("s", [0.3, 1.5, 1.75])
def test_sequence_inside_a_segment_is_the_pair_solid(s):
    shapes = [N.l_shape(), N.u_shape().transformed(None, (0.5, -0.25, 0.2)), N.cross_shape()]
    polyhedra = [polyhedron(x) for x in shapes]
    family = family_of(pipcore.sequence(polyhedra, method="general"))
    w = np.maximum(0.0, 1.0 - np.abs(s - np.arange(3)))  # the hat weights: two non-zero
    solid = X.combination_solid(family, w)
    i = int(s)
    a, b = polyhedra[i], polyhedra[i + 1]
    pair = pipcore.general_boundary(a, b, pipcore.interpolate(a, b, method="general"), s - i)
    assert N.directed_edge_problems(solid_faces(solid)) == []
    assert solid_volume(solid) == pytest.approx(union_of_boxes(shapes, w), rel=VOLUME_RTOL)
    assert solid_volume(solid) == pytest.approx(solid_volume(pair), rel=VOLUME_RTOL)
    assert X.match_family_faces(solid.vertices, solid.face_sizes, solid.face_indices, family, w).fallbacks == 0


@pytest.mark.parametrize("control", [0, 1, 2])
def test_one_weight_gives_that_shape(control):
    shapes = boxes_shapes()
    family = family_of(pipcore.bezier([polyhedron(x) for x in shapes], method="general"))
    solid = X.combination_solid(family, np.eye(3)[control])
    assert solid_volume(solid) == pytest.approx(shapes[control].volume, rel=1e-12)
    assert np.array_equal(np.unique(solid.vertices, axis=0), np.unique(shapes[control].vertices, axis=0))


def test_a_face_in_no_family_face_falls_back_and_is_counted():
    """A solid moved off the family's planes: no coplanar family face holds a face's point, so every face takes
    the nearest parallel one, and fallbacks counts them all."""
    shapes = boxes_shapes()
    family = family_of(pipcore.bezier([polyhedron(x) for x in shapes], method="general"))
    w = bernstein(3, 0.5)
    solid = X.combination_solid(family, w)
    moved = solid.vertices + np.array([0.0, 0.0, 0.37])
    found = X.match_family_faces(moved, solid.face_sizes, solid.face_indices, family, w)
    up = np.tensordot(w, family.controls, axes=1)[:, 2].max()
    top = np.flatnonzero(moved[solid.face_indices[np.cumsum(solid.face_sizes) - solid.face_sizes], 2] > up)
    assert found.fallbacks >= len(top) > 0
    assert len(found.face_origins) == len(solid.face_sizes) and (found.face_origins >= 0).all()


def test_cancel_reaches_every_step():
    shapes = boxes_shapes()
    family = family_of(pipcore.bezier([polyhedron(x) for x in shapes], method="general"))
    token = pipcore.CancelToken()
    token.cancel()
    with pytest.raises(pipcore.Cancelled):
        X.combination_solid(family, bernstein(3, 0.5), {"cancel": token})
    steps = []
    X.combination_solid(family, bernstein(3, 0.5), on_step=steps.append)
    assert steps == [0.5, 1.0]


def test_orders_put_the_convex_shapes_first_then_the_given_order():
    assert X._orders([False, True, False]) == [[1, 0, 2], [0, 1, 2], [2, 1, 0], [0, 2, 1]]
    assert X._orders([True, True]) == [[0, 1], [1, 0]]
    assert X._orders([False, True, True]) == [[1, 2, 0], [0, 1, 2], [2, 1, 0], [0, 2, 1]]  # the benchmark's torus


def test_a_step_refused_in_one_order_is_tried_in_another(monkeypatch):
    """The kernel's GeometryError in the first order: the next order gives the same sum (its volume); an error in
    every order is the first one's."""
    shapes = boxes_shapes()
    family = family_of(pipcore.bezier([polyhedron(x) for x in shapes], method="general"))
    fold, calls = X.fold_pair_sums, []

    def refuses_the_first(polyhedra, weights, *args):
        calls.append([p.num_faces for p in polyhedra])
        if len(calls) == 1:
            raise pipcore.GeometryError("the pieces do not close (mocked)")
        return fold(polyhedra, weights, *args)

    monkeypatch.setattr(X, "fold_pair_sums", refuses_the_first)
    w = bernstein(3, 0.6)
    solid = X.combination_solid(family, w)
    assert len(calls) == 2 and calls[0] != calls[1]
    assert solid_volume(solid) == pytest.approx(union_of_boxes(shapes, w), rel=VOLUME_RTOL)
    refused = []

    def refuses_all(*args):
        refused.append(len(refused))
        raise pipcore.GeometryError(f"refused {len(refused)}")

    monkeypatch.setattr(X, "fold_pair_sums", refuses_all)
    with pytest.raises(pipcore.GeometryError, match="refused 1"):
        X.combination_solid(family, w)
    assert len(refused) == X.ORDER_ATTEMPTS
