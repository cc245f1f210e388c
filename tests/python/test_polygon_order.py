"""A PIP does not depend on the order of its sources' polygons (issue #12, session 14).

Blender 3.4's UV sphere comes with the same polygons in another order in every Blender process, and the PIP
and its exact solid followed that order (solids.in_canonical_order says why). Each test builds from a mesh and
from the same mesh with its polygons shuffled; the reference is the unshuffled build itself, bit for bit, and
the shuffle, which the test knows, says where each polygon went.
"""
import os
import pathlib

import numpy as np
import pytest

os.environ.setdefault("PIPCORE_PATH", str(pathlib.Path(__file__).resolve().parents[2] / "build" / "cpp"))

import nonconvex  # noqa: E402  (tests/python, on sys.path by conftest)
import shapes  # noqa: E402
from pip_addon.core import combine, pipeline, solids  # noqa: E402
from pip_addon.core.interpolate import MeshArrays  # noqa: E402


def mesh(vertices, faces, offset=(0.0, 0.0, 0.0)):
    """MeshArrays of (vertices, faces) moved by ``offset``, with a fan tessellation grouped by polygon, as
    Blender's loop_triangles are."""
    triangles = [(f[0], f[i], f[i + 1]) for f in faces for i in range(1, len(f) - 1)]
    owners = [p for p, f in enumerate(faces) for _ in range(len(f) - 2)]
    return MeshArrays(vertices=np.asarray(vertices, np.float64) + offset,
                      face_sizes=np.array([len(f) for f in faces], np.int32),
                      face_indices=np.array([i for f in faces for i in f], np.int32),
                      triangles=np.array(triangles, np.int32), triangle_polygons=np.array(owners, np.int32))


def polygons(arrays):
    """The polygons of MeshArrays as tuples of vertex indices, in order."""
    return [tuple(f) for f in np.split(arrays.face_indices, np.cumsum(arrays.face_sizes)[:-1])]


def shuffled(arrays, order):
    """``arrays`` with polygon order[i] in place i (its loops as they are), its tessellation following."""
    faces = polygons(arrays)
    return mesh(arrays.vertices, [faces[p] for p in order])


def torus_and_sphere():
    """Blender's torus 12×8 (radii 1, 0.35) and UV sphere 16×8 at (1.2, 0, 0.3): non-convex, general method."""
    torus = nonconvex.round_torus(12, 8)
    return mesh(torus.vertices, torus.faces), mesh(*shapes.uv_sphere(16, 8, 0.5), offset=(1.2, 0.0, 0.3))


@pytest.mark.parametrize("seed", [0, 1])
def test_canonical_order_is_the_same_for_any_order_and_names_the_polygons(seed):
    sphere = torus_and_sphere()[1]
    order = np.random.default_rng(seed).permutation(len(sphere.face_sizes))
    first, second = solids.in_canonical_order(sphere), solids.in_canonical_order(shuffled(sphere, order))
    for name in ("vertices", "face_sizes", "face_indices", "triangles", "triangle_polygons"):
        assert np.array_equal(getattr(first, name), getattr(second, name)), name
    # polygon_ids name each polygon in its own input: the same loops there, and the shuffle maps one to the other
    assert polygons(first) == [polygons(sphere)[p] for p in first.polygon_ids]
    assert np.array_equal(order[second.polygon_ids], first.polygon_ids)
    # the tessellation still covers each polygon with its own fan
    fans = {tuple(t) for t in mesh(first.vertices, polygons(first)).triangles}
    assert {tuple(t) for t in first.triangles} == fans


def test_canonical_order_leaves_a_mesh_with_a_short_polygon_as_it_is():
    arrays = MeshArrays(vertices=np.zeros((4, 3)), face_sizes=np.array([3, 2], np.int32),
                        face_indices=np.array([2, 1, 0, 3, 1], np.int32))
    ordered = solids.in_canonical_order(arrays)
    assert np.array_equal(ordered.face_indices, arrays.face_indices) and ordered.polygon_ids.tolist() == [0, 1]


