"""The add-on's exact solid of a non-convex family (pip_addon.core.exact_solid, #12), outside Blender.

The family is what a PIP's mesh holds (controls, faces, face_dims), made here by pipcore.interpolate of the
rectilinear prisms of nonconvex.py and a box. References, none of them the add-on's: the exact volume of the
union of boxes (inclusion–exclusion) that (1-t)·prism ⊕ t·box is, the shapes' own vertices and volumes at the
ends, and plain geometry (a corner's interpolation weights must give back its position; a face must lie in its
PIP face's plane).
"""
import numpy as np
import pytest

import nonconvex as N
import pipcore
from pip_addon.core import exact_solid as X
from test_general_boundary import box, faces_of, polyhedron

VOLUME_RTOL = 1e-9  # exact cut points rounded to double, coordinates of size ~1
POSITION_ATOL = 1e-12  # weights from doubles of size ~1: a few ulps
OTHER = ((-0.3, -0.2, -0.1), (0.4, 0.5, 0.45))
RECTILINEAR = {"L": N.l_shape, "U": N.u_shape, "comb": N.comb}


def family_of(shape, other, pairs=None):
    """(FamilyArrays of the general PIP of two nonconvex.Shape, the PIP)."""
    a, b = polyhedron(shape), polyhedron(other)
    pip = pipcore.interpolate(a, b, method="general")
    kinds = np.asarray(pip.face_kinds, dtype=np.int32)
    family = X.FamilyArrays(controls=np.stack([pip.v0, pip.v1]), face_sizes=np.asarray(pip.face_sizes),
                            face_indices=np.asarray(pip.face_indices), face_dims=np.stack([kinds // 3, kinds % 3], 1),
                            face_pairs=np.zeros(pip.num_faces, dtype=np.int32) if pairs is None else pairs)
    return family, pip


def solid_volume(solid):
    """Signed volume of a Solid's polygons (fans: its faces are planar, merged ones need not be convex, but a
    fan's signed areas still sum to the polygon's)."""
    v, total = solid.vertices, 0.0
    for f in solid_faces(solid):
        for k in range(1, len(f) - 1):
            total += v[f[0]] @ np.cross(v[f[k]], v[f[k + 1]])
    return total / 6.0


def solid_faces(solid):
    """A Solid's polygons as lists of vertex numbers."""
    return [list(f) for f in np.split(solid.face_indices, np.cumsum(solid.face_sizes)[:-1])]


def union_of_boxes(shape, other, t):
    """Exact volume of (1-t)·shape ⊕ t·box: the union of the boxes (1-t)·pieceᵢ ⊕ t·box, by inclusion–exclusion."""
    lo, hi = np.asarray(other.vertices).min(0), np.asarray(other.vertices).max(0)
    boxes = [((1 - t) * p.min(0) + t * lo, (1 - t) * p.max(0) + t * hi) for p in map(np.asarray, shape.pieces)]
    return N.union_volume_of_boxes(boxes)


@pytest.mark.parametrize("name", sorted(RECTILINEAR))
@pytest.mark.parametrize("t", [0.25, 0.5])
def test_solid_is_closed_with_the_union_of_boxes_volume(name, t):
    shape, other = RECTILINEAR[name](), box(*OTHER)
    family, _ = family_of(shape, other)
    solid = X.general_solid(family, t)
    assert N.directed_edge_problems(solid_faces(solid)) == []
    assert solid_volume(solid) == pytest.approx(union_of_boxes(shape, other, t), rel=VOLUME_RTOL)
    assert np.array_equal(np.unique(solid.face_indices), np.arange(len(solid.vertices)))  # no unused vertex


def test_each_face_lies_in_its_pip_face():
    shape, other = N.comb(), box(*OTHER)
    family, pip = family_of(shape, other)
    solid = X.general_solid(family, 0.5)
    normals = np.asarray(pip.face_normals)
    at = pip.positions(0.5)
    for f, origin in zip(solid_faces(solid), solid.face_origins):
        anchor = at[pip.face_indices[np.cumsum(pip.face_sizes)[origin] - pip.face_sizes[origin]]]
        assert np.abs((solid.vertices[f] - anchor) @ normals[origin]).max() < POSITION_ATOL


@pytest.mark.parametrize("t", [0.3, 0.5])
def test_corner_weights_give_back_each_corner(t):
    """Σ wᵢ·(corner i of the PIP face at t) is the corner's own position, cut points included."""
    shape, other = N.u_shape(), box(*OTHER)
    family, _ = family_of(shape, other)
    solid = X.general_solid(family, t)
    corners, weights = X.corner_weights(solid, family, t)
    at = (1 - t) * family.controls[0] + t * family.controls[1]
    rebuilt = np.einsum("ln,lnk->lk", weights, at[family.face_indices[corners]])
    assert np.abs(rebuilt - solid.vertices[solid.face_indices]).max() < POSITION_ATOL
    assert (weights >= 0).all() and np.allclose(weights.sum(1), 1.0)
    assert (solid.vertex_origins == -1).any()  # there are cut points


def test_edges_on_pip_edges_lie_on_them():
    shape, other = N.u_shape(), box(*OTHER)
    family, _ = family_of(shape, other)
    solid = X.general_solid(family, 0.5)
    on = X.edges_on_family_edges(solid, family, 0.5)
    assert (on >= 0).any() and (on < 0).any()  # box faces are cut by the prism's: some edges cross faces
    at = 0.5 * family.controls[0] + 0.5 * family.controls[1]
    starts = np.cumsum(family.face_sizes) - family.face_sizes
    owner = np.repeat(np.arange(len(family.face_sizes)), family.face_sizes)
    following = starts[owner] + (np.arange(len(family.face_indices)) - starts[owner] + 1) % family.face_sizes[owner]
    here = solid.vertices[solid.face_indices]
    there = here[np.concatenate([np.roll(np.arange(s, s + n), -1) for s, n in zip(
        np.cumsum(solid.face_sizes) - solid.face_sizes, solid.face_sizes)])]
    for k in np.flatnonzero(on >= 0):
        p, q = at[family.face_indices[on[k]]], at[family.face_indices[following[on[k]]]]
        for x in (here[k], there[k]):
            assert np.linalg.norm(np.cross(q - p, x - p)) < 1e-12  # on the line, and between the ends:
            assert -1e-12 <= (x - p) @ (q - p) <= (q - p) @ (q - p) + 1e-12


def segment_distance(x, p, q):
    """Distance of point x from the segment p → q (plain geometry)."""
    d = q - p
    along = min(max((x - p) @ d / max(d @ d, 1e-300), 0.0), 1.0)
    return np.linalg.norm(x - p - along * d)


@pytest.mark.parametrize("name", ["comb", "float32 torus"])
def test_edges_on_pip_edges_are_found_edge_by_edge(name):
    """edges_on_family_edges (faces of one size at a time, each corner's distances measured once) names, for each
    solid edge, the first edge of its PIP face that both its ends lie on, as a loop over the face's edges does:
    on the comb, whose PIP faces have 4, 5 and 6 corners, and on a float32 torus + box."""
    shape = N.comb() if name == "comb" else N.round_torus(12, 6, float32=True)
    family, _ = family_of(shape, box(*OTHER))
    solid = X.general_solid(family, 0.5)
    found = X.edges_on_family_edges(solid, family, 0.5)
    at = 0.5 * family.controls[0] + 0.5 * family.controls[1]
    tolerance = X.ON_EDGE_TOLERANCE * np.linalg.norm(np.ptp(solid.vertices, axis=0))
    starts = np.cumsum(family.face_sizes) - family.face_sizes
    want = []
    for f, loop in zip(solid.face_origins, solid_faces(solid)):
        ring = [at[family.face_indices[starts[f] + j]] for j in range(family.face_sizes[f])]
        for here, there in zip(loop, loop[1:] + loop[:1]):
            on = [j for j, (p, q) in enumerate(zip(ring, ring[1:] + ring[:1])) if np.linalg.norm(q - p) > tolerance
                  and max(segment_distance(solid.vertices[here], p, q), segment_distance(solid.vertices[there], p, q))
                  < tolerance]
            want.append(starts[f] + on[0] if on else -1)
    assert found.tolist() == want
    assert (found >= 0).any() and (found < 0).any()
    assert len(set(family.face_sizes[solid.face_origins].tolist())) > 1  # faces of several sizes


@pytest.mark.parametrize("end", [0, 1])
def test_ends_are_the_shapes(end):
    shape, other = N.u_shape(), box(*OTHER)
    family, _ = family_of(shape, other)
    solid = X.general_solid(family, float(end))
    source = (shape, other)[end]
    assert N.directed_edge_problems(solid_faces(solid)) == []
    assert solid_volume(solid) == pytest.approx(polyhedron(source).volume, rel=VOLUME_RTOL)
    want = {tuple(v) for v in np.asarray(polyhedron(source).vertices)}
    assert {tuple(v) for v in solid.vertices} == want


def shape_faces_one_by_one(family, ids, control):
    """The reference for shape_faces, face by face: each candidate (face_dims ``control`` = 2, fewest other
    dimensions first) squeezed to its corners whose id differs from the next one's, kept when it has three and
    its ids, turned to start at the smallest, were not seen before. ([faces], [corners of each], candidates,
    candidates that had a run of equal ids)."""
    starts = np.cumsum(family.face_sizes) - family.face_sizes
    candidates = np.flatnonzero(family.face_dims[:, control] == 2)
    candidates = candidates[np.argsort(family.face_dims[candidates].sum(axis=1), kind="stable")]
    seen, faces, corners, runs = set(), [], [], 0
    for f in candidates:
        flat = np.arange(starts[f], starts[f] + family.face_sizes[f])
        own = ids[family.face_indices[flat], control]
        keep = flat[own != np.roll(own, -1)]
        runs += len(keep) < len(flat)
        loop = ids[family.face_indices[keep], control].tolist()
        key = tuple(loop[loop.index(min(loop)):] + loop[:loop.index(min(loop))]) if loop else ()
        if len(keep) >= 3 and key not in seen:
            seen.add(key)
            faces.append(int(f))
            corners.append(keep)
    return faces, corners, len(candidates), runs


@pytest.mark.parametrize("case", ["U + box", "float32 torus + box"])
def test_shape_faces_are_those_of_the_face_by_face_rule(case):
    """shape_faces (whole arrays at once) gives the faces, in the order and with the corners, of the rule applied
    face by face, on families where faces of a shape come from several family faces and have runs to squeeze
    (the box's: 20 and 52 candidates for its 6 faces)."""
    shape = N.u_shape() if case == "U + box" else N.round_torus(12, 6, float32=True)
    family, _ = family_of(shape, box(*OTHER))
    ids = X.vertex_ids(family)
    for control in (0, 1):
        want, want_corners, candidates, runs = shape_faces_one_by_one(family, ids, control)
        faces, sizes, flat = X.shape_faces(family, ids, control)
        assert faces.tolist() == want
        assert sizes.tolist() == [len(c) for c in want_corners]
        assert flat.tolist() == np.concatenate(want_corners).tolist()
        assert control == 0 or (candidates > len(want) and runs > 0)  # duplicates dropped, runs squeezed


def test_two_part_pairs_are_solved_apart():
    """Two pairs in one family (as a PIP of two loose parts holds them): their solids side by side."""
    shape, other = N.l_shape(), box(*OTHER)
    family, _ = family_of(shape, other)
    moved = X.FamilyArrays(controls=family.controls + np.array([5.0, 0, 0]), face_sizes=family.face_sizes,
                           face_indices=family.face_indices + family.controls.shape[1], face_dims=family.face_dims,
                           face_pairs=np.ones_like(family.face_pairs))
    both = X.FamilyArrays(controls=np.concatenate([family.controls, moved.controls], axis=1),
                          face_sizes=np.concatenate([family.face_sizes, moved.face_sizes]),
                          face_indices=np.concatenate([family.face_indices, moved.face_indices]),
                          face_dims=np.vstack([family.face_dims, moved.face_dims]),
                          face_pairs=np.concatenate([family.face_pairs, moved.face_pairs]))
    one, two = X.general_solid(family, 0.5), X.general_solid(both, 0.5)
    assert N.directed_edge_problems(solid_faces(two)) == []
    assert solid_volume(two) == pytest.approx(2 * union_of_boxes(shape, other, 0.5), rel=VOLUME_RTOL)
    assert len(two.face_sizes) == 2 * len(one.face_sizes)
    assert set(two.face_origins[len(one.face_sizes):]) <= set(range(len(family.face_sizes), 2 * len(family.face_sizes)))


def cube_with_a_sliver(width):
    """A unit cube Solid whose edge from vertex 0 to vertex 1 is a strip ``width`` wide: the front face uses 0-1,
    the bottom face copies 8-9 of them moved by ``width`` (the side faces pass through both), and the strip
    (0, 8, 9, 1) joins the two."""
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    v = np.vstack([v, v[[0, 1]] + [0, width, -width]])
    faces = [[8, 3, 2, 9], [0, 1, 5, 4], [1, 9, 2, 6, 5], [2, 3, 7, 6], [3, 8, 0, 4, 7], [4, 5, 6, 7], [0, 8, 9, 1]]
    sizes = np.array([len(f) for f in faces])
    return X.Solid(vertices=v, face_sizes=sizes, face_indices=np.concatenate(faces),
                   face_origins=np.arange(len(faces)), corner_origins=np.arange(sizes.sum()),
                   vertex_origins=np.arange(len(v)))


def test_slivers_float32_cannot_see_close_up():
    solid = cube_with_a_sliver(1e-9)
    assert N.directed_edge_problems(solid_faces(solid)) == []
    welded = X.welded_as_stored(solid)
    assert (len(welded.vertices), len(welded.face_sizes)) == (8, 6)  # the cube: the strip's corners merged
    assert N.directed_edge_problems(solid_faces(welded)) == []
    assert solid_volume(welded) == pytest.approx(1.0, rel=VOLUME_RTOL)
    assert welded.face_origins.tolist() == list(range(6))  # the strip (face 6) went, the others kept theirs


def test_a_strip_float32_can_see_stays():
    solid = cube_with_a_sliver(1e-4)
    assert X.welded_as_stored(solid) is solid


def with_unused_pair(solid):
    """``solid`` with two more vertices, 1e-12 apart and in no face: a group whose merge no face can refuse."""
    extra = np.array([[2.0, 2.0, 2.0], [2.0, 2.0, 2.0 + 1e-12]])
    count = len(solid.vertices)
    return X.Solid(vertices=np.vstack([solid.vertices, extra]), face_sizes=solid.face_sizes,
                   face_indices=solid.face_indices, face_origins=solid.face_origins,
                   corner_origins=solid.corner_origins, vertex_origins=np.r_[solid.vertex_origins, count, count + 1])


def merged_on_the_whole_mesh(solid, number):
    """The reference for _merged_where_closed: each group (``number``: component labels) in label order moved to
    its first member where _closed, the whole-mesh test, says the solid stays closed."""
    target = np.arange(len(number))
    for group in np.flatnonzero(np.bincount(number) > 1):
        members = np.flatnonzero(number == group)
        trial = target.copy()
        trial[members] = members[0]
        if X._closed(solid, trial):
            target = trial
    return target


@pytest.mark.parametrize("width", [1e-9, 1e-4])
def test_the_weld_looks_only_around_each_group(monkeypatch, width):
    """welded_as_stored decides each group's merge from the faces through it (_merged_where_closed, in plain
    Python): the same solid as deciding it on the whole mesh (_closed), on the sliver cube (also with two unused
    vertices that weld: a group through no face) and on float32 torus ⊕ box solids, whose tilted level rings give
    them many groups side by side (346 of the 569 faces through a group of the 24 × 12 torus's solid hold two or
    more: the order of the merges matters)."""
    cases = [cube_with_a_sliver(width), with_unused_pair(cube_with_a_sliver(width))]
    for torus in (N.round_torus(12, 6, float32=True), N.round_torus(24, 12, float32=True)):
        family, _ = family_of(torus, box(*OTHER))
        cases.append(X._general_pair(family, 0.5, {}))
    for solid in cases:
        local = X.welded_as_stored(solid)
        with monkeypatch.context() as m:
            m.setattr(X, "_merged_where_closed", merged_on_the_whole_mesh)
            whole = X.welded_as_stored(solid)
        for name in ("vertices", "face_sizes", "face_indices", "face_origins", "corner_origins", "vertex_origins"):
            np.testing.assert_array_equal(getattr(local, name), getattr(whole, name))
    for solid in cases[1:]:  # the torus cases have groups to merge
        assert len(X.welded_as_stored(solid).vertices) < len(solid.vertices)


def test_the_local_closed_test_agrees_with_the_whole_mesh_one():
    """_closed_around against _closed for merges of random vertex pairs of a closed solid (most of them break it:
    a face through a vertex twice, an edge twice, an edge without its twin) and of each face's neighbours."""
    family, _ = family_of(N.round_torus(8, 6), box(*OTHER))
    solid = X.general_solid(family, 0.5)
    sizes = solid.face_sizes.astype(np.int64)
    starts = np.cumsum(sizes) - sizes
    owner = np.repeat(np.arange(len(sizes)), sizes)
    rng = np.random.default_rng(3)
    first = solid.face_indices[starts]
    pairs = [rng.choice(len(solid.vertices), 2, replace=False) for _ in range(300)]
    pairs += [(first[f], solid.face_indices[starts[f] + k]) for f in range(0, len(sizes), 7) for k in (1, 2)]
    verdicts = []
    for u, v in pairs:
        merged, other = min(u, v), max(u, v)
        target = np.arange(len(solid.vertices))
        target[other] = merged
        faces = np.unique(owner[np.isin(solid.face_indices, [merged, other])])
        verdicts.append(X._closed(solid, target))
        assert X._closed_around(solid, target, faces, merged) == verdicts[-1], (u, v)
    assert 0 < sum(verdicts) < len(verdicts)  # both answers were tested
