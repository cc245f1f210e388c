"""pipcore.split_bent, the add-on's split of bent polygons into Blender's tessellation in C++ (issue #13), against
the numpy code it replaced (numpy_measures.split_bent, kept verbatim) on bent n-gons of prisms, cylinders and
L prisms with corners lifted, fanned from random corners, triangles grouped or shuffled (test_addon_core checks
the split's volume against the triangles' closed form on a cube and an L prism). Blender's own loop_triangles
are the input in blender_tests/test_live.py (a dragged cube corner, whose quads Blender folds either way),
which runs the add-on's split through it.
"""
import os
import pathlib

import numpy as np
import pytest

os.environ.setdefault("PIPCORE_PATH", str(pathlib.Path(__file__).resolve().parents[2] / "build" / "cpp"))

import numpy_measures as ref  # noqa: E402
import shapes  # noqa: E402  (tests/python, on sys.path by conftest)
from pip_addon.core import solids  # noqa: E402
from pip_addon.core.interpolate import MeshArrays, native  # noqa: E402

#: Lifts either well past the bent threshold (sin(COPLANAR_TOLERANCE) of a polygon's size) or far below it, so
#: the two implementations' rounding cannot disagree on which polygons are bent.
LIFTS = (3e-2, 1e-3, 1e-14)


def tessellated(vertices, faces, rng, shuffle):
    """MeshArrays of the polygons ``faces`` with each convex one fanned from a random corner (an L cap from its
    reflex corner, the one fan inside it), the triangles in polygon order or shuffled."""
    triangles, owners = [], []
    for f, polygon in enumerate(faces):
        reflex = [k for k, i in enumerate(polygon) if _reflex(vertices, polygon, k)]
        apex = reflex[0] if reflex else int(rng.integers(len(polygon)))
        p = np.roll(polygon, -apex)
        triangles += [(p[0], p[i], p[i + 1]) for i in range(1, len(p) - 1)]
        owners += [f] * (len(p) - 2)
    order = rng.permutation(len(owners)) if shuffle else np.arange(len(owners))
    return MeshArrays(vertices=np.asarray(vertices, np.float64),
                      face_sizes=np.array([len(f) for f in faces], np.int32),
                      face_indices=np.array([i for f in faces for i in f], np.int32),
                      triangles=np.array(triangles, np.int32)[order],
                      triangle_polygons=np.array(owners, np.int32)[order])


def _reflex(vertices, polygon, k):
    """True when corner k of the planar-ish ``polygon`` turns against the polygon's Newell normal."""
    p = np.asarray(vertices, np.float64)[polygon]
    normal = shapes.newell_normal(p)
    return float(np.dot(np.cross(p[k] - p[k - 1], p[(k + 1) % len(p)] - p[k]), normal)) < 0.0


def lifted(shape, rng, count):
    """``shape`` with ``count`` random vertices moved along random directions by LIFTS, the first by the largest
    (its polygons meet at an angle, so no direction leaves all of them flat: something is bent)."""
    vertices, faces = shape
    vertices = np.array(vertices, np.float64)
    for k, v in enumerate(rng.choice(len(vertices), size=count, replace=False)):
        direction = rng.normal(size=3)
        vertices[v] += (LIFTS[0] if k == 0 else rng.choice(LIFTS)) * direction / np.linalg.norm(direction)
    return vertices, faces


SHAPES = {"cube": shapes.cube(), "hexagonal prism": shapes.prism(shapes.regular_polygon(6)),
          "cylinder 12": shapes.cylinder(12), "L prism": shapes.l_prism(),
          "octagon far away": shapes.transformed(shapes.prism(shapes.regular_polygon(8)), translation=(1e4, -3e3, 7e2))}


@pytest.mark.parametrize("name", sorted(SHAPES))
@pytest.mark.parametrize("seed", range(6))
def test_split_bent_equals_the_numpy_split(name, seed):
    rng = np.random.default_rng(seed)
    vertices, faces = lifted(SHAPES[name], rng, count=1 + seed % 3)
    mesh = tessellated(vertices, faces, rng, shuffle=seed % 2 == 1)
    angle = native().COPLANAR_TOLERANCE
    got, got_ids = solids.split_bent(mesh, angle)
    want, want_ids = ref.split_bent(mesh, angle)
    np.testing.assert_array_equal(got_ids, want_ids)
    for field in ("face_sizes", "face_indices", "triangles", "triangle_polygons"):
        np.testing.assert_array_equal(getattr(got, field), getattr(want, field), err_msg=field)
    assert got is not mesh and want is not mesh


def test_a_bent_polygon_is_split_and_a_flat_one_kept():
    vertices, faces = shapes.cube()
    vertices = np.array(vertices, np.float64)
    corner = int(np.flatnonzero((vertices == 1).all(axis=1))[0])
    vertices[corner] *= 1.2
    mesh = tessellated(vertices, faces, np.random.default_rng(0), shuffle=False)
    bent, sizes, indices, owners, triangle_polygons = native().split_bent(
        mesh.vertices, mesh.face_sizes, mesh.face_indices, mesh.triangles, mesh.triangle_polygons,
        native().COPLANAR_TOLERANCE)
    touching = [k for k, f in enumerate(faces) if corner in f]
    assert bent == 3 and sorted(sizes.tolist()) == [3] * 6 + [4] * 3
    assert owners.tolist() == sorted(list(range(6)) + touching) and len(indices) == 6 * 3 + 3 * 4
    cut = np.isin(mesh.triangle_polygons, touching)
    assert (triangle_polygons[cut] == -1).all() and (sizes[triangle_polygons[~cut]] == 4).all()
    assert (owners[triangle_polygons[~cut]] == mesh.triangle_polygons[~cut]).all()


def test_nothing_bent_returns_empty_arrays():
    mesh = tessellated(*shapes.cube(), np.random.default_rng(1), shuffle=False)
    bent, sizes, indices, owners, triangle_polygons = native().split_bent(
        mesh.vertices, mesh.face_sizes, mesh.face_indices, mesh.triangles, mesh.triangle_polygons, 1e-6)
    assert bent == 0 and not len(sizes) and not len(indices) and not len(owners) and not len(triangle_polygons)
    assert solids.split_bent(mesh, 1e-6)[0] is mesh


@pytest.mark.parametrize("bad, message", [
    ({"triangles": np.zeros((2, 4), np.int32)}, "(T, 3)"),
    ({"triangles": np.array([[0, 1, 99]], np.int32), "triangle_polygons": np.zeros(1, np.int32)}, "out of range"),
    ({"triangle_polygons": np.full(12, 6, np.int32)}, "polygon index is out of range"),
    ({"triangle_polygons": np.zeros(3, np.int32)}, "3 indices per entry"),
    ({"angle": -1.0}, "angle"),
    ({"face_indices": np.full(24, 8, np.int32)}, "range"),
])
def test_bad_arrays_raise_value_error(bad, message):
    mesh = tessellated(*shapes.cube(), np.random.default_rng(2), shuffle=False)
    given = {"vertices": mesh.vertices, "face_sizes": mesh.face_sizes, "face_indices": mesh.face_indices,
             "triangles": mesh.triangles, "triangle_polygons": mesh.triangle_polygons, "angle": 1e-6, **bad}
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        native().split_bent(**given)
