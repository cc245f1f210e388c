#!/usr/bin/python3
"""Benchmark: how many faces of the general PIP's superset are inside C(t) for every t in [0, 1] (#12)?

Prints a Markdown table; asserts nothing. Such faces could be dropped from the animated mesh, which would stay a
superset of ∂C(t) at every frame. For each case of superset_size.py (the same meshes and the same oracle: C(t) as
the union of the convex hulls of the piece sums (1-t)·Aᵢ ⊕ t·Bⱼ, tests/python/nonconvex.py), every output face is
sampled at each t of TS and classified as superset_size.py does at t = ½ (a face is inside when every sample is
deeper than tol = 1e-6·diag inside C(t); faces found inside are sampled again REFINE times as densely). Columns:

- inside at ½: the share superset_size.py reports;
- inside at every t: faces inside at every sampled t, the candidates to drop. Sampling t can miss a short
  interval where a face reaches ∂C, so this is an upper bound on the faces interior for all t (and sampling
  points errs the same way, see superset_size.py); faces of zero area at t = 0 or 1 are not sampled there;
- inside at some t: faces inside at one sampled t at least (every other face is on ∂C at every sampled t).

Run:  PIPCORE_PATH=build/cpp /usr/bin/python3 cpp/bench/superset_interior.py [--cases 1,2,3] [--steps 10]
"""
import argparse
import time

import numpy as np

import superset_size as Z

pipcore, N = Z.pipcore, Z.N


def inside_faces(sa, sb, pip, t, rng):
    """(F,) bool: the faces of pip every sample of which is deeper than tol inside C(t)."""
    orc = N.SumOracle(sa.pieces, sb.pieces, t)
    tol = Z.TOL * orc.diag
    pruned = Z.PrunedDepth(orc, tol, Z.DEEP * orc.diag)
    faces = N.FaceSet(pip.positions(t), Z.polygons(pip), pip.face_normals)
    pts, ids, _ = Z.face_samples(faces, rng)
    depth = pruned.depth(pts)
    count = len(faces)
    first = np.flatnonzero(np.bincount(ids[depth < -tol], minlength=count) == np.bincount(ids, minlength=count))
    more, more_ids, _ = Z.face_samples(faces, rng, first, Z.REFINE, centroid=False)
    ids, depth = np.concatenate([ids, more_ids]), np.concatenate([depth, pruned.depth(more)])
    return np.bincount(ids[depth < -tol], minlength=count) == np.bincount(ids, minlength=count)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cases", default="1,2,3")
    parser.add_argument("--steps", type=int, default=10, help="t = 1/(2·steps), 3/(2·steps), ... (interior t)")
    args = parser.parse_args()
    ts = (np.arange(args.steps) + 0.5) / args.steps
    ts = np.unique(np.append(ts, 0.5))
    chosen = [int(c) for c in args.cases.split(",")]
    print(f"t sampled: {', '.join(f'{t:g}' for t in ts)}; tol = {Z.TOL:g}·diag\n")
    print("| case | faces | inside at ½ | inside at every t | inside at some t | time |")
    print("|---|---:|---:|---:|---:|---:|")
    for number, (name, sa, sb) in enumerate(Z.cases(), start=1):
        if number not in chosen:
            continue
        start = time.perf_counter()
        pip = pipcore.interpolate(pipcore.Polyhedron(*sa.mesh), pipcore.Polyhedron(*sb.mesh), method="general")
        rng = np.random.default_rng(1)
        inside = np.array([inside_faces(sa, sb, pip, t, rng) for t in ts])
        every, some, half = inside.all(axis=0), inside.any(axis=0), inside[list(ts).index(0.5)]
        f = pip.num_faces
        share = lambda n: f"{int(n):,} ({100.0 * n / f:.1f} %)"  # noqa: E731
        print(f"| {name} | {f:,} | {share(half.sum())} | {share(every.sum())} | {share(some.sum())} | "
              f"{time.perf_counter() - start:.1f} s |", flush=True)


if __name__ == "__main__":
    main()
