"""pipcore's mesh measures (mesh_moments, mesh_parts, gauss_arc_length), which the add-on's core/solids.py and
core/estimate.py call, against the numpy and scipy code they replaced (numpy_measures.py, kept as it was) and
closed forms (a box, a sphere). Issue #13."""
import math
import os
import pathlib

import numpy as np
import pytest

os.environ.setdefault("PIPCORE_PATH", str(pathlib.Path(__file__).resolve().parents[2] / "build" / "cpp"))

import nonconvex  # noqa: E402
import numpy_measures as ref  # noqa: E402
import shapes  # noqa: E402
from pip_addon.core import estimate, solids  # noqa: E402
from pip_addon.core.interpolate import MeshArrays, native  # noqa: E402

#: Both sides sum the same fan tetrahedra in double, in another order (numpy sums pairwise): relative 1e-12
#: covers the rounding of ~1e5 terms of size ~1, and a wrong formula is off by ≥ 1e-3.
REL = 1e-12


def mesh(*parts):
    """MeshArrays of (vertices, faces) shapes, one after the other."""
    offsets = np.cumsum([0] + [len(v) for v, _ in parts[:-1]])
    faces = [[i + o for i in f] for (_, fs), o in zip(parts, offsets) for f in fs]
    return MeshArrays(vertices=np.vstack([np.asarray(v, np.float64) for v, _ in parts]),
                      face_sizes=np.array([len(f) for f in faces], np.int32),
                      face_indices=np.array([i for f in faces for i in f], np.int32))


def scrambled(m, rng):
    """``m`` with its vertices renumbered at random and one unused vertex added (parts keep their order)."""
    order = rng.permutation(len(m.vertices))
    vertices = np.vstack([m.vertices[order], [[9.0, 9.0, 9.0]]])
    new_index = np.argsort(order).astype(np.int32)
    return MeshArrays(vertices=vertices, face_sizes=m.face_sizes, face_indices=new_index[m.face_indices])


def cases(rng):
    """Meshes of every kind the add-on reads: convex, non-convex, several parts, quads, n-gons, far away."""
    rotation = shapes.random_rotation(rng)
    torus = nonconvex.round_torus(24, 12)
    return {
        "uv sphere": mesh(shapes.transformed(shapes.uv_sphere(40, 20), rotation, (3.0, -2.0, 1.0))),
        "torus": mesh((torus.vertices, torus.faces)),
        "cone ngon": mesh(shapes.cone(17)),
        "three parts": mesh(shapes.cube(), shapes.transformed(shapes.icosphere(2), rotation, (5.0, 0, 0)),
                            shapes.cylinder(9)),
        "far away": mesh(shapes.transformed(shapes.box((1.0, 2.0, 3.0)), rotation, (1e4, -3e4, 2e4))),
    }


@pytest.mark.parametrize("name", ["uv sphere", "torus", "cone ngon", "three parts", "far away"])
def test_moments_match_the_numpy_reference(name, rng):
    m = cases(rng)[name]
    volume, centroid, cov = native().mesh_moments(m.vertices, m.face_sizes, m.face_indices)
    ref_volume, ref_centroid, ref_cov = ref.moments(m)
    scale = max(1.0, float(np.abs(m.vertices).max()))
    assert volume == pytest.approx(ref_volume, rel=REL)
    np.testing.assert_allclose(centroid, ref_centroid, rtol=0, atol=REL * scale)
    np.testing.assert_allclose(cov, ref_cov, rtol=0, atol=REL * np.abs(ref_cov).max())
    assert solids.volume(m) == volume  # solids is pipcore underneath


def test_sphere_moments_approach_the_closed_form():
    # A UV sphere of radius r inscribed in the ball: volume → 4/3·π·r³ and covariance → r²/5·I from below, the
    # gap O(1/n²); at 256 × 128 the faceting loses 1.3e-4 of the volume (tolerance 1e-3).
    r = 1.7
    volume, centroid, cov = solids.moments(mesh(shapes.uv_sphere(256, 128, radius=r)))
    assert volume == pytest.approx(4.0 / 3.0 * math.pi * r ** 3, rel=1e-3) and volume < 4.0 / 3.0 * math.pi * r ** 3
    np.testing.assert_allclose(centroid, 0.0, atol=1e-12)
    np.testing.assert_allclose(cov, r * r / 5.0 * np.eye(3), rtol=0, atol=1e-3 * r * r)


def test_box_moments_closed_form(rng):
    extents, centre, rotation = np.array([0.5, 3.0, 1.25]), np.array([-2.0, 7.0, 0.5]), shapes.random_rotation(rng)
    volume, centroid, cov = solids.moments(mesh(shapes.transformed(shapes.box(extents), rotation, centre)))
    assert volume == pytest.approx(extents.prod(), rel=1e-12)
    np.testing.assert_allclose(centroid, centre, atol=1e-12)
    np.testing.assert_allclose(cov, rotation @ np.diag(extents ** 2 / 12.0) @ rotation.T, atol=1e-12)


