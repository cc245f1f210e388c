#!/usr/bin/python3
"""Benchmark: pipcore's general (non-convex) PIP against the brute-force enumeration and OpenSCAD's minkowski().

Prints a Markdown table; asserts nothing. Cases (Blender-style meshes from tests/python's shape library, the
second operand moved off the origin and rotated so that most features are in general position):

1. torus 24×12 ⊕ cube (the cube of blender_tests/test_openscad_silhouette.py: size 0.6, rotated 0.3 rad about z)
2. torus 24×12 ⊕ icosphere (2 subdivisions, 80 faces)
3. torus 24×12 ⊕ torus 24×12 (smaller, rotated)
4. torus 48×24 ⊕ torus 50×40 (2,000 faces, non-convex)
5. torus 100×100 (10,000 faces, non-convex) ⊕ UV sphere 24×21 (504 faces, convex)

Columns: median wall time of pipcore.interpolate(A, B, method="general") over --repeat runs (after one warm-up;
Polyhedron construction excluded and shown apart), its output face count; one run of
pipcore._testing.interpolate_brute_force (the test oracle; in a child process, stopped after --timeout seconds); one run
of `openscad -o out.stl` on a .scad file with minkowski() { scale(0.5) polyhedron(A); scale(0.5) polyhedron(B); }
(C(0.5); the wall time of the whole process, stopped after --timeout seconds), the number of facets OpenSCAD
reports for the result, and the ratio OpenSCAD / ours. The facet count is not the true face count of ∂C(0.5):
OpenSCAD's exact arithmetic finds the float32 quads of a Blender torus not quite planar ("PolySet has nonplanar
faces") and triangulates them, and the triangles of one near-planar quad never merge again, so most of its facets
are triangles (3,012 STL triangles for 2,437 facets on case 1). OpenSCAD computes one sum at one t; our PIP is valid for every t.

Run:  /usr/bin/python3 cpp/bench/bench_general.py [--repeat 5] [--timeout 180] [--skip-openscad]
pipcore is found like the tests find it: $PIPCORE_PATH, else <repo>/build/cpp. Needs the Debian package openscad.
"""
import argparse
import multiprocessing as mp
import os
import pathlib
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, os.environ.get("PIPCORE_PATH", str(REPO / "build" / "cpp")))
sys.path.insert(0, str(REPO / "tests" / "python"))  # the shape library shared with the tests

import pipcore  # noqa: E402
import nonconvex as N  # noqa: E402
import shapes as S  # noqa: E402
from scad import scad_polyhedron  # noqa: E402,F401  (bench_boundary reads it as G.scad_polyhedron too)


def moved(vertices, rotation=None, translation=(0.0, 0.0, 0.0)):
    v = np.asarray(vertices, dtype=np.float64)
    if rotation is not None:
        v = v @ np.asarray(rotation).T
    return S.to_float32(v + np.asarray(translation))


def torus(major_segments, minor_segments, major=1.0, minor=0.35, rotation=None, translation=(0.0, 0.0, 0.0)):
    shape = N.round_torus(major_segments, minor_segments, major, minor)
    return moved(shape.vertices, rotation, translation), [list(f) for f in shape.faces]


def cases():
    """(name, (vertices A, faces A), (vertices B, faces B))."""
    z03 = S.rotation_about((0.0, 0.0, 1.0), 0.3)
    generic = S.rotation_about((0.3, -0.5, 0.8), 0.7)
    big = torus(24, 12)
    cube_v, cube_f = S.cube(0.6)
    ico_v, ico_f = S.icosphere(2, radius=0.3)
    uv_v, uv_f = S.uv_sphere(24, 21, radius=0.3)
    return [
        ("torus 24×12 ⊕ cube", big, (moved(cube_v, z03, (0.2, -0.1, 0.15)), cube_f)),
        ("torus 24×12 ⊕ icosphere(2)", big, (moved(ico_v, generic, (0.2, -0.1, 0.15)), ico_f)),
        ("torus 24×12 ⊕ torus 24×12", big, torus(24, 12, 0.5, 0.15, generic, (0.2, -0.1, 0.15))),
        ("torus 48×24 ⊕ torus 50×40", torus(48, 24),
         torus(50, 40, 0.5, 0.2, generic, (0.2, -0.1, 0.15))),
        ("torus 100×100 ⊕ UV sphere 24×21", torus(100, 100), (moved(uv_v, generic, (0.2, -0.1, 0.15)), uv_f)),
    ]


