"""boundary(t) against OpenSCAD's minkowski() of the same convex pairs, computed once and stored (#12).

The references (tests/data/openscad_boundary.npz, made by cpp/bench/make_openscad_boundary_reference.py with
OpenSCAD 2021.01; what made them in openscad_boundary.json) hold the operands exactly as OpenSCAD got them and
its result as float32 triangles. The issue's bounds: volume to 1e-6 relative, and symmetric Hausdorff distance
at most 1e-6 of the bounding diagonal, measured from every vertex of each mesh to the other's surface (for two
convex solids the farthest point of one from the other is one of its vertices, since the distance to a convex
set is a convex function).
"""
import json
from pathlib import Path

import numpy as np
import pytest

import checks
import pipcore
import shapes as S

DATA = Path(__file__).resolve().parents[1] / "data"
REFERENCE = np.load(DATA / "openscad_boundary.npz")
INFO = json.loads((DATA / "openscad_boundary.json").read_text())
PAIRS = sorted({key.split("/")[0] for key in REFERENCE.files})
CASES = [(pair, t) for pair in PAIRS for t in INFO["ts"]]

#: The issue's bounds. OpenSCAD's float32 output rounds each coordinate by 6e-8 of its size, which moves the
#: volume by at most about 4e-7 relative (the roundings mostly cancel) and a vertex by about 2e-8 of the
#: diagonal; measured: volumes within 4e-8 of Qhull's, Hausdorff 4.4e-8 of the diagonal at most. (OpenSCAD's own
#: 2^-20 vertex grid alone cost 3e-6 of the volume; the generator works around it, see its SCALE.)
VOLUME_RTOL = 1e-6
HAUSDORFF_OF_DIAGONAL = 1e-6


def operand(pair, label):
    """pipcore.Polyhedron of operand ``label`` ("a" or "b") of ``pair``, from the stored arrays."""
    vertices = REFERENCE[f"{pair}/{label}_vertices"]
    faces = checks.split_faces(REFERENCE[f"{pair}/{label}_sizes"], REFERENCE[f"{pair}/{label}_indices"])
    return pipcore.Polyhedron(vertices, faces)


def openscad(pair, t):
    """(vertices (V,3) float64, triangles (T,3)) of OpenSCAD's C(t)."""
    return (REFERENCE[f"{pair}/t{t}/vertices"].astype(np.float64), REFERENCE[f"{pair}/t{t}/triangles"])


def fan_triangles(face_sizes, face_indices):
    """(T,3) triangles of polygons given flat (their fans: exact for the planar convex faces of a boundary)."""
    return np.array([(face[0], face[i], face[i + 1]) for face in checks.split_faces(face_sizes, face_indices)
                     for i in range(1, len(face) - 1)])


