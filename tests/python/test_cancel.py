"""Progress and cancellation of long builds (issue #13): pipcore's progress callback and CancelToken, and the
add-on core's monitored() block around a whole pipeline build. A cancelled build raises pipcore.Cancelled and
returns nothing; an uncancelled build with a callback gives the same faces as one without."""
import os
import pathlib
import threading

import numpy as np
import pytest

os.environ.setdefault("PIPCORE_PATH", str(pathlib.Path(__file__).resolve().parents[2] / "build" / "cpp"))

import nonconvex  # noqa: E402
import shapes  # noqa: E402
from pip_addon.core import combine, pipeline  # noqa: E402
from pip_addon.core.interpolate import MeshArrays, check_cancelled, monitored, native  # noqa: E402

pipcore = native()

#: The kernel reports every this many units of work (pip::Progress::every).
EVERY = 4096


def polyhedra():
    """A convex pair whose PIP has about 6,000 faces: more than one report."""
    turn = shapes.rotation_about((0.3, -0.5, 0.8), 0.7)
    return (pipcore.Polyhedron(*shapes.icosphere(4)),
            pipcore.Polyhedron(*shapes.transformed(shapes.uv_sphere(40, 50), turn)))


def tori(count, n=24, m=12):
    """``count`` turned round tori: a general combination far larger than one report."""
    return [pipcore.Polyhedron(*nonconvex.round_torus(n, m, rotation=shapes.rotation_about((1, k, 0.3), 0.4 * k)).mesh)
            for k in range(count)]


def arrays(result):
    """The arrays that define a build's output, for comparing two builds."""
    return [np.asarray(result.v0), np.asarray(result.v1), np.asarray(result.face_sizes),
            np.asarray(result.face_indices), np.asarray(result.face_kinds), np.asarray(result.face_sources)]


def test_progress_reports_growing_counts_and_changes_nothing():
    a, b = polyhedra()
    seen = []
    with_progress = pipcore.interpolate(a, b, progress=seen.append)
    plain = pipcore.interpolate(a, b)
    assert seen and all(later - earlier >= EVERY for earlier, later in zip(seen, seen[1:]))
    assert seen[0] >= EVERY and seen[-1] <= len(plain.face_sizes) + 2 * a.num_faces + 2 * b.num_faces
    for x, y in zip(arrays(with_progress), arrays(plain)):
        np.testing.assert_array_equal(x, y)


def test_callback_returning_false_cancels():
    a, b = polyhedra()
    calls = []
    with pytest.raises(pipcore.Cancelled):
        pipcore.interpolate(a, b, progress=lambda units: calls.append(units) or False)
    assert len(calls) == 1  # stopped at the first report


def test_callback_returning_none_or_true_goes_on():
    a, b = polyhedra()
    assert len(pipcore.interpolate(a, b, progress=lambda units: True).face_sizes) == len(
        pipcore.interpolate(a, b, progress=lambda units: None).face_sizes)


def test_token_set_before_the_build_cancels_even_a_short_one():
    token = pipcore.CancelToken()
    token.cancel()
    assert token.cancelled
    cube = pipcore.Polyhedron(*shapes.cube())
    with pytest.raises(pipcore.Cancelled):
        pipcore.interpolate(cube, cube, cancel=token)
    token.reset()
    assert not token.cancelled and pipcore.interpolate(cube, cube, cancel=token).num_faces == 6


def test_token_set_during_the_build_stops_it_at_the_next_check():
    token, calls = pipcore.CancelToken(), []

    def report(units):
        calls.append(units)
        token.cancel()  # as another thread would; the kernel reads it at its next check

    with pytest.raises(pipcore.Cancelled):
        pipcore.bezier(tori(3), progress=report, cancel=token)
    assert len(calls) == 1


def test_token_set_from_another_thread():
    # the build releases the GIL, so a thread can set the token while it runs; the 4-torus general
    # combination makes ~100k faces (many checks), so the build is still running when the token is set
    token, started = pipcore.CancelToken(), threading.Event()
    setter = threading.Thread(target=lambda: (started.wait(), token.cancel()))
    setter.start()
    with pytest.raises(pipcore.Cancelled):
        pipcore.combine(tori(4), "general", progress=lambda units: started.set(), cancel=token)
    setter.join()


