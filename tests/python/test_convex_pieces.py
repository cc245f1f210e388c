"""pipcore.convex_pieces, the cut of polygons with straight corners into convex pieces without one (issue #12:
Blender's tessellation of an exact solid's n-gon with corners on its straight sides makes zero-area triangles,
which its viewport shades black). Checked with independent measures: the pieces' shoelace areas add up to the
polygon's, every piece turns left at every corner by more than the tolerance, every side of the polygon is used
once and every diagonal twice in opposite directions, and no corner is lost. blender_tests/test_apply_general.py
checks Blender's own tessellation of an applied exact solid.
"""
import os
import pathlib

import numpy as np
import pytest

os.environ.setdefault("PIPCORE_PATH", str(pathlib.Path(__file__).resolve().parents[2] / "build" / "cpp"))

from pip_addon.core.interpolate import native  # noqa: E402

ANGLE = 1e-5


def in_space(points_2d, rng):
    """The plane points (n, 2) rotated into a random plane of space, moved off the origin, rounded to float32 as
    Blender stores them."""
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    points = np.c_[points_2d, np.zeros(len(points_2d))] @ q.T + rng.uniform(-3, 3, size=3)
    return points.astype(np.float32).astype(np.float64)


def with_side_points(corners, per_side, rng):
    """The polygon ``corners`` (n, 2) with ``per_side[i]`` points at random places on side i (straight corners)."""
    out = []
    for i, count in enumerate(per_side):
        a, b = corners[i], corners[(i + 1) % len(corners)]
        out.append(a)
        out.extend(a + (b - a) * s for s in np.sort(rng.uniform(0.05, 0.95, size=count)))
    return np.array(out)


def plane_coordinates(points):
    """(n, 2) coordinates of coplanar points in their own plane, counter-clockwise seen from the Newell normal."""
    r = points - points[0]
    normal = np.cross(r, np.roll(r, -1, axis=0)).sum(axis=0)
    normal /= np.linalg.norm(normal)
    u = np.cross(normal, [1.0, 0, 0] if abs(normal[0]) < 0.6 else [0, 1.0, 0])
    u /= np.linalg.norm(u)
    return np.c_[r @ u, r @ np.cross(normal, u)]


def shoelace(points_2d):
    x, y = points_2d[:, 0], points_2d[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def pieces_of(points):
    """convex_pieces of the one polygon ``points`` (its corners numbered in order): [corner numbers of each piece]
    or None when it is kept whole."""
    n = len(points)
    split, sizes, corners, owners = native().convex_pieces(points, [n], np.arange(n), ANGLE)
    if not split:
        assert len(sizes) == len(corners) == len(owners) == 0
        return None
    assert (owners == 0).all() and sizes.sum() == len(corners)
    return np.split(corners, np.cumsum(sizes)[:-1])


def check_pieces(points, pieces):
    """The independent checks of the module docstring."""
    plane = plane_coordinates(points)
    assert sum(shoelace(plane[p]) for p in pieces) == pytest.approx(shoelace(plane), rel=1e-9)
    sides = {(j, (j + 1) % len(points)) for j in range(len(points))}
    edges = [(int(p[i]), int(p[(i + 1) % len(p)])) for p in pieces for i in range(len(p))]
    assert len(set(edges)) == len(edges)
    assert sides <= set(edges)
    diagonals = set(edges) - sides
    assert all((b, a) in diagonals for a, b in diagonals)
    assert set(np.concatenate(pieces).tolist()) == set(range(len(points)))
    for p in pieces:
        q = plane[p]
        into, out = q - np.roll(q, 1, axis=0), np.roll(q, -1, axis=0) - q
        turn = np.cross(into, out) / (np.linalg.norm(into, axis=1) * np.linalg.norm(out, axis=1))
        assert (turn > ANGLE).all(), turn


def test_a_square_with_points_on_its_sides_is_cut_into_convex_pieces():
    rng = np.random.default_rng(1)
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float64)
    points = in_space(with_side_points(square, [2, 2, 2, 2], rng), rng)
    pieces = pieces_of(points)
    assert pieces is not None and len(pieces) >= 2
    check_pieces(points, pieces)


@pytest.mark.parametrize("seed", range(40))
def test_random_star_polygons_with_side_points(seed):
    """Star-shaped polygons (convex and not) of 3 to 12 corners with 0 to 4 points on each side."""
    rng = np.random.default_rng(seed)
    while True:  # drawn again until no two corners are nearly one (a flat polygon has nothing to cut)
        n = int(rng.integers(3, 13))
        angles = np.sort(rng.uniform(0, 2 * np.pi, size=n))
        radii = rng.uniform(0.3, 1.0, size=n) if seed % 2 else np.ones(n)
        corners = np.c_[radii * np.cos(angles), radii * np.sin(angles)]
        if np.min(np.diff(np.r_[angles, angles[0] + 2 * np.pi])) > 1e-2 and shoelace(corners) > 1e-3:
            break
    per_side = rng.integers(0, 5, size=n)
    per_side[0] = max(per_side[0], 1)  # at least one straight corner
    points = in_space(with_side_points(corners, per_side, rng), rng)
    pieces = pieces_of(points)
    assert pieces is not None
    check_pieces(points, pieces)


def test_polygons_without_a_straight_corner_are_kept_whole():
    rng = np.random.default_rng(3)
    hexagon = np.c_[np.cos(np.arange(6) * np.pi / 3), np.sin(np.arange(6) * np.pi / 3)]
    l_shape = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=np.float64)
    for polygon in (hexagon, l_shape):
        assert pieces_of(in_space(polygon, rng)) is None


def test_a_polygon_passing_a_vertex_twice_or_of_no_area_is_kept_whole():
    square = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]], dtype=np.float64)
    # the loop 0 1 2 3 4 1: vertex 1 twice (a straight corner at its first visit)
    assert native().convex_pieces(square, [6], [0, 1, 2, 3, 4, 1])[0] == 0
    line = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], dtype=np.float64)
    assert native().convex_pieces(line, [4], np.arange(4))[0] == 0


def test_whole_and_cut_polygons_keep_their_order_and_owners():
    rng = np.random.default_rng(5)
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float64)
    whole = in_space(square, rng)
    cut = in_space(with_side_points(square, [1, 0, 1, 0], rng), rng)
    vertices = np.r_[whole, cut]
    sizes = [4, len(cut), 4]
    indices = np.r_[np.arange(4), 4 + np.arange(len(cut)), np.arange(4)[::-1]]
    split, out_sizes, corners, owners = native().convex_pieces(vertices, sizes, indices)
    assert split == 1
    assert owners[0] == 0 and owners[-1] == 2 and (owners[1:-1] == 1).all() and len(owners) > 3
    assert list(corners[:4]) == [0, 1, 2, 3] and list(corners[-4:]) == [4 + len(cut) + j for j in range(4)]
    check_pieces(cut, np.split(corners[4:-4] - 4, np.cumsum(out_sizes[1:-1])[:-1]))


def test_bad_input_is_a_value_error():
    vertices = np.zeros((4, 3))
    with pytest.raises(ValueError):
        native().convex_pieces(vertices, [4], [0, 1, 2, 7])
    with pytest.raises(ValueError):
        native().convex_pieces(vertices, [5], [0, 1, 2, 3])
    with pytest.raises(ValueError):
        native().convex_pieces(vertices, [4], [0, 1, 2, 3], angle=-1.0)
