#!/usr/bin/python3
"""Benchmark: pipcore's convex PIP against the brute-force reference, Qhull of all pairwise vertex sums.

Inputs: Blender-style icospheres (subdivisions 1..--max-subdiv) ⊕ a UV sphere of 64 segments × 32 rings under
a fixed generic rotation (so no features are parallel). For each size it prints the median wall time of
pipcore.Polyhedron construction (both operands) and of pipcore.interpolate, the output size, and the time of
scipy.spatial.ConvexHull on the |A|·|B| points (1-t)a + t·b at t = 1/2, run in a child process so that a
timeout can stop it; sets above --max-points are skipped. This prints figures; it asserts nothing.

Run:  /usr/bin/python3 cpp/bench/bench_convex_vs_qhull.py [--max-subdiv 6] [--repeat 5]
pipcore is found like the tests find it: $PIPCORE_PATH, else <repo>/build/cpp.
"""
import argparse
import multiprocessing as mp
import os
import pathlib
import platform
import statistics
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, os.environ.get("PIPCORE_PATH", str(REPO / "build" / "cpp")))
sys.path.insert(0, str(REPO / "tests" / "python"))  # the shape library shared with the tests

import shapes as S  # noqa: E402

UV_SEGMENTS, UV_RINGS = 64, 32
ROTATION = S.rotation_about((0.3, -0.5, 0.8), 0.7)  # fixed and generic: the run is reproducible


def machine():
    model = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return model, os.cpu_count()


def median_time(fn, repeat):
    """Median wall time of ``repeat`` calls after one untimed warm-up call, and the last result."""
    result = fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def _qhull_child(a, b, repeat, queue):
    from scipy.spatial import ConvexHull
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        pts = (0.5 * a[:, None, :] + 0.5 * b[None, :, :]).reshape(-1, 3)
        hull = ConvexHull(pts)
        times.append(time.perf_counter() - t0)
        nv, ns = len(hull.vertices), len(hull.simplices)
        del hull, pts
    queue.put((statistics.median(times), nv, ns))


def qhull_time(a, b, repeat, timeout):
    """(median seconds, Qhull vertices, Qhull triangles) or a reason string. Includes forming the sums."""
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_qhull_child, args=(a, b, repeat, queue))
    proc.start()
    proc.join(timeout)
    if proc.is_alive():
        proc.terminate()
        proc.join()
        return f"timeout (>{timeout:.0f} s)"
    if proc.exitcode != 0 or queue.empty():
        return f"failed (exit {proc.exitcode})"
    return queue.get()


def fmt_s(x):
    return f"{x * 1e3:.2f} ms" if x < 1 else f"{x:.2f} s"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--max-subdiv", type=int, default=6, help="largest icosphere subdivision level (1..)")
    ap.add_argument("--min-subdiv", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=5, help="runs per pipcore measurement (median is printed)")
    ap.add_argument("--max-points", type=float, default=30e6,
                    help="skip Qhull when |A|·|B| exceeds this many points")
    ap.add_argument("--qhull-timeout", type=float, default=300.0, help="seconds before Qhull is stopped")
    ap.add_argument("--qhull-repeat", type=int, default=None,
                    help="Qhull runs per size (default: --repeat below 1M points, else 1)")
    args = ap.parse_args()

    import pipcore
    import scipy

    model, cores = machine()
    print("# pipcore convex PIP vs Qhull of pairwise sums\n")
    print(f"- machine: {model}, {cores} logical cores, {platform.system()} {platform.release()}")
    print(f"- python {platform.python_version()} ({sys.executable}), numpy {np.__version__}, "
          f"scipy {scipy.__version__}, pipcore {getattr(pipcore, '__version__', '?')} "
          f"({getattr(pipcore, '__file__', '?')})")
    print(f"- A = icosphere(k) (Blender-style, radius 1), B = UV sphere {UV_SEGMENTS}×{UV_RINGS} rotated "
          f"(generic rotation); pipcore times are the median of {args.repeat} runs after a warm-up; "
          f"Qhull time includes forming the |A|·|B| sums at t = 1/2 and runs in a child process\n")

    sb = S.transformed(S.uv_sphere(UV_SEGMENTS, UV_RINGS), ROTATION)
    rows = []
    for k in range(args.min_subdiv, args.max_subdiv + 1):
        sa = S.icosphere(k)
        t_build, (a, b) = median_time(
            lambda: (pipcore.Polyhedron(sa[0], sa[1]), pipcore.Polyhedron(sb[0], sb[1])), args.repeat)
        t_interp, pip = median_time(lambda: pipcore.interpolate(a, b), args.repeat)
        n_points = len(sa[0]) * len(sb[0])
        if n_points > args.max_points:
            q = f"skipped ({n_points / 1e6:.1f}M points > {args.max_points / 1e6:.0f}M)"
        else:
            reps = args.qhull_repeat or (args.repeat if n_points < 1e6 else 1)
            q = qhull_time(a.vertices, b.vertices, reps, args.qhull_timeout)
        rows.append((k, len(sa[1]), n_points, t_build, t_interp, pip.num_vertices, pip.num_faces, q))
        print(f"  done k={k}", file=sys.stderr, flush=True)

    print("| icosphere k | A faces | pairs A×B | Polyhedron build (A+B) | interpolate | PIP vertices "
          "| PIP faces | interpolate µs/face | Qhull sums | Qhull vertices | Qhull / (build+interpolate) "
          "| Qhull / interpolate |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for k, fa, n_points, t_build, t_interp, nv, nf, q in rows:
        per_face = t_interp / nf * 1e6
        if isinstance(q, tuple):
            tq, qv, _ = q
            qcell, qvcell = fmt_s(tq), f"{qv}" + ("" if qv == nv else " (≠)")
            ratio = f"{tq / (t_build + t_interp):.3g}×"
            ratio_interp = f"{tq / t_interp:.3g}×"  # the PIP alone, when both operands are already built
        else:
            qcell, qvcell, ratio, ratio_interp = q, "–", "–", "–"
        print(f"| {k} | {fa} | {n_points:,} | {fmt_s(t_build)} | {fmt_s(t_interp)} | {nv} | {nf} "
              f"| {per_face:.2f} | {qcell} | {qvcell} | {ratio} | {ratio_interp} |")
    print("\nµs/face roughly constant across rows = interpolate time linear in the output size. "
          "'Qhull vertices' should equal 'PIP vertices' (general position); '(≠)' marks a mismatch.")


if __name__ == "__main__":
    main()
