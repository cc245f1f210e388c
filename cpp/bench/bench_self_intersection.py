#!/usr/bin/python3
"""What the self-intersection check costs inside Polyhedron.from_arrays (issue #11), on the benchmark shapes.

    /usr/bin/python3 cpp/bench/bench_self_intersection.py [--repeat 5]

For each shape: the median time of from_arrays (which runs the check) and of pipcore.self_intersections (the
check on the same faces, plus the welding and bent-face splitting it shares with from_arrays, so an upper
bound on the check alone). "ratio" is self_intersections / (from_arrays - self_intersections): the check
against the rest of construction. Process CPU time, so that other load on the machine counts less.
"""
import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, os.environ.get("PIPCORE_PATH", str(REPO / "build" / "cpp")))
sys.path.insert(0, str(REPO / "tests" / "python"))

import nonconvex as N  # noqa: E402
import pipcore  # noqa: E402
import shapes as S  # noqa: E402


def shapes():
    rot = S.random_rotation(np.random.default_rng(7))
    return {
        "uv_sphere 100k quads": S.uv_sphere(400, 251),
        "uv_sphere 100k f32 rotated": S.transformed(S.uv_sphere(400, 251), rot, float32=True),
        "uv_sphere 100k triangles": S.triangulate(S.uv_sphere(400, 126)),
        "icosphere 82k f32": S.icosphere(6, float32=True),
        "cylinder 24000": S.cylinder(24000),
        "round torus 28.8k f32": N.round_torus(240, 120, rotation=rot, float32=True).mesh,
        "uv_sphere 10k": S.uv_sphere(125, 81),
        "l_prism": S.l_prism(),
    }


def median_cpu(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return float(np.median(times))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"{'shape':28} {'faces':>7} {'from_arrays':>12} {'self_inter.':>12} {'ratio':>6}")
    for name, (v, f) in shapes().items():
        v = np.asarray(v, dtype=np.float64)
        sizes = np.array([len(x) for x in f], np.int32)
        indices = np.array([i for x in f for i in x], np.int32)
        build = median_cpu(lambda: pipcore.Polyhedron.from_arrays(v, sizes, indices), args.repeat)
        check = median_cpu(lambda: pipcore.self_intersections(v, sizes, indices), args.repeat)
        ratio = check / (build - check) if build > check else float("inf")
        print(f"{name:28} {len(sizes):7d} {build:11.4f}s {check:11.4f}s {ratio:6.2f}")


if __name__ == "__main__":
    main()
