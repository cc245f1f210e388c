"""core.kept (issue #13): per-source work handed out again only for arrays that are the same to the byte.

References: a build made after core.kept.forget() (nothing reused) and the count of Polyhedron builds; the
digest is checked against edits of one byte, one dtype and one shape.
"""
import os
import pathlib

import numpy as np
import pytest

os.environ.setdefault("PIPCORE_PATH", str(pathlib.Path(__file__).resolve().parents[2] / "build" / "cpp"))

import shapes  # noqa: E402  (tests/python, on sys.path by conftest)
from pip_addon.core import interpolate, kept, pipeline  # noqa: E402
from pip_addon.core.interpolate import MeshArrays  # noqa: E402


@pytest.fixture(autouse=True)
def nothing_kept():
    """Every test starts and ends with nothing kept."""
    kept.forget()
    yield
    kept.forget()


def arrays(shape):
    """MeshArrays of a (vertices, faces) shape of shapes.py."""
    vertices, faces = shape
    return MeshArrays(vertices=np.array(vertices, np.float64), face_sizes=np.array([len(f) for f in faces], np.int32),
                      face_indices=np.array([i for f in faces for i in f], np.int32))


def test_the_digest_sees_one_bit_a_dtype_and_a_shape():
    values = np.arange(12, dtype=np.float64)
    bit = values.copy()
    bit.view(np.uint64)[5] ^= np.uint64(1)  # the last bit of one coordinate
    assert len({kept.digest(values), kept.digest(bit), kept.digest(values.astype(np.float32)),
                kept.digest(values.reshape(4, 3)), kept.digest(values, None), kept.digest(None, values)}) == 6
    assert kept.digest(values.reshape(4, 3)[:, ::-1].copy()) == kept.digest(np.ascontiguousarray(
        values.reshape(4, 3)[:, ::-1]))  # the values, not the memory layout


def test_each_slot_keeps_its_newest_entries_and_nothing_from_a_failure():
    made = []
    for key in ("a", "b", "a", "c", "a", "b"):
        kept.kept("slot", key, lambda: made.append(key) or key)
    assert made == ["a", "b", "c", "b"]  # "a" stayed (used again), "b" fell out when "c" came
    assert kept.size() == kept.PER_SLOT

    def fails():
        raise ValueError("bad mesh")
    with pytest.raises(ValueError):
        kept.kept("other", "x", fails)
    assert kept.kept("other", "x", lambda: 7) == 7


def pip_arrays(result):
    """The arrays of a BuildResult's mesh that a fresh build must give again."""
    mesh = result.mesh
    return [mesh.controls, mesh.face_sizes, mesh.face_indices, mesh.face_dims, mesh.face_polygons]


@pytest.mark.parametrize("edit", ["vertex of A", "vertex of B", "winding of B"])
def test_a_build_after_an_edit_equals_a_fresh_one_and_builds_only_the_edited_source(edit, monkeypatch):
    a = arrays(shapes.cube())
    b = arrays(shapes.transformed(shapes.uv_sphere(12, 6), translation=(0.3, 0.2, 0.1)))
    pipeline.build(a, b, pipeline.BuildOptions())
    built = []
    real = interpolate.native().Polyhedron.from_arrays
    monkeypatch.setattr(interpolate.native().Polyhedron, "from_arrays",
                        staticmethod(lambda *given: built.append(len(given[1])) or real(*given)))
    assert not built and pipeline.build(a, b, pipeline.BuildOptions()) is not None and not built
    vertices = (a if edit.endswith("A") else b).vertices.copy()
    if edit == "winding of B":  # the same vertices, every polygon turned inside out and back by a rotation
        sizes, indices = b.face_sizes, b.face_indices.copy()
        starts = np.cumsum(sizes) - sizes
        for start, size in zip(starts, sizes):
            indices[start:start + size] = np.roll(indices[start:start + size], 1)
        edited = MeshArrays(vertices=vertices, face_sizes=sizes, face_indices=indices)
    else:
        vertices[0] *= 1.0 + 1e-9
        edited = MeshArrays(vertices=vertices, face_sizes=(a if edit.endswith("A") else b).face_sizes,
                            face_indices=(a if edit.endswith("A") else b).face_indices)
    a2, b2 = (edited, b) if edit.endswith("A") else (a, edited)
    got = pipeline.build(a2, b2, pipeline.BuildOptions())
    assert built == [len(edited.face_sizes)]  # only the edited source's polyhedron was built again
    kept.forget()
    want = pipeline.build(a2, b2, pipeline.BuildOptions())
    for mine, theirs in zip(pip_arrays(got), pip_arrays(want)):
        np.testing.assert_array_equal(mine, theirs)
