"""The size estimate of general (non-convex) combinations is within 2× of the face count the build makes
(issue #13): tori side by side (the issue's case, where the convex formula is 20× too low at k = 5),
turned tori, and a torus with convex shapes, for k = 2..4. The reference is the build itself."""
import os
import pathlib

import numpy as np
import pytest

os.environ.setdefault("PIPCORE_PATH", str(pathlib.Path(__file__).resolve().parents[2] / "build" / "cpp"))

import nonconvex  # noqa: E402
import shapes  # noqa: E402
from pip_addon.core import estimate  # noqa: E402
from pip_addon.core.interpolate import MeshArrays, build_polyhedron, native  # noqa: E402


def mesh(shape):
    """MeshArrays of a (vertices, faces) shape."""
    v, faces = shape
    return MeshArrays(vertices=np.asarray(v, np.float64), face_sizes=np.array([len(f) for f in faces], np.int32),
                      face_indices=np.array([i for f in faces for i in f], np.int32))


CASES = {
    "tori side by side": lambda j: mesh(shapes.transformed(nonconvex.round_torus(8, 6).mesh, None, (2.5 * j, 0, 0))),
    "turned tori": lambda j: mesh(nonconvex.round_torus(24, 12, rotation=shapes.rotation_about((1, j, 0.3),
                                                                                                0.4 * j)).mesh),
    "torus, cube, cone": lambda j: mesh([nonconvex.round_torus(24, 12).mesh,
                                         shapes.transformed(shapes.cube(), shapes.rotation_about((1, 2, 3), 0.3)),
                                         shapes.cone(16)][j % 3]),
}


def built_faces(meshes):
    """The face count of the general combination, built."""
    return native().combine([build_polyhedron(m) for m in meshes], "general").num_faces


@pytest.mark.parametrize("k", [2, 3, 4])
@pytest.mark.parametrize("case", list(CASES))
def test_general_estimate_is_within_2x(case, k):
    meshes = [CASES[case](j) for j in range(k)]
    guess, real = estimate.estimated_combination_faces(meshes), built_faces(meshes)
    print(f"{case}, k = {k}: estimated {guess}, built {real}")
    assert real / 2 <= guess <= 2 * real


def test_convex_formula_alone_is_far_off_for_tori_side_by_side():
    # why the general estimate exists: the convex formula says under 3,000 faces for five tori, built over 60,000
    meshes = [CASES["tori side by side"](j) for j in range(5)]
    assert estimate.estimated_faces_of(meshes) * 20 < built_faces(meshes)


def test_convex_shapes_keep_the_convex_formula():
    meshes = [mesh(shapes.icosphere(2)), mesh(shapes.cube()), mesh(shapes.cone(12))]
    assert estimate.estimated_combination_faces(meshes) == estimate.estimated_faces_of(meshes)


def test_trial_builds_stop_at_the_limit_and_say_more():
    meshes = [CASES["tori side by side"](j) for j in range(4)]  # its three-torus trial makes ~1,200 faces
    assert estimate.estimated_general_faces_of(meshes, limit=1000) > 1000


@pytest.mark.parametrize("k", [2, 3, 5])
@pytest.mark.parametrize("case", list(CASES))
def test_sequence_estimate_is_within_2x(case, k):
    """A PIP Sequence is built by pipcore.sequence (the neighbouring pairs' supersets): its estimate is theirs."""
    meshes = [CASES[case](j) for j in range(k)]
    real = native().sequence([build_polyhedron(m) for m in meshes], "auto").num_faces
    guess = estimate.estimated_combination_faces(meshes, sequence=True)
    print(f"{case}, sequence of {k}: estimated {guess}, built {real}")
    assert real / 2 <= guess <= 2 * real