def machine():
    cpu = "unknown CPU"
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    return cpu, os.cpu_count()


def openscad_version():
    if shutil.which("openscad") is None:
        return None
    run = subprocess.run(["openscad", "--version"], capture_output=True, text=True)
    return (run.stdout + run.stderr).strip()


def openscad_time(a, b, timeout):
    """(seconds, facets reported) or (reason, None)."""
    with tempfile.TemporaryDirectory() as tmp:
        scad = pathlib.Path(tmp) / "sum.scad"
        scad.write_text(f"minkowski() {{\nscale(0.5) {scad_polyhedron(*a)}\nscale(0.5) {scad_polyhedron(*b)}\n}}\n")
        start = time.perf_counter()
        process = subprocess.Popen(["openscad", "-o", str(pathlib.Path(tmp) / "x.stl"), str(scad)],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        try:
            _, err = process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.communicate()
            return f"timeout (>{timeout:.0f} s)", None
        seconds = time.perf_counter() - start
        if process.returncode != 0:
            return f"failed ({process.returncode})", None
        facets = re.search(r"Facets:\s+(\d+)", err)
        return seconds, int(facets.group(1)) if facets else None


def _brute_child(a, b, queue):
    pa, pb = pipcore.Polyhedron(*a), pipcore.Polyhedron(*b)
    start = time.perf_counter()
    pip = pipcore._testing.interpolate_brute_force(pa, pb)
    queue.put((time.perf_counter() - start, pip.num_faces))


def brute_time(a, b, timeout):
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_brute_child, args=(a, b, queue))
    proc.start()
    proc.join(timeout)
    if proc.is_alive():
        proc.terminate()
        proc.join()
        return f"timeout (>{timeout:.0f} s)", None
    return queue.get() if not queue.empty() else ("failed", None)


def fmt(seconds):
    if isinstance(seconds, str):
        return seconds
    return f"{seconds * 1e3:.1f} ms" if seconds < 1 else f"{seconds:.1f} s"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--timeout", type=float, default=180.0)
    parser.add_argument("--skip-openscad", action="store_true")
    args = parser.parse_args()
    cpu, cores = machine()
    version = None if args.skip_openscad else openscad_version()
    print(f"Machine: {cpu}, {cores} logical cores (shared); Linux {platform.release()}; "
          f"Python {platform.python_version()}, numpy {np.__version__}; pipcore {pipcore.__file__}; "
          f"{version or 'OpenSCAD not run'}\n")
    print("| case | faces A | faces B | Polyhedron build | general PIP (median) | output faces | brute force "
          "| brute / ours | OpenSCAD minkowski() | OpenSCAD facets | OpenSCAD / ours |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, a, b in cases():
        start = time.perf_counter()
        pa, pb = pipcore.Polyhedron(*a), pipcore.Polyhedron(*b)
        build = time.perf_counter() - start
        pip = pipcore.interpolate(pa, pb, method="general")
        times = []
        for _ in range(args.repeat):
            start = time.perf_counter()
            pip = pipcore.interpolate(pa, pb, method="general")
            times.append(time.perf_counter() - start)
        ours = statistics.median(times)
        brute, brute_faces = brute_time(a, b, args.timeout)
        brute_ratio = f"{brute / ours:.0f}×" if isinstance(brute, float) else "–"
        if brute_faces is not None and brute_faces != pip.num_faces:
            brute = f"{fmt(brute)} ({brute_faces} faces)"
        if version:
            scad, facets = openscad_time(a, b, args.timeout)
        else:
            scad, facets = "not run", None
        ratio = f"{scad / ours:,.0f}×" if isinstance(scad, float) else (
            f"> {args.timeout / ours:,.0f}×" if scad.startswith("timeout") else "–")
        print(f"| {name} | {len(a[1])} | {len(b[1])} | {fmt(build)} | {fmt(ours)} | {pip.num_faces} | "
              f"{fmt(brute)} | {brute_ratio} | {fmt(scad)} | {facets if facets is not None else '–'} | {ratio} |",
              flush=True)


if __name__ == "__main__":
    main()