def assert_same_build(first, second, order_a, order_b):
    """Two BuildResults of the same meshes, the second's with A's polygons shuffled by order_a, B's by order_b:
    the same PIP bit for bit, and face_polygons naming each face's polygon in its own input."""
    for name in ("controls", "face_sizes", "face_indices", "face_dims", "face_features", "face_shape"):
        assert np.array_equal(getattr(first.mesh, name), getattr(second.mesh, name)), name
    assert np.array_equal(first.face_pairs, second.face_pairs) and np.array_equal(first.alignment, second.alignment)
    assert np.array_equal(first.pivot, second.pivot) and first.mid_volume == second.mid_volume
    for column, order in enumerate((order_a, order_b)):
        own, theirs = first.mesh.face_polygons[:, column], second.mesh.face_polygons[:, column]
        assert np.array_equal(own < 0, theirs < 0)
        assert np.array_equal(own[own >= 0], order[theirs[theirs >= 0]]), column


@pytest.mark.parametrize("alignment", ["NONE", "CENTROIDS"])
def test_plain_pip_is_the_same_for_any_polygon_order(alignment):
    a, b = torus_and_sphere()
    rng = np.random.default_rng(7)
    order_a, order_b = rng.permutation(len(a.face_sizes)), rng.permutation(len(b.face_sizes))
    options = pipeline.BuildOptions(method="general", alignment=alignment)
    first = pipeline.build(a, b, options)
    second = pipeline.build(shuffled(a, order_a), shuffled(b, order_b), options)
    assert first.mesh.method == "general"
    assert_same_build(first, second, order_a, order_b)


def test_bezier_pip_is_the_same_for_any_polygon_order():
    torus, sphere = torus_and_sphere()
    cube = mesh(*shapes.cube(0.6, (0.0, 1.0, 0.0)))
    order = np.random.default_rng(3).permutation(len(sphere.face_sizes))
    first = combine.build("BEZIER", [torus, sphere, cube], method="general")
    second = combine.build("BEZIER", [torus, shuffled(sphere, order), cube], method="general")
    for name in ("controls", "face_sizes", "face_indices", "face_dims", "face_features"):
        assert np.array_equal(getattr(first.mesh, name), getattr(second.mesh, name)), name
    own, theirs = first.mesh.face_polygons[:, 1], second.mesh.face_polygons[:, 1]
    assert np.array_equal(own[own >= 0], order[theirs[theirs >= 0]])


def renumbered_copy(rows, arrays, rng):
    """(rows, sizes, indices) of ``arrays`` with vertices and polygons shuffled and every polygon's loops turned
    by a random step, and the shuffles: (new number of each vertex, old polygon behind each new one)."""
    vertex = rng.permutation(len(rows))
    polygon = rng.permutation(len(arrays.face_sizes))
    faces = polygons(arrays)
    moved = []
    for p in polygon:
        face, step = [int(vertex[i]) for i in faces[p]], int(rng.integers(len(faces[p])))
        moved.append(face[step:] + face[:step])
    their_rows = np.empty_like(rows)
    their_rows[vertex] = rows
    return (their_rows, np.array([len(f) for f in moved]), np.array([i for f in moved for i in f])), vertex, polygon


def test_renumbering_finds_the_shuffles_and_refuses_another_mesh():
    torus = torus_and_sphere()[0]
    rows = np.hstack([torus.vertices, 2.0 * torus.vertices])  # two controls, as a family's rows
    ours = (rows, torus.face_sizes, torus.face_indices)
    theirs, vertex, polygon = renumbered_copy(rows, torus, np.random.default_rng(5))
    found = solids.renumbering(ours, theirs)
    assert found is not None
    assert np.array_equal(found[0], vertex) and np.array_equal(found[1], polygon)
    moved = (theirs[0].copy(), theirs[1], theirs[2])
    moved[0][3, 1] += 1e-7  # one coordinate of one vertex
    assert solids.renumbering(ours, moved) is None
    flipped = polygons(torus)
    flipped[4] = flipped[4][::-1]  # one polygon the other way round
    other = mesh(torus.vertices, flipped)
    assert solids.renumbering((rows, other.face_sizes, other.face_indices), theirs) is None
    twin = rows.copy()
    twin[1] = twin[0]  # two vertices in one place: no single renumbering
    assert solids.renumbering((twin, torus.face_sizes, torus.face_indices), (twin, torus.face_sizes,
                                                                               torus.face_indices[::-1])) is None
