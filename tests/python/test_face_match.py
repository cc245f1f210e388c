"""pipcore.match_family_faces, through pip_addon.core.exact_solid.match_family_faces (#12): the family face, corner
and vertex of each face, corner and vertex of a k-shape exact solid.

The solid here is not the add-on's: it is Qhull's hull of every sum Σ wᵢ·vᵢ of one vertex of each convex shape,
which is Σ wᵢ·Pᵢ, as triangles. Each triangle lies in one facet of that hull, so the family face it is matched to must
lie in the hull's plane of that triangle (Qhull's equation), and each vertex of the hull is a sum of vertices, so a
family vertex at the weights. The bad-input tests call pipcore directly: every wrong array is a ValueError naming
it, not a crash.
"""
import itertools
import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull

import pipcore
import shapes as S
from pip_addon.core import exact_solid as X

PLANE_ATOL = 1e-9  # coordinates of size ~1; Qhull's planes and the family's positions are each a few ulps off
POSITION_ATOL = 1e-12  # a hull vertex is one sum of input points, the family vertex the same sum in another order


def convex_shapes(rng):
    """A turned cube, an octahedron and a turned, shifted tetrahedron: no two faces parallel by accident."""
    cube = S.transformed(S.cube(1.5), S.random_rotation(rng))
    tetra = S.transformed(S.tetrahedron(0.8), S.random_rotation(rng), (0.3, -0.2, 0.1))
    return [cube, S.octahedron(1.1), tetra]


def family_of(shapes):
    combination = pipcore.bezier([pipcore.Polyhedron(np.asarray(v, dtype=np.float64), [list(f) for f in faces])
                                  for v, faces in shapes], method="convex")
    return X.FamilyArrays(controls=np.asarray(combination.controls), face_sizes=np.asarray(combination.face_sizes),
                          face_indices=np.asarray(combination.face_indices),
                          face_dims=np.asarray(combination.face_dims, dtype=np.int32),
                          face_pairs=np.zeros(combination.num_faces, dtype=np.int32))


def hull_solid(shapes, w):
    """(vertices (V,3), triangles (T,3) outward, planes (T,4) unit normal and offset) of Σ wᵢ·Pᵢ by Qhull."""
    sums = np.array([sum(wi * np.asarray(p) for wi, p in zip(w, choice))
                     for choice in itertools.product(*[np.asarray(v, dtype=np.float64) for v, _ in shapes])])
    hull = ConvexHull(sums)
    used, triangles = np.unique(hull.simplices, return_inverse=True)
    triangles = triangles.reshape(-1, 3)
    vertices = sums[used]
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    inward = (np.cross(b - a, c - a) * hull.equations[:, :3]).sum(1) < 0
    triangles[inward] = triangles[inward][:, ::-1]
    return vertices, triangles, hull.equations


@pytest.mark.parametrize("t", [0.2, 0.5, 0.85])
def test_every_hull_triangle_takes_a_family_face_in_its_plane(t):
    rng = np.random.default_rng(15)
    shapes = convex_shapes(rng)
    family = family_of(shapes)
    w = np.array([math.comb(2, i) * t ** i * (1 - t) ** (2 - i) for i in range(3)])
    vertices, triangles, planes = hull_solid(shapes, w)
    found = X.match_family_faces(vertices, np.full(len(triangles), 3), triangles.ravel(), family, w)
    assert found.fallbacks == 0
    at = np.tensordot(w, family.controls, axes=1)
    starts = np.cumsum(family.face_sizes) - family.face_sizes
    for triangle, plane, origin in zip(triangles, planes, found.face_origins):
        corners = at[family.face_indices[starts[origin]:starts[origin] + family.face_sizes[origin]]]
        assert np.abs(corners @ plane[:3] + plane[3]).max() <= PLANE_ATOL
        normal = S.newell_normal(corners)
        assert normal @ plane[:3] > 0  # the face, not its twin on the far side of a flat solid
    assert (found.vertex_origins >= 0).all()
    np.testing.assert_allclose(at[found.vertex_origins], vertices, atol=POSITION_ATOL)
    corner_face = np.repeat(found.face_origins, 3)
    assert ((found.corner_origins >= starts[corner_face]) &
            (found.corner_origins < starts[corner_face] + family.face_sizes[corner_face])).all()


def box_arrays():
    """A unit cube as a solid and as a one-control family of it: (vertices, sizes, indices, face_dims)."""
    v, faces = S.cube(1.0)
    v = np.asarray(v, dtype=np.float64)
    return v, np.array([len(f) for f in faces]), np.concatenate(faces), np.full((len(faces), 1), 2, dtype=np.int32)


def match(**changed):
    v, sizes, indices, dims = box_arrays()
    arguments = dict(vertices=v, face_sizes=sizes, face_indices=indices, family_vertices=v, family_face_sizes=sizes,
                     family_face_indices=indices, face_dims=dims)
    arguments.update(changed)
    return pipcore.match_family_faces(**arguments)


def test_a_cube_matched_to_itself_finds_each_face():
    faces, corners, vertices, fallbacks = match()
    assert faces.tolist() == list(range(6)) and fallbacks == 0
    assert corners.tolist() == list(range(24)) and vertices.tolist() == list(range(8))


@pytest.mark.parametrize("changed, words", [
    (dict(vertices=np.zeros((8, 2))), "vertices must have shape (N, 3)"),
    (dict(face_sizes=np.array([4, 4, 4, 4, 4, 3])), "face_sizes add up to 23 loops"),
    (dict(face_indices=np.r_[np.arange(23) % 8, 8]), "face_indices[23] = 8 is out of range for 8 vertices"),
    (dict(family_face_indices=np.r_[np.arange(23) % 8, -1]), "family face_indices[23] = -1 is out of range"),
    (dict(family_face_sizes=np.array([4, 4, 4, 4, 4, 5])), "family face_sizes add up to 25 loops"),
    (dict(face_dims=np.full(6, 2)), "face_dims must be a 2-D integer array"),
    (dict(face_dims=np.full((5, 1), 2)), "face_dims has 5 values"),
    (dict(face_indices=np.arange(24) % 8 + 0.5), "face_indices must be integers"),
    (dict(face_sizes=np.array([4, 4, 4, 4, 4, 2, 2])), "solid face 5 has 2 corners"),
    (dict(family_vertices=np.zeros((8, 3))), "no family face has an area"),
    (dict(match_tolerance=-1.0), "match_tolerance must be finite and > 0"),
])
def test_bad_input_is_a_value_error_that_names_it(changed, words):
    with pytest.raises(ValueError) as caught:
        match(**changed)
    assert words in str(caught.value)


def test_the_add_on_wrapper_passes_the_error_on():
    shapes = convex_shapes(np.random.default_rng(1))
    family = family_of(shapes)
    w = np.array([0.2, 0.3, 0.5])
    vertices, triangles, _ = hull_solid(shapes, w)
    family.face_dims = family.face_dims[:-1]
    with pytest.raises(ValueError, match="face_dims has"):
        X.match_family_faces(vertices, np.full(len(triangles), 3), triangles.ravel(), family, w)
