"""boundary(t): the exact solid of a convex family at one t (or weights), a closed oriented 2-manifold (#12).

Reference: Qhull of all sums of vertices of the shapes with non-zero weight (reference.merged_hull, which
merges Qhull's coplanar simplices and counts true corners); at t = 0 and 1 the sources themselves. The
degenerate pairs (exactly parallel faces and edges) are those of test_degenerate_pairs. Nothing here reads
pipcore's own volumes or counts as a reference.
"""
import itertools

import numpy as np
import pytest

import checks
import pipcore
import reference as ref
import shapes as S
from test_degenerate_pairs import build_integer, build_integer_unrotated, build_library

#: Volumes against Qhull: both are sums of rounded products of coordinates of size ~1 (1e-16 each), over at
#: most a few thousand terms; 1e-9 relative is the issue's bound and leaves 4 decades for rounding.
VOLUME_RTOL = 1e-9
#: A boundary vertex and a Qhull corner are the same point within this fraction of the diagonal: both are
#: one rounded weighted sum of the same coordinates (1e-16), reference.EXACT_DIST_TOL bounds Qhull's merging.
POINT_TOL = ref.EXACT_DIST_TOL

TS = (0.0, 0.25, 0.5, 1.0)


class AsFamily:
    """A Boundary read by checks.py's PIP checks (positions are the same at every t)."""

    def __init__(self, boundary):
        self.boundary = boundary
        self.num_vertices, self.num_faces = boundary.num_vertices, boundary.num_faces
        self.face_sizes, self.face_indices = boundary.face_sizes, boundary.face_indices
        self.face_normals = boundary.face_normals

    def positions(self, t):
        return self.boundary.vertices


def same_point_sets(points, reference_points, scale):
    """Every point is within POINT_TOL·scale of a reference point and vice versa, with equal counts."""
    from scipy.spatial import cKDTree
    p, q = np.asarray(points), np.asarray(reference_points)
    assert len(p) == len(q), f"{len(p)} vertices, the reference has {len(q)} corners"
    far_p = cKDTree(q).query(p)[0].max()
    far_q = cKDTree(p).query(q)[0].max()
    assert max(far_p, far_q) <= POINT_TOL * scale, f"vertex sets differ by {max(far_p, far_q):.3e}"


def assert_exact_solid(boundary, reference_points):
    """boundary is a closed, outward, convex 2-manifold with no zero-area faces and no coplanar neighbours,
    whose volume and corners are those of the hull of ``reference_points``."""
    mesh = AsFamily(boundary)
    checks.assert_closed_manifold(mesh)
    checks.assert_outward_and_convex(mesh, None)
    checks.assert_normals(mesh, ts=(None,))
    checks.assert_faces_planar_positive(mesh, None)
    checks.assert_no_coplanar_neighbours(mesh, ref.EXACT_ANGLE_TOL)
    hull = ref.merged_hull(reference_points)
    assert checks.pip_volume(mesh, None) == pytest.approx(hull.volume, rel=VOLUME_RTOL)
    same_point_sets(boundary.vertices, hull.corners, ref.diagonal(reference_points))
    assert boundary.num_faces == hull.num_faces


def check_pair(sa, sb, ts=TS):
    a, b = pipcore.Polyhedron(*sa), pipcore.Polyhedron(*sb)
    pip = pipcore.interpolate(a, b)
    assert pip.exact
    for t in ts:
        boundary = pip.boundary(t)
        assert_exact_solid(boundary, ref.pairwise_sums(a.vertices, b.vertices, t))
        assert np.array_equal(boundary.face_normals, pip.face_normals[boundary.face_origins])
        # Each vertex is the family vertex it names, at t; each corner's family corner is at that vertex.
        assert np.array_equal(boundary.vertices, pip.positions(t)[boundary.vertex_origins])
        origin_of_corner = pip.face_indices[boundary.corner_origins]
        assert np.array_equal(pip.positions(t)[origin_of_corner], boundary.vertices[boundary.face_indices])
    return a, b, pip


@pytest.mark.parametrize("seed", range(15))
def test_integer_hulls(seed):
    check_pair(*build_integer_unrotated(seed))


@pytest.mark.parametrize("seed", range(15))
def test_integer_hull_and_axis_rotated_integer_hull(seed):
    check_pair(*build_integer(seed))


@pytest.mark.parametrize("seed", range(30))
def test_library_shape_and_axis_rotated_library_shape(seed):
    check_pair(*build_library(seed))


@pytest.mark.parametrize("name, pair", [
    ("cube+cube", (S.cube(), S.cube(1.0, (3.0, 0.0, 0.0)))),
    ("cube+box", (S.cube(), S.box((1.0, 3.0, 0.5)))),
    ("cube+triangulated_cube", (S.cube(), S.triangulated_cube(1.5))),
    ("cylinder8+cylinder8", (S.cylinder(8), S.cylinder(8, radius=2.0, height=0.5))),
    ("cube+octahedron", (S.cube(), S.octahedron())),
    ("tetrahedron+point_reflection", (S.tetrahedron(), S.point_reflection(S.tetrahedron()))),
    ("uv_sphere+cone", (S.uv_sphere(24, 12), S.cone(16))),
])
def test_named_degenerate_pairs(name, pair):
    check_pair(*pair, ts=(0.0, 1e-3, 0.3, 0.5, 1.0 - 1e-3, 1.0))


