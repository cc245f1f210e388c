"""pipcore.mesh_edges, the edges a new PIP mesh gets (issue #13), against a brute-force reference written from the
rule: every corner's (lower, higher) pair with its polygon's next corner, the distinct pairs in increasing order,
each corner numbered by its pair's place among them. blender_tests/test_new_mesh.py checks the same edges against
Blender's own calc_edges and mesh.validate() on primitives and a non-manifold open mesh."""
import os
import pathlib

import numpy as np
import pytest

os.environ.setdefault("PIPCORE_PATH", str(pathlib.Path(__file__).resolve().parents[2] / "build" / "cpp"))

import shapes  # noqa: E402  (tests/python, on sys.path by conftest)
from pip_addon.core.interpolate import native  # noqa: E402


def brute_force(sizes, indices):
    """(edges (E,2), loop_edges (L,)) by the rule, one corner at a time."""
    corners, start = [], 0
    for size in sizes:
        polygon = indices[start:start + size]
        corners += [tuple(sorted((polygon[j], polygon[(j + 1) % size]))) for j in range(size)]
        start += size
    edges = sorted(set(corners))
    number = {edge: e for e, edge in enumerate(edges)}
    return np.array(edges, dtype=np.int64).reshape(-1, 2), np.array([number[c] for c in corners], dtype=np.int64)


def flat(faces):
    """(sizes, indices) of a list of polygons."""
    return np.array([len(f) for f in faces]), np.array([i for f in faces for i in f], dtype=np.int64)


def random_polygons(rng, count, polygons):
    """Polygons of 3-6 distinct random vertices below ``count``: shared edges, both directions, non-manifold."""
    sizes = rng.integers(3, min(7, count + 1), size=polygons)
    return [list(rng.choice(count, size=int(size), replace=False)) for size in sizes]


CASES = {
    "cube": shapes.cube()[1],
    "cylinder": shapes.cylinder(24)[1],
    "triangulated cube": shapes.triangulated_cube()[1],
    "one triangle": [[2, 0, 1]],
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_edges_of_closed_and_open_meshes_follow_the_rule(name):
    sizes, indices = flat(CASES[name])
    edges, loop_edges = native().mesh_edges(sizes, indices, int(indices.max()) + 1)
    expected_edges, expected_loops = brute_force(sizes, indices)
    np.testing.assert_array_equal(edges, expected_edges)
    np.testing.assert_array_equal(loop_edges, expected_loops)


@pytest.mark.parametrize("count", [5, 40, 70_000])
def test_edges_of_random_polygon_soups_follow_the_rule(count):
    rng = np.random.default_rng(count)
    sizes, indices = flat(random_polygons(rng, count, 400))
    edges, loop_edges = native().mesh_edges(sizes, indices, count)
    expected_edges, expected_loops = brute_force(sizes, indices)
    np.testing.assert_array_equal(edges, expected_edges)
    np.testing.assert_array_equal(loop_edges, expected_loops)
    assert edges.dtype == loop_edges.dtype == np.int32


def test_an_empty_mesh_has_no_edges():
    edges, loop_edges = native().mesh_edges(np.zeros(0, int), np.zeros(0, int), 0)
    assert edges.shape == (0, 2) and loop_edges.shape == (0,)


def test_a_zero_length_edge_gives_none():
    # the second triangle repeats a vertex: Blender's calc_edges decides what such a mesh's edges are
    assert native().mesh_edges([3, 3], [0, 1, 2, 2, 3, 3], 4) is None


@pytest.mark.parametrize("sizes, indices, count, message", [
    ([3, 3], [0, 1, 2, 0, 2], 3, "face_sizes"),
    ([3], [0, 1, 2, 3], 3, "face_sizes add up"),
    ([3], [0, 1, 5], 3, "out of range"),
    ([3], [0, -1, 2], 3, "out of range"),
])
def test_bad_arrays_raise_value_error(sizes, indices, count, message):
    with pytest.raises(ValueError, match=message):
        native().mesh_edges(sizes, indices, count)
