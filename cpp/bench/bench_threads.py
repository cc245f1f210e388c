#!/usr/bin/python3
"""Benchmark: general_boundary in one thread against its default threads, in one process (#12).

Prints a Markdown table; asserts nothing. For each non-convex pair of bench_boundary.py (the 10,000-face pair
with --large), the exact solid at ½ is made --rounds times in each setting, the settings taking turns call by
call (PIPCORE_THREADS is read at each call), so that both see the same machine; it prints the best and the median
wall time of each and their ratio. The solids of both settings are compared array for array.

Run:  PIPCORE_PATH=build/cpp /usr/bin/python3 cpp/bench/bench_threads.py [--rounds 21] [--large]
"""
import argparse
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_boundary as B  # noqa: E402

pipcore = B.pipcore


def solid_arrays(bd):
    return [np.asarray(bd.vertices), np.asarray(bd.face_sizes), np.asarray(bd.face_indices)]


def timed(pa, pb, pip, threads):
    if threads is None:
        os.environ.pop("PIPCORE_THREADS", None)
    else:
        os.environ["PIPCORE_THREADS"] = str(threads)
    start = time.perf_counter()
    bd = pipcore.general_boundary(pa, pb, pip, 0.5)
    return time.perf_counter() - start, bd


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=21)
    parser.add_argument("--large", action="store_true", help="also the 10,000-face pair (3 rounds)")
    args = parser.parse_args()
    cpu, cores = B.G.machine()
    print(f"{cpu}, {cores} cores, load {os.getloadavg()[0]:.1f}; default threads: the usable cores up to 8\n")
    print("| pair | faces | 1 thread best (median) | default best (median) | 1 thread / default |")
    print("|---|---:|---:|---:|---:|")
    for index, (name, a, b, _) in enumerate(B.pairs()):
        pa, pb = pipcore.Polyhedron(*a), pipcore.Polyhedron(*b)
        pip = pipcore.interpolate(pa, pb)
        if pip.exact or (index == 3 and not args.large):
            continue
        rounds = 3 if index == 3 else args.rounds
        times = {1: [], None: []}
        first = {}
        for _ in range(rounds):
            for threads in (1, None):
                seconds, bd = timed(pa, pb, pip, threads)
                times[threads].append(seconds)
                first.setdefault(threads, solid_arrays(bd))
        same = all(np.array_equal(x, y) for x, y in zip(first[1], first[None]))
        one, many = times[1], times[None]
        print(f"| {name} | {bd.num_faces:,} | {B.fmt(min(one))} ({B.fmt(statistics.median(one))}) | "
              f"{B.fmt(min(many))} ({B.fmt(statistics.median(many))}) | "
              f"{min(one) / min(many):.2f}× ({statistics.median(one) / statistics.median(many):.2f}×)"
              f"{'' if same else ' — solids differ!'} |", flush=True)
    os.environ.pop("PIPCORE_THREADS", None)


if __name__ == "__main__":
    main()