def test_flat_mesh_has_zero_volume_at_the_vertex_mean():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    volume, centroid, cov = native().mesh_moments(v, np.array([3, 3], np.int32), np.array([0, 1, 2, 0, 2, 1], np.int32))
    assert volume == 0.0 and not cov.any()
    np.testing.assert_array_equal(centroid, v.mean(axis=0))


@pytest.mark.parametrize("name", ["uv sphere", "torus", "three parts", "far away"])
def test_parts_match_the_numpy_reference(name, rng):
    m = scrambled(cases(rng)[name], rng)
    ours, theirs = solids.split_parts(m), ref.split_parts(m)
    assert len(ours) == len(theirs) == (3 if name == "three parts" else 1)
    for (part, ids), (ref_part, ref_ids) in zip(ours, theirs):
        np.testing.assert_array_equal(ids, ref_ids)
        np.testing.assert_array_equal(part.vertices, ref_part.vertices)
        np.testing.assert_array_equal(part.face_sizes, ref_part.face_sizes)
        np.testing.assert_array_equal(part.face_indices, ref_part.face_indices)


def test_parts_are_numbered_by_lowest_vertex():
    # the cube's faces come first but the icosphere has vertex 0: the icosphere is part 0
    ico, cube = shapes.icosphere(1), shapes.cube()
    m = mesh(ico, cube)
    cube_first = MeshArrays(m.vertices, np.concatenate([m.face_sizes[len(ico[1]):], m.face_sizes[:len(ico[1])]]),
                            np.concatenate([m.face_indices[3 * len(ico[1]):], m.face_indices[:3 * len(ico[1])]]))
    count, face_part, vertex_part = native().mesh_parts(*solids._loops(cube_first))
    assert count == 2
    np.testing.assert_array_equal(face_part, [1] * len(cube[1]) + [0] * len(ico[1]))
    np.testing.assert_array_equal(vertex_part, [0] * len(ico[0]) + [1] * len(cube[0]))


def test_single_part_is_the_mesh_itself(rng):
    m = cases(rng)["uv sphere"]
    [(part, ids)] = solids.split_parts(m)
    assert part is m
    np.testing.assert_array_equal(ids, np.arange(len(m.face_sizes)))


@pytest.mark.parametrize("name", ["uv sphere", "torus", "cone ngon", "three parts", "far away"])
def test_gauss_arc_length_matches_the_numpy_reference(name, rng):
    m = scrambled(cases(rng)[name], rng)
    assert estimate.gauss_arc_length(m) == pytest.approx(ref.gauss_arc_length(m), rel=REL)


def test_gauss_arc_length_skips_open_edges():
    # a cube without its top: the 4 open edges count nothing, the 8 others π/2 each
    v, faces = shapes.cube()
    top = max(range(6), key=lambda f: np.mean([v[i][2] for i in faces[f]]))
    m = mesh((v, [f for k, f in enumerate(faces) if k != top]))
    assert estimate.gauss_arc_length(m) == pytest.approx(8 * math.pi / 2, abs=1e-12)


@pytest.mark.parametrize("function", ["mesh_moments", "mesh_parts", "gauss_arc_length"])
def test_bad_loops_are_refused(function):
    call = getattr(native(), function)
    v = np.zeros((3, 3))
    with pytest.raises(ValueError, match="out of range"):
        call(v, np.array([3], np.int32), np.array([0, 1, 3], np.int32))
    with pytest.raises(ValueError, match="add up"):
        call(v, np.array([4], np.int32), np.array([0, 1, 2], np.int32))
    with pytest.raises(ValueError, match="integers"):
        call(v, np.array([3.0]), np.array([0, 1, 2], np.int32))
    with pytest.raises(ValueError, match="shape"):
        call(np.zeros((3, 2)), np.array([3], np.int32), np.array([0, 1, 2], np.int32))


@pytest.mark.parametrize("name", ["uv sphere", "torus", "cone ngon", "far away"])
def test_edge_faces_match_the_numpy_reference(name, rng):
    from pip_addon.core.interpolate import build_polyhedron, edge_faces
    poly = build_polyhedron(cases(rng)[name])
    ours = edge_faces(poly)
    np.testing.assert_array_equal(ours, ref.edge_faces(poly))
    # and each is a face that has the edge: one of its loops joins the edge's two vertices
    sizes, indices = np.asarray(poly.face_sizes), np.asarray(poly.face_indices)
    polygons = np.split(indices, np.cumsum(sizes)[:-1])
    for (u, v), f in zip(np.asarray(poly.edges), ours):
        loop = list(polygons[f])
        assert any({loop[i], loop[(i + 1) % len(loop)]} == {u, v} for i in range(len(loop)))
