"""A closed mesh that is convex up to float32 rounding is built as its exact convex hull, and says so (#11).

docs/design.md, Numbers: the bound is 8·2^-24 of the largest vertex norm. References: Qhull (scipy) for hull
volumes, closed forms for the chord of a regular polygon, and the same mesh built with the rule turned off.
"""
import numpy as np
import pytest

import pipcore
import shapes as S


def bound_of(vertices):
    """The bound docs/design.md states: four float32 ulps (8·2^-24) of the largest vertex norm."""
    return 8 * 2.0**-24 * np.linalg.norm(np.asarray(vertices, dtype=np.float64), axis=1).max()


def dented_cylinder(n, depth):
    """An n-segment double-precision cylinder (exactly convex: its ring bulges 1 - cos(pi/n) between two
    vertices, far above double rounding) with ring vertex 0, above and below, moved inward until it lies `depth`
    inside the chord of its two neighbours: it is then `depth` inside the hull of the others."""
    v, faces = S.cylinder(n)
    v = np.array(v, dtype=np.float64)
    chord = np.cos(2 * np.pi / n)  # distance of the chord from vertex n-1 to vertex 1 from the axis
    for k in np.flatnonzero(np.isclose(v[:, 0], 1.0) & np.isclose(v[:, 1], 0.0)):
        v[k, :2] = [chord - depth, 0.0]
    return v, faces


N = 8000  # the dent at 0.9 of the bound bends the side by ~7e-4 rad, well over the coplanar tolerance (2e-5)


@pytest.mark.parametrize("fraction", [0.9, 0.5])
def test_a_dent_just_under_the_bound_is_rounding_and_the_mesh_is_its_hull(fraction):
    from scipy.spatial import ConvexHull
    v, faces = dented_cylinder(N, 0.0)
    depth = fraction * bound_of(v)
    v, faces = dented_cylinder(N, depth)
    plain = pipcore.Polyhedron(v, faces, hull_within_rounding=False)
    assert not plain.is_convex  # without the rule the dent makes it non-convex: the test can fail
    p = pipcore.Polyhedron(v, faces)
    assert p.is_convex and p.replaced_by_hull
    assert p.hull_dropped == 2  # the dented vertex above and below
    assert p.hull_deviation == pytest.approx(depth, rel=1e-3)  # the chord's facet is the nearest
    assert p.volume == pytest.approx(ConvexHull(v).volume, rel=1e-12)
    assert p.num_vertices == 2 * (N - 1)
    vm = np.asarray(p.vertex_map)
    assert (vm < 0).sum() == 2


@pytest.mark.parametrize("fraction", [1.1, 10.0])
def test_a_dent_over_the_bound_stays_non_convex(fraction):
    v, faces = dented_cylinder(N, 0.0)
    v, faces = dented_cylinder(N, fraction * bound_of(v))
    p = pipcore.Polyhedron(v, faces)
    assert not p.is_convex and not p.replaced_by_hull
    assert p.hull_dropped == 0 and p.hull_deviation == 0


def test_an_exactly_convex_mesh_is_not_replaced():
    """Hull or not, an exactly convex mesh keeps its own faces (collinear and coplanar vertices included)."""
    v, faces = S.cylinder(64)
    p = pipcore.Polyhedron(v, faces)
    assert p.is_convex and not p.replaced_by_hull and p.hull_deviation == 0


def test_a_truly_non_convex_mesh_is_not_replaced():
    p = pipcore.Polyhedron(*S.l_prism())
    assert not p.is_convex and not p.replaced_by_hull


def float32_uv_sphere(segments, rings):
    """Blender's UV sphere turned by float32 angles and rounded to float32, as the corpus makes them."""
    from scipy.spatial.transform import Rotation
    v, faces = S.uv_sphere(segments, rings)
    return S.to_float32(Rotation.from_euler("xyz", [0.3, 0.7, 1.1]).apply(v)), faces


