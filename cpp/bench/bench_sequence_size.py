#!/usr/bin/python3
"""Benchmark (#13): the general k-shape superset against a PIP Sequence's, on the issue's case.

Shapes: k 48-face tori (nonconvex.round_torus(8, 6)) side by side, 2.5 apart (tests/python/
test_estimate_general.py's "tori side by side"). For k = 2..5 it prints, in one run:

- combine: pipcore.combine(shapes, "general"), the structure for any positive weights (a Bézier PIP's); faces,
  seconds (k = 5 only with --full: 66,028 faces in about 2 s since covered tuples are left out, #13; 2 million
  faces, a minute and 0.8 GB before);
- sequence: pipcore.sequence(shapes, "general"), the structure for neighbour weights (a PIP Sequence's hat
  weights); faces, seconds;
- pairs: the sum of pipcore.interpolate(Pᵢ, Pᵢ₊₁, "general")'s faces, the bound the sequence keeps under.
Asserts nothing.

Run:  PIPCORE_PATH=build/cpp /usr/bin/python3 cpp/bench/bench_sequence_size.py [--full]
"""
import argparse
import os
import pathlib
import platform
import sys
import time

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, os.environ.get("PIPCORE_PATH", str(REPO / "build" / "cpp")))
sys.path.insert(0, str(REPO / "tests" / "python"))

import pipcore  # noqa: E402
import nonconvex as N  # noqa: E402
import shapes as S  # noqa: E402


def tori(k):
    return [pipcore.Polyhedron(*S.transformed(N.round_torus(8, 6).mesh, None, (2.5 * j, 0, 0))) for j in range(k)]


def timed(build):
    start = time.perf_counter()
    out = build()
    return out, time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="also build combine for k = 5 (a few seconds)")
    args = parser.parse_args()
    print(f"pipcore {pipcore.__version__}, {platform.machine()}, {os.cpu_count()} cores\n")
    print("| k tori (48 faces) | combine faces | combine s | sequence faces | sequence s | pairs' sum |")
    print("|---:|---:|---:|---:|---:|---:|")
    for k in range(2, 6):
        shapes = tori(k)
        pairs = sum(pipcore.interpolate(a, b, method="general").num_faces for a, b in zip(shapes, shapes[1:]))
        seq, seq_s = timed(lambda: pipcore.sequence(shapes, method="general"))
        if k < 5 or args.full:
            full, full_s = timed(lambda: pipcore.combine(shapes, method="general"))
            full_cells = f"{full.num_faces:,} | {full_s:.3f}"
        else:
            full_cells = "(--full) | –"
        print(f"| {k} | {full_cells} | {seq.num_faces:,} | {seq_s:.4f} | {pairs:,} |")


if __name__ == "__main__":
    main()