@pytest.mark.parametrize("t, which", [(0.0, 0), (1.0, 1)])
def test_ends_are_the_sources(t, which):
    """At t = 0 the boundary is A (its volume, its very vertices), at t = 1 it is B: the faces of the other
    source's features collapse and the vertices that come from one vertex of the source merge."""
    sa, sb = S.uv_sphere(16, 8), S.transformed(S.cube(), S.rotation_about((1, 2, 3), 0.4), (0.5, 0.0, 0.0))
    shapes = [pipcore.Polyhedron(*sa), pipcore.Polyhedron(*sb)]
    pip = pipcore.interpolate(*shapes)
    boundary = pip.boundary(t)
    source = shapes[which]
    assert boundary.num_faces == source.num_faces and boundary.num_vertices == source.num_vertices
    assert sorted(map(tuple, boundary.vertices)) == sorted(map(tuple, source.vertices))  # exactly: 1·a + 0·b
    assert S.signed_volume(boundary.vertices, checks.faces_of(boundary)) == pytest.approx(
        S.signed_volume(source.vertices, checks.faces_of(source)), rel=VOLUME_RTOL)
    dims = pip.face_kinds[boundary.face_origins] // 3 if which == 0 else pip.face_kinds[boundary.face_origins] % 3
    assert (dims == 2).all(), "only faces that carry a face of the source keep an area at its end"


def z_cube(angle, size=2.0):
    return S.transformed(S.cube(size), S.rotation_about((0, 0, 1), angle))


def three_shapes():
    """Three z-prisms: at the side normal of the third one (15°), the first two give parallel vertical edges."""
    return [pipcore.Polyhedron(*z_cube(a, s)) for a, s in ((0.0, 2.0), (np.pi / 6, 1.0), (np.pi / 12, 1.5))]


def sums(polyhedra, weights):
    """Every Σ wᵢ·vᵢ over one vertex of each shape with non-zero weight."""
    kept = [(w, np.asarray(p.vertices)) for w, p in zip(weights, polyhedra) if w > 0]
    return np.array([sum(w * v for (w, _), v in zip(kept, choice))
                     for choice in itertools.product(*(vs for _, vs in kept))])


@pytest.mark.parametrize("weights", [(0.2, 0.3, 0.5), (0.5, 0.5, 0.0), (0.3, 0.0, 0.7), (0.0, 0.4, 0.6),
                                     (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)])
def test_three_shapes_with_zero_weights(weights):
    """Σ wᵢ·Pᵢ, k = 3: a zero weight drops the faces of that shape's features; E ⊕ E ⊕ F faces whose two edges
    are parallel collapse with the face's weight (weights (0.5, 0.5, 0): an exact cross product decides)."""
    shapes = three_shapes()
    family = pipcore.combine(shapes)
    assert family.exact
    assert_exact_solid(family.boundary(list(weights)), sums(shapes, weights))


@pytest.mark.parametrize("t", [0.0, 0.5, 1.0])
def test_bezier_of_degree_2(t):
    """A Bézier PIP at t = 0 / 1 has two zero weights: the boundary is its first / last control."""
    shapes = [pipcore.Polyhedron(*s) for s in (S.icosphere(1), S.cube(), S.cylinder(7, 0.8, 1.0))]
    bezier = pipcore.bezier(shapes)
    weights = [(1 - t) ** 2, 2 * t * (1 - t), t ** 2]
    assert_exact_solid(bezier.boundary(t), sums(shapes, weights))


def test_patch_corner_is_its_shape():
    shapes = [pipcore.Polyhedron(*z_cube(a)) for a in (0.0, 0.2, 0.5, 0.9)]
    patch = pipcore.bilinear(*shapes)
    assert_exact_solid(patch.boundary(0.0, 1.0), np.asarray(shapes[1].vertices))
    assert_exact_solid(patch.boundary(0.5, 0.25), sums(shapes, pipcore_weights(0.5, 0.25)))


def pipcore_weights(u, v):
    return [(1 - u) * (1 - v), (1 - u) * v, u * (1 - v), u * v]


