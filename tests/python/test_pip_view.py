"""pipcore.PIP is a view of its k = 2 combination: its arrays are the combination's (no copy), read-only, and
kept alive by the PIP; compared with combine([a, b]), which builds the same combination."""
import gc

import numpy as np

import pipcore
import shapes as S


def pair():
    a = pipcore.Polyhedron(*S.cube())
    b = pipcore.Polyhedron(*S.octahedron())
    return a, b


def address(x):
    return x.__array_interface__["data"][0]


def test_v0_and_v1_are_the_two_halves_of_one_buffer():
    pip = pipcore.interpolate(*pair())
    assert address(pip.v1) == address(pip.v0) + pip.v0.nbytes  # controls[0] then controls[1], not two copies
    assert address(pip.v0) == address(pip.v0)  # a view each time, not a fresh array


def test_arrays_are_read_only():
    pip = pipcore.interpolate(*pair())
    for name in ("v0", "v1", "sources", "face_sizes", "face_indices", "face_normals", "face_kinds", "face_sources"):
        assert not getattr(pip, name).flags.writeable, name


def test_pip_is_combine_of_two_read_with_two_names():
    a, b = pair()
    pip, c = pipcore.interpolate(a, b), pipcore.combine([a, b])
    np.testing.assert_array_equal(pip.v0, c.controls[0])
    np.testing.assert_array_equal(pip.v1, c.controls[1])
    np.testing.assert_array_equal(pip.sources, c.sources)
    np.testing.assert_array_equal(pip.face_kinds, 3 * c.face_dims[:, 0] + c.face_dims[:, 1])
    np.testing.assert_array_equal(pip.face_sources, c.face_features)
    # cube ⊕ octahedron, a closed form: 6 F⊕V squares, 8 V⊕F triangles, 12 E⊕E faces.
    kinds = sorted(pipcore.FaceKind(int(k)).name for k in pip.face_kinds)
    assert kinds == sorted(["FV"] * 6 + ["VF"] * 8 + ["EE"] * 12)


def test_a_view_keeps_its_pip_alive():
    a, b = pair()
    v1 = pipcore.interpolate(a, b).v1  # the PIP itself is dropped at once
    gc.collect()
    junk = [np.full(len(v1) * 3, -7.0) for _ in range(50)]  # would reuse freed memory
    # Every v1 row is a vertex of the octahedron (radius 1: one coordinate ±1, the others 0).
    assert sorted(np.abs(v1).max(axis=1)) == [1.0] * len(v1) and np.abs(v1).sum(axis=1).max() == 1.0
    del junk
