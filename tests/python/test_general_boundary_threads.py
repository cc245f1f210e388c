"""general_boundary classifies its pieces in threads (solid.cpp outside_in_front; PIPCORE_THREADS sets how many,
1 for none but the caller's): the solid must not depend on how many threads made it, and progress, cancelling
and errors must still reach the caller.

The references are the one-thread solids (whose correctness the other general_boundary tests check against the
union-of-convex-pieces oracle): every array equal, not merely close. The threads are kept between calls
(in_threads.hpp's Pool): callers on several threads at once and a forked child must get the same solids.
"""
import os
import signal
import threading
import time

import numpy as np
import pytest

import nonconvex as N
import pipcore
import test_general_boundary as G
import test_general_boundary_random as R


def solid_arrays(bd):
    return [np.asarray(bd.vertices), np.asarray(bd.face_sizes), np.asarray(bd.face_indices),
            np.asarray(bd.face_origins), np.asarray(bd.vertex_origins)]


def torus_and_cube(float32=True):
    torus = N.round_torus(24, 12, float32=float32)
    return G.polyhedron(torus), G.polyhedron(G.box((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5)))


def cases():
    """(A, B, t): the benchmark's torus ⊕ cube in float32 and float64, and random pairs of the oracle search."""
    for float32 in (True, False):
        a, b = torus_and_cube(float32)
        yield pytest.param(a, b, 0.5, id=f"torus-cube-{'float32' if float32 else 'float64'}")
    # flat faces in one plane facing opposite ways (a U ⊕ a cross): their supports differ
    yield pytest.param(G.polyhedron(N.u_shape().transformed(None, (0.5, -0.25, 0.2))), G.polyhedron(N.cross_shape()),
                       0.5, id="u-cross")
    for seed in (3, 8, 21, 33):
        sa, sb, t, _ = R.pair(seed)
        yield pytest.param(G.polyhedron(sa), G.polyhedron(sb), t, id=f"seed{seed}")


def with_threads(monkeypatch, threads, call):
    monkeypatch.setenv("PIPCORE_THREADS", str(threads))
    return call()


@pytest.mark.parametrize("a, b, t", cases())
def test_the_solid_does_not_depend_on_the_threads(monkeypatch, a, b, t):
    pip = pipcore.interpolate(a, b, method="general")
    one = solid_arrays(with_threads(monkeypatch, 1, lambda: pipcore.general_boundary(a, b, pip, t)))
    assert len(one[1]) > 0
    for threads in (2, 3, 8):
        many = solid_arrays(with_threads(monkeypatch, threads, lambda: pipcore.general_boundary(a, b, pip, t)))
        for x, y in zip(one, many):
            np.testing.assert_array_equal(x, y)


def test_threads_below_one_or_not_numbers_mean_the_default(monkeypatch):
    a, b = torus_and_cube()
    pip = pipcore.interpolate(a, b, method="general")
    one = solid_arrays(with_threads(monkeypatch, 1, lambda: pipcore.general_boundary(a, b, pip, 0.5)))
    for value in ("0", "-3", "many"):
        other = solid_arrays(with_threads(monkeypatch, value, lambda: pipcore.general_boundary(a, b, pip, 0.5)))
        for x, y in zip(one, other):
            np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("threads", [1, 4])
def test_progress_reaches_the_caller_and_false_cancels(monkeypatch, threads):
    """The report runs on the calling thread (a Python callback there), with growing counts, and False stops
    every thread."""
    a, b = torus_and_cube()
    pip = pipcore.interpolate(a, b, method="general")
    seen, callers = [], set()

    def report(units):
        seen.append(units)
        callers.add(threading.get_ident())
        return len(seen) < 2

    with pytest.raises(pipcore.Cancelled):
        with_threads(monkeypatch, threads, lambda: pipcore.general_boundary(a, b, pip, 0.5, progress=report))
    assert len(seen) == 2 and 0 < seen[0] < seen[1]
    assert callers == {threading.get_ident()}
    # and the next build is whole
    bd = with_threads(monkeypatch, threads, lambda: pipcore.general_boundary(a, b, pip, 0.5))
    assert N.directed_edge_problems(G.faces_of(bd)) == []


def test_a_token_set_during_the_classification_stops_it(monkeypatch):
    """A larger build (48×24 torus ⊕ cube, tens of thousands of units): the token, set at the first report, is
    read at the next check on the calling thread, which stops the classifying threads with it."""
    torus = N.round_torus(48, 24, float32=True)
    a, b = G.polyhedron(torus), G.polyhedron(G.box((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5)))
    pip = pipcore.interpolate(a, b, method="general")
    token = pipcore.CancelToken()
    seen = []

    def report(units):
        seen.append(units)
        token.cancel()
        return True

    with pytest.raises(pipcore.Cancelled):
        with_threads(monkeypatch, 4, lambda: pipcore.general_boundary(a, b, pip, 0.5, progress=report, cancel=token))
    assert len(seen) == 1


def test_callers_on_several_threads_at_once(monkeypatch):
    """Four Python threads build at once (the GIL is released): one uses the kept threads (in_threads.hpp's
    Pool), the others find it busy and start their own; every solid is the one-thread solid."""
    a, b = torus_and_cube()
    pip = pipcore.interpolate(a, b, method="general")
    one = solid_arrays(with_threads(monkeypatch, 1, lambda: pipcore.general_boundary(a, b, pip, 0.5)))
    monkeypatch.setenv("PIPCORE_THREADS", "2")
    solids, errors = [None] * 4, []

    def build(k):
        try:
            solids[k] = solid_arrays(pipcore.general_boundary(a, b, pip, 0.5))
        except Exception as e:  # reported below, with the thread's number
            errors.append((k, e))

    callers = [threading.Thread(target=build, args=(k,)) for k in range(4)]
    for c in callers:
        c.start()
    for c in callers:
        c.join(timeout=120)
    assert not any(c.is_alive() for c in callers) and errors == []
    for many in solids:
        for x, y in zip(one, many):
            np.testing.assert_array_equal(x, y)


@pytest.mark.skipif(not hasattr(os, "fork"), reason="fork() is POSIX")
@pytest.mark.filterwarnings("ignore:This process .* is multi-threaded:DeprecationWarning")  # Python 3.12+: the point
def test_a_forked_child_builds_without_the_parents_threads(monkeypatch, tmp_path):
    """After the parent built in threads (the Pool's threads exist), a forked child has none of them: its build
    must neither wait for them nor differ."""
    a, b = torus_and_cube()
    pip = pipcore.interpolate(a, b, method="general")
    monkeypatch.setenv("PIPCORE_THREADS", "2")
    parent = solid_arrays(pipcore.general_boundary(a, b, pip, 0.5))
    out = tmp_path / "child.npz"
    pid = os.fork()
    if pid == 0:  # the child: no pytest machinery, only the build and its arrays
        try:
            np.savez(out, *solid_arrays(pipcore.general_boundary(a, b, pip, 0.5)))
        finally:
            os._exit(0)
    deadline = time.monotonic() + 120
    while os.waitpid(pid, os.WNOHANG) == (0, 0):
        if time.monotonic() > deadline:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            pytest.fail("the forked child's build did not finish in 120 s")
        time.sleep(0.05)
    child = np.load(out)
    for k, x in enumerate(parent):
        np.testing.assert_array_equal(x, child[f"arr_{k}"])