def test_arrays_give_the_same_boundary():
    """combination_boundary (a family read back from a mesh: vertex ids from equal positions) gives the faces
    PIP.boundary gives."""
    a, b = pipcore.Polyhedron(*S.cube()), pipcore.Polyhedron(*S.cylinder(6))
    pip = pipcore.interpolate(a, b)
    controls = np.stack([pip.v0, pip.v1])
    sources = np.stack([np.unique(c, axis=0, return_inverse=True)[1].ravel() for c in controls], axis=1)
    dims = np.stack([pip.face_kinds // 3, pip.face_kinds % 3], axis=1)
    for t in (0.0, 0.5, 1.0):
        got = pipcore.combination_boundary(controls, sources, pip.face_sizes, pip.face_indices, dims, [1 - t, t])
        want = pip.boundary(t)
        assert np.array_equal(got.face_origins, want.face_origins)
        assert np.array_equal(got.vertices[got.face_indices], want.vertices[want.face_indices])


def test_errors():
    a, b = pipcore.Polyhedron(*S.cube()), pipcore.Polyhedron(*S.octahedron())
    pip = pipcore.interpolate(a, b)
    for t in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match="t must be"):
            pip.boundary(t)
    family = pipcore.combine([a, b])
    with pytest.raises(ValueError, match="2 weights"):
        family.boundary([1.0])
    with pytest.raises(ValueError, match=">= 0"):
        family.boundary([1.5, -0.5])
    with pytest.raises(ValueError, match="a weight > 0"):
        family.boundary([0.0, 0.0])
    l_shape = pipcore.Polyhedron(*S.l_prism())
    superset = pipcore.interpolate(l_shape, a)
    assert not superset.exact
    with pytest.raises(ValueError, match="exact"):
        superset.boundary(0.5)
    dims = np.stack([pip.face_kinds // 3, pip.face_kinds % 3], axis=1)
    controls, sources = np.stack([pip.v0, pip.v1]), pip.sources
    with pytest.raises(ValueError, match="face_dims"):
        pipcore.combination_boundary(controls, sources, pip.face_sizes, pip.face_indices, dims[:-1], [0.5, 0.5])
    with pytest.raises(ValueError, match="out of range"):
        pipcore.combination_boundary(controls, sources, pip.face_sizes, pip.face_indices + 1000, dims, [0.5, 0.5])
    with pytest.raises(pipcore.GeometryError, match="corners"):  # every vertex merged into one
        pipcore.combination_boundary(controls, np.zeros_like(sources), pip.face_sizes, pip.face_indices,
                                     np.full_like(dims, 2), [0.5, 0.5])


@pytest.mark.parametrize("t", [0.0, 0.5, 1.0])
def test_addon_reads_the_solid_from_mesh_arrays(t):
    """pip_addon.core.exact_solid as Apply at Frame uses it (arrays of a two-part PIP in float32, as a mesh stores
    them): parts that touch at a vertex stay apart, and the edge corners name the family edge that runs to the next
    boundary corner (its end is at that corner's position)."""
    from pip_addon.core import exact_solid
    cube, octahedron = S.cube(), S.octahedron()
    parts = [pipcore.interpolate(pipcore.Polyhedron(*cube), pipcore.Polyhedron(*octahedron)),
             pipcore.interpolate(pipcore.Polyhedron(*S.cube(2.0, (2.0, 2.0, 2.0))),  # shares the corner (1, 1, 1)
                                 pipcore.Polyhedron(*S.octahedron()))]
    offset = parts[0].num_vertices
    arrays = exact_solid.FamilyArrays(
        controls=np.stack([np.concatenate([p.v0 for p in parts]), np.concatenate([p.v1 for p in parts])])
        .astype(np.float32).astype(np.float64),
        face_sizes=np.concatenate([p.face_sizes for p in parts]),
        face_indices=np.concatenate([parts[0].face_indices, parts[1].face_indices + offset]),
        face_dims=np.concatenate([np.stack([p.face_kinds // 3, p.face_kinds % 3], axis=1) for p in parts]),
        face_pairs=np.repeat([0, 1], [p.num_faces for p in parts]))
    boundary = exact_solid.exact_solid(arrays, [1 - t, t])
    faces = checks.faces_of(boundary)
    directed = {(f[k], f[(k + 1) % len(f)]) for f in faces for k in range(len(f))}
    assert len(directed) == len(boundary.face_indices) and all((w, u) in directed for u, w in directed)
    assert boundary.num_vertices - len(directed) // 2 + len(faces) == 4  # two spheres, not pinched at (1, 1, 1)
    assert boundary.num_faces == sum(p.boundary(t).num_faces for p in parts)
    positions = np.tensordot([1 - t, t], arrays.controls, axes=1)
    ends = arrays.face_indices[exact_solid.edge_corners(boundary, arrays.face_sizes)]
    sizes = boundary.face_sizes
    starts = np.repeat(np.cumsum(sizes) - sizes, sizes)
    following = boundary.face_indices[starts + (np.arange(len(starts)) - starts + 1) % np.repeat(sizes, sizes)]
    # the family corner after the edge corner in its face is where the next boundary corner is
    family_starts = np.repeat(np.cumsum(arrays.face_sizes) - arrays.face_sizes, arrays.face_sizes)
    corner = exact_solid.edge_corners(boundary, arrays.face_sizes)
    size = np.repeat(arrays.face_sizes, arrays.face_sizes)[corner]
    after = arrays.face_indices[family_starts[corner] + (corner - family_starts[corner] + 1) % size]
    assert np.array_equal(positions[after], boundary.vertices[following])
    assert np.array_equal(positions[ends], boundary.vertices[boundary.face_indices])