def test_float32_uv_sphere_600_by_300_is_convex_with_qhulls_volume():
    """Before (#11, session 4): a 600×300 UV sphere from Blender made a "Superset" PIP with a cone."""
    from scipy.spatial import ConvexHull
    v, faces = float32_uv_sphere(600, 300)
    plain = pipcore.Polyhedron(v, faces, hull_within_rounding=False)
    assert not plain.is_convex  # the test can fail: float32 rounding dents this sphere
    p = pipcore.Polyhedron(v, faces)
    assert p.is_convex and p.replaced_by_hull
    assert 0 < p.hull_deviation <= bound_of(v)
    # The hull is taken on the Gauss map's grid (docs/design.md, Numbers): its corners are that grid's, so its
    # volume is Qhull's up to a grid step times the area (at most 2e-7 relative here), not up to double rounding.
    assert p.volume == pytest.approx(ConvexHull(v).volume, rel=1e-9)
    assert p.hull_dropped == len(v) - p.num_vertices


def test_interpolate_auto_takes_the_convex_method_for_a_hull():
    """The PIP with a cube is the exact convex one; the plain mesh (no rule) takes the general method's superset.
    (The exact PIP has more faces than that superset here: the hull's faces are triangles, the mesh's quads
    bent by float32 rounding, about 2 triangles a quad.)"""
    v, faces = float32_uv_sphere(600, 300)
    cube = pipcore.Polyhedron(*S.cube())
    exact = pipcore.interpolate(pipcore.Polyhedron(v, faces), cube)
    superset = pipcore.interpolate(pipcore.Polyhedron(v, faces, hull_within_rounding=False), cube)
    assert exact.exact and exact.method == "convex"
    assert not superset.exact and superset.method == "general"


def test_face_map_sends_every_input_face_to_a_hull_face_that_faces_its_way():
    v, faces = float32_uv_sphere(600, 300)
    p = pipcore.Polyhedron(v, faces)
    fm = np.asarray(p.face_map)
    assert (fm >= 0).all() and (fm < p.num_faces).all()
    out_v = np.asarray(p.vertices)
    sizes, idx = np.asarray(p.face_sizes), np.asarray(p.face_indices)
    start = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    hull_n = np.cross(out_v[idx[start + 1]] - out_v[idx[start]], out_v[idx[start + 2]] - out_v[idx[start]])
    hull_n /= np.linalg.norm(hull_n, axis=1)[:, None]
    vv = np.asarray(v)
    in_n = np.array([np.cross(vv[f[1]] - vv[f[0]], vv[f[2]] - vv[f[0]]) for f in faces])
    in_n /= np.linalg.norm(in_n, axis=1)[:, None]
    assert np.einsum("ij,ij->i", in_n, hull_n[fm]).min() > 0.99  # neighbours differ by ~0.01 rad


def from_arrays(v, faces, **kw):
    sizes = np.array([len(f) for f in faces], np.int32)
    return pipcore.Polyhedron.from_arrays(v, sizes, np.concatenate([np.asarray(f, np.int32) for f in faces]), **kw)


def qhull_faces(points):
    """Qhull's facets: its triangles grouped by their (merged) facet's plane, which they share exactly."""
    from scipy.spatial import ConvexHull
    return len(np.unique(ConvexHull(points).equations, axis=0))


def test_float32_uv_sphere_is_built_convex_and_its_pip_with_a_cube_is_exact():
    """#11: "a convex mesh from Blender stays convex and exact at any resolution that float32 can represent"
    (the 24k and 100k float32 cylinders: test_conditioning.py). References: Qhull (scipy) of the same float32
    points for the volume and the face count, and of the Minkowski sum's points (every a + b) for the PIP's
    volume at t = 0.5."""
    from scipy.spatial import ConvexHull
    import checks
    import reference
    v, faces = float32_uv_sphere(600, 300)
    p = from_arrays(v, faces)
    assert p.is_convex and p.replaced_by_hull
    assert p.volume == pytest.approx(ConvexHull(v).volume, rel=1e-9)
    assert 0.5 <= p.num_faces / qhull_faces(v) <= 2
    cube = pipcore.Polyhedron(*S.cube())
    pip = pipcore.interpolate(p, cube)
    assert pip.exact and pip.method == "convex"
    sums = reference.pairwise_sums(v, np.asarray(cube.vertices), 0.5)
    assert checks.pip_volume(pip, 0.5) == pytest.approx(reference.hull_volume(sums), rel=1e-9)