def triangle_volume(vertices, triangles):
    """Volume enclosed by outward triangles, from the vertices' centroid (small tetrahedra, mild cancellation)."""
    p = vertices - vertices.mean(axis=0)
    a, b, c = p[triangles[:, 0]], p[triangles[:, 1]], p[triangles[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def _dot(x, y):
    return np.einsum("ij,ij->i", x, y)


def segment_distance(points, u, v):
    """(N,) distance from points[i] to the segment u[i]–v[i]."""
    edge, offset = v - u, points - u
    h = np.clip(_dot(offset, edge) / np.maximum(_dot(edge, edge), np.finfo(float).tiny), 0.0, 1.0)
    return np.linalg.norm(offset - h[:, None] * edge, axis=1)


def point_triangle_distance(points, corners):
    """(N,) distance from points[i] (N,3) to the triangle corners[i] (N,3,3): to its plane where the point
    projects inside the triangle, else to the nearest of its three edges. A zero-area triangle is its edges."""
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    normal = np.cross(b - a, c - a)
    area2 = _dot(normal, normal)
    height = _dot(points - a, normal) / np.sqrt(np.maximum(area2, np.finfo(float).tiny))
    inside = area2 > 0
    for u, v in ((a, b), (b, c), (c, a)):  # the projection is on the inner side of every edge
        inside &= _dot(np.cross(v - u, points - u), normal) >= 0
    edges = np.minimum.reduce([segment_distance(points, u, v) for u, v in ((a, b), (b, c), (c, a))])
    return np.where(inside, np.abs(height), edges)


def distance_to_surface(points, vertices, triangles):
    """(P,) distance from each point to the surface of the triangles. Only the triangles that can be nearest are
    measured: a triangle's distance is at least the distance to its centroid minus its radius, and at most the
    distance to its centroid, so one whose lower bound exceeds the best upper bound is never the nearest."""
    corners = vertices[triangles]
    centroids = corners.mean(axis=1)
    radii = np.linalg.norm(corners - centroids[:, None, :], axis=2).max(axis=1)
    to_centroids = np.linalg.norm(points[:, None, :] - centroids[None, :, :], axis=2)
    point, triangle = np.nonzero(to_centroids - radii[None, :] <= to_centroids.min(axis=1)[:, None])
    distances = point_triangle_distance(points[point], corners[triangle])
    nearest = np.full(len(points), np.inf)
    np.minimum.at(nearest, point, distances)
    return nearest


def hausdorff(mesh_a, mesh_b):
    """Symmetric Hausdorff distance of two triangle meshes' surfaces, over the vertices of each (see module)."""
    return max(distance_to_surface(mesh_a[0], *mesh_b).max(), distance_to_surface(mesh_b[0], *mesh_a).max())


def boundary_mesh(pair, t):
    boundary = pipcore.interpolate(operand(pair, "a"), operand(pair, "b")).boundary(t)
    return np.asarray(boundary.vertices), fan_triangles(boundary.face_sizes, boundary.face_indices), boundary


def diagonal(vertices):
    return float(np.linalg.norm(vertices.max(axis=0) - vertices.min(axis=0)))


def test_the_reference_covers_the_issues_cases():
    assert PAIRS == ["cube_icosphere2", "irregular_hulls", "uvsphere16x8_cone"]
    assert INFO["ts"] == [0.25, 0.5, 0.8] and INFO["openscad"].startswith("OpenSCAD version")


@pytest.mark.parametrize("pair, t", CASES)
def test_volume_is_openscads(pair, t):
    vertices, triangles, boundary = boundary_mesh(pair, t)
    want = triangle_volume(*openscad(pair, t))
    assert triangle_volume(vertices, triangles) == pytest.approx(want, rel=VOLUME_RTOL)
    assert S.signed_volume(vertices, checks.faces_of(boundary)) == pytest.approx(want, rel=VOLUME_RTOL)


@pytest.mark.parametrize("pair, t", CASES)
def test_surface_is_openscads(pair, t):
    vertices, triangles, _ = boundary_mesh(pair, t)
    reference = openscad(pair, t)
    assert hausdorff((vertices, triangles), reference) <= HAUSDORFF_OF_DIAGONAL * diagonal(reference[0])


@pytest.mark.parametrize("pair", PAIRS)
def test_the_comparison_sees_a_wrong_t(pair):
    """The bounds are tight enough to tell C(0.5) from C(0.501): a check that cannot fail checks nothing."""
    vertices, triangles, _ = boundary_mesh(pair, 0.501)
    reference = openscad(pair, 0.5)
    assert hausdorff((vertices, triangles), reference) > 100 * HAUSDORFF_OF_DIAGONAL * diagonal(reference[0])
    assert triangle_volume(vertices, triangles) != pytest.approx(triangle_volume(*reference), rel=VOLUME_RTOL)


def test_point_triangle_distance_against_closed_forms():
    """The distance written here, on points whose nearest feature is known: the face, an edge, a corner."""
    corners = np.array([[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]])
    points = np.array([[0.5, 0.5, 3.0], [1.0, -1.0, 0.0], [-3.0, -4.0, 0.0], [2.0, 2.0, 1.0], [0.5, 0.5, 0.0]])
    want = [3.0, 1.0, 5.0, np.sqrt(2.0 + 1.0), 0.0]
    assert point_triangle_distance(points, np.repeat(corners, len(points), axis=0)) == pytest.approx(want, abs=1e-15)


def test_distance_to_surface_is_the_brute_force_minimum():
    """The pruned search finds the same nearest triangle as measuring every one."""
    rng = np.random.default_rng(5)
    vertices, triangles, _ = boundary_mesh("irregular_hulls", 0.5)
    points = rng.normal(size=(40, 3)) * 1.5
    brute = [point_triangle_distance(np.repeat(p[None], len(triangles), axis=0), vertices[triangles]).min()
             for p in points]
    assert distance_to_surface(points, vertices, triangles) == pytest.approx(brute, abs=0)
