#!/usr/bin/python3
"""Benchmark (#11): float32 meshes that are convex only up to rounding, without and with the exact-hull rule.

For each mesh (cylinders of 1k/24k/100k segments with n-gon caps, a 600×300 UV sphere turned by float32 angles,
all rounded to float32 as Blender stores them) it prints, with hull_within_rounding off ("before", the
same code as main without the rule) and on ("after"): the time of Polyhedron.from_arrays, is_convex, its faces, the
vertices dropped and the deviation, and the faces, method and time of interpolate with a cube (method auto). This
prints figures; it asserts nothing. The hull is built on the Gauss map's grid (docs/design.md, Numbers), so
"after" takes the convex method.

Run:  /usr/bin/python3 cpp/bench/bench_hull.py [--sizes 1000 24000 100000] [--no-sphere] [--no-interpolate]
pipcore is found like the tests find it: $PIPCORE_PATH, else <repo>/build/cpp.
Note: at 24k segments and above almost all of from_arrays' time is the self-intersection check's ear clipping of
the non-convex float32 caps (O(n²); perf: the hull is 0.3 % of it at 24k), before and after alike.
"""
import argparse
import os
import pathlib
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, os.environ.get("PIPCORE_PATH", str(REPO / "build" / "cpp")))
sys.path.insert(0, str(REPO / "tests" / "python"))

import pipcore  # noqa: E402
import shapes as S  # noqa: E402


def cylinder(n):
    a = 2 * np.pi * np.arange(n) / n
    ring = np.stack([np.cos(a), np.sin(a)], 1).astype(np.float32).astype(np.float64)
    v = np.vstack([np.c_[ring, -np.ones(n)], np.c_[ring, np.ones(n)]])
    faces = [[i, (i + 1) % n, n + (i + 1) % n, n + i] for i in range(n)] + [list(range(n))[::-1],
                                                                             list(range(n, 2 * n))]
    return v, faces


def uv_sphere():
    from scipy.spatial.transform import Rotation
    v, faces = S.uv_sphere(600, 300)
    return S.to_float32(Rotation.from_euler("xyz", [0.3, 0.7, 1.1]).apply(v)), faces


def loops(faces):
    return np.array([len(f) for f in faces], np.int32), np.concatenate([np.asarray(f, np.int32) for f in faces])


def run(name, v, faces, cube, interpolate):
    sizes, idx = loops(faces)
    for hull in (False, True):
        t = time.perf_counter()
        p = pipcore.Polyhedron.from_arrays(v, sizes, idx, hull_within_rounding=hull)
        build = time.perf_counter() - t
        line = (f"{name:>16} {'after' if hull else 'before':>6}  from_arrays {build:7.3f} s  convex {p.is_convex!s:5}"
                f"  {p.num_faces:7d} faces  dropped {p.hull_dropped:6d}  deviation {p.hull_deviation:.2e}")
        if interpolate:
            t = time.perf_counter()
            pip = pipcore.interpolate(p, cube)
            line += f"  interpolate {time.perf_counter() - t:7.3f} s  {pip.num_faces:8d} faces ({pip.method})"
        print(line, flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[1000, 24000, 100000])
    ap.add_argument("--no-sphere", action="store_true")
    ap.add_argument("--no-interpolate", action="store_true")
    args = ap.parse_args()
    cube = pipcore.Polyhedron(*S.cube())
    if not args.no_sphere:
        run("UV 600x300", *uv_sphere(), cube, not args.no_interpolate)
    for n in args.sizes:
        run(f"cylinder {n}", *cylinder(n), cube, not args.no_interpolate)


if __name__ == "__main__":
    main()
