"""The PIP as Blender evaluates it (shape keys mixed by the keyframed value) against independent references.

Tolerances. Blender stores coordinates and mixes shape keys in float32 (unit roundoff 2^-24 ≈ 6e-8). With
coordinates of magnitude up to ~3 on shapes of size ~2, each vertex carries a relative error of about 1e-7,
and the volume, a sum of products of three coordinates, inherits a few times that at worst (measured on these
pairs: at most 9e-8, as rounding errors mostly cancel). Relative 1e-6 covers the float32 budget with a
margin, and is far below any real error: a missing face or a vertex from the wrong pair changes the volume
by percents.
"""
import numpy as np
import pytest

from helpers import PLACE_A, PLACE_B, add_primitive, hull_of_sums, merged_facet_count, pip_object, run_pip, \
    select_pair, signed_volume, world_mesh

PAIRS = [("cube", "cone"), ("cylinder", "icosphere"), ("uvsphere", "cube"), ("cone", "uvsphere"),
         ("icosphere", "cylinder")]
VOLUME_RTOL = 1e-6  # float32 storage and mixing, see the module docstring
SUPPORT_ATOL = 1e-5  # float32 rounding of coordinates of magnitude ~3 (3e-7) plus margin
# Hull triangles of one true face differ in normal by up to ~2e-6 rad (float32 input noise); distinct faces of
# these shapes differ by more than 1e-3 rad. 1e-4 sits in that gap.
FACET_ANGLE_TOLERANCE = 1e-4


@pytest.fixture(params=PAIRS, ids=lambda pair: f"{pair[0]}-{pair[1]}")
def built(request, empty_scene):
    """(world vertices of A, of B, the PIP object); the scene runs frames 1..101 so frame 1 + 100·t is t."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    a = add_primitive(request.param[0], "A", **PLACE_A)
    b = add_primitive(request.param[1], "B", **PLACE_B)
    a_mesh, b_mesh = world_mesh(a), world_mesh(b)
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    return a_mesh, b_mesh, pip_object()


def evaluated_at(scene, obj, t):
    """The PIP's evaluated world mesh at the frame where the keyframed value is t, checking the value."""
    scene.frame_set(1 + round(100 * t))
    assert obj.data.shape_keys.key_blocks["PIP"].value == pytest.approx(t, abs=1e-6)
    return world_mesh(obj)


def test_first_frame_has_volume_of_a(built, empty_scene):
    (va, pa), _, obj = built
    assert signed_volume(*evaluated_at(empty_scene, obj, 0.0)) == pytest.approx(signed_volume(va, pa),
                                                                                   rel=VOLUME_RTOL)


def test_last_frame_has_volume_of_b(built, empty_scene):
    _, (vb, pb), obj = built
    assert signed_volume(*evaluated_at(empty_scene, obj, 1.0)) == pytest.approx(signed_volume(vb, pb),
                                                                                   rel=VOLUME_RTOL)


@pytest.mark.parametrize("t", [0.25, 0.5, 0.75])
def test_inner_frames_have_volume_of_hull_of_sums(built, empty_scene, t):
    (va, _), (vb, _), obj = built
    expected = hull_of_sums(va, vb, t).volume
    assert signed_volume(*evaluated_at(empty_scene, obj, t)) == pytest.approx(expected, rel=VOLUME_RTOL)


def test_vertex_and_face_counts_equal_those_of_the_hull(built):
    """Each PIP vertex is one vertex of C(t) for 0 < t < 1, each PIP face one face (coplanar facets merged)."""
    (va, _), (vb, _), obj = built
    hull = hull_of_sums(va, vb, 0.5)
    assert len(obj.data.vertices) == len(hull.vertices)
    assert len(obj.data.polygons) == merged_facet_count(hull, FACET_ANGLE_TOLERANCE)


def test_support_function_is_additive(built, empty_scene):
    """h_C(n) = (1-t)·h_A(n) + t·h_B(n) for 200 random directions n at t = 0.5."""
    (va, _), (vb, _), obj = built
    directions = np.random.default_rng(5).normal(size=(200, 3))
    vc, _ = evaluated_at(empty_scene, obj, 0.5)
    expected = 0.5 * (va @ directions.T).max(axis=0) + 0.5 * (vb @ directions.T).max(axis=0)
    np.testing.assert_allclose((vc @ directions.T).max(axis=0), expected, atol=SUPPORT_ATOL)


def test_face_normals_are_constant_in_t(built, empty_scene):
    """Faces move parallel to themselves: each face's normal at t=0.25 equals its normal at t=0.75."""
    obj = built[2]
    normals = []
    for t in (0.25, 0.75):
        vertices, polygons = evaluated_at(empty_scene, obj, t)
        normals.append(np.array([newell_normal(vertices[list(p)]) for p in polygons]))
    np.testing.assert_allclose(normals[0], normals[1], atol=1e-3)  # float32 noise on small faces


def newell_normal(points):
    """Unit normal of a (possibly tiny) planar polygon by Newell's method."""
    n = np.cross(points, np.roll(points, -1, axis=0)).sum(axis=0)
    return n / np.linalg.norm(n)


def test_mirrored_source_keeps_outward_faces(empty_scene):
    """A negative scale turns A's windings inward in world space; the reader must turn them back."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    a = add_primitive("cone", "A", location=(-1.5, 0.0, 0.0), rotation=(0.3, 0.0, 0.0), scale=(-1.0, 1.0, 0.8))
    b = add_primitive("icosphere", "B", **PLACE_B)
    (va, pa), (vb, _) = world_mesh(a), world_mesh(b)
    assert signed_volume(va, pa) < 0  # the precondition: Blender's windings really are inward here
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    obj = pip_object()
    assert signed_volume(*evaluated_at(empty_scene, obj, 0.0)) == pytest.approx(-signed_volume(va, pa),
                                                                                   rel=VOLUME_RTOL)
    expected = hull_of_sums(va, vb, 0.5).volume
    assert signed_volume(*evaluated_at(empty_scene, obj, 0.5)) == pytest.approx(expected, rel=VOLUME_RTOL)