def test_exception_in_the_callback_is_raised_in_place():
    a, b = polyhedra()

    def report(units):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        pipcore.interpolate(a, b, progress=report)


@pytest.mark.parametrize("build", ["combine", "bezier", "bilinear"])
def test_every_build_takes_progress_and_cancel(build):
    shapes_ = tori(4)
    call = {"combine": lambda **kw: pipcore.combine(shapes_, **kw),
            "bezier": lambda **kw: pipcore.bezier(shapes_, **kw),
            "bilinear": lambda **kw: pipcore.bilinear(*shapes_, **kw)}[build]
    with pytest.raises(pipcore.Cancelled):
        call(progress=lambda units: False)
    token = pipcore.CancelToken()
    token.cancel()
    with pytest.raises(pipcore.Cancelled):
        call(cancel=token)


def mesh(shape):
    """MeshArrays of a (vertices, faces) shape."""
    v, faces = shape
    return MeshArrays(vertices=np.asarray(v, np.float64), face_sizes=np.array([len(f) for f in faces], np.int32),
                      face_indices=np.array([i for f in faces for i in f], np.int32))


def test_monitored_pipeline_build_is_cancelled_and_uncancelled_unchanged():
    a, b = mesh(shapes.icosphere(4)), mesh(shapes.transformed(shapes.uv_sphere(40, 50),
                                                              shapes.rotation_about((0.3, -0.5, 0.8), 0.7)))
    options = pipeline.BuildOptions()
    token, seen = pipcore.CancelToken(), []
    with monitored(progress=seen.append, cancel=token):
        result = pipeline.build(a, b, options)
    assert seen
    np.testing.assert_array_equal(result.mesh.face_indices, pipeline.build(a, b, options).mesh.face_indices)
    with monitored(progress=lambda units: token.cancel(), cancel=token):
        with pytest.raises(pipcore.Cancelled):
            pipeline.build(a, b, options)


def test_monitored_combine_build_is_cancelled():
    controls = [mesh(nonconvex.round_torus(24, 12, rotation=shapes.rotation_about((1, k, 0.3), 0.4 * k)).mesh)
                for k in range(3)]
    with monitored(progress=lambda units: False):
        with pytest.raises(pipcore.Cancelled):
            combine.build("BEZIER", controls)


def test_check_cancelled_stops_python_steps_and_is_off_outside_a_block():
    check_cancelled()  # no block: nothing to check
    token = pipcore.CancelToken()
    with monitored(cancel=token):
        check_cancelled()
        token.cancel()
        with pytest.raises(pipcore.Cancelled):
            check_cancelled()
    check_cancelled()  # the block's token is gone with it


def test_limit_stops_a_build_past_it_and_lets_a_smaller_one_finish():
    from pip_addon.core.interpolate import FaceLimit
    a, b = mesh(shapes.icosphere(4)), mesh(shapes.transformed(shapes.uv_sphere(40, 50),
                                                              shapes.rotation_about((0.3, -0.5, 0.8), 0.7)))
    faces = len(pipeline.build(a, b, pipeline.BuildOptions()).mesh.face_sizes)  # about 6,000
    with monitored(limit=EVERY - 1):  # the first report, at 4,096 faces, is past it
        with pytest.raises(FaceLimit, match=f"past its limit of {EVERY - 1:,}"):
            pipeline.build(a, b, pipeline.BuildOptions())
    with monitored(limit=2 * faces):
        assert len(pipeline.build(a, b, pipeline.BuildOptions()).mesh.face_sizes) == faces


def test_limit_stops_a_general_combination_that_outgrows_its_estimate():
    # four 8 × 6 tori side by side, unturned (the case): the convex estimate says under 2,000 faces, the
    # general combination makes over 100,000
    from pip_addon.core.estimate import estimated_faces_of
    from pip_addon.core.interpolate import FaceLimit
    controls = [mesh(shapes.transformed(nonconvex.round_torus(8, 6).mesh, None, (2.5 * k, 0.0, 0.0)))
                for k in range(4)]
    limit = 4 * estimated_faces_of(controls)
    with monitored(limit=limit):
        with pytest.raises(FaceLimit):
            combine.build("BEZIER", controls)
