#!/usr/bin/python3
"""Benchmark (#13): how much of a Bézier PIP's general superset ever carries boundary, for k = 2..4 shapes?

Prints Markdown tables; asserts nothing. pipcore.bezier(shapes, method="general") makes the structure for any
positive weights: every tuple of locally supporting features, one per shape, at each normal, so it grows as a
product (478, 7,339, 123,173 faces for 2-4 of the issue's 48-face tori). An animated mesh must keep every face
that lies on ∂C(t) at some t, so no sound pruning can go below the union over t of the faces on ∂C(t). This
script measures that union against the independent oracle of tests/python/nonconvex.py (C(w) = ∪ hull(Σ wₖ·piece)
over one convex piece of every shape; Qhull, no pipcore), sampling t densely. Per k it prints:

- superset faces F (pipcore.bezier's faces; every face is a sum of convex features, so a convex polygon: the
  script checks that at t = ½ and samples faces as convex combinations of their corners);
- on ∂C at ½: faces with a sample within tol of ∂C(½) (a lower bound: sampling can miss a small part on ∂C);
- of them in a supporting plane: those with such a sample x where n·x is within tol of h_C(n) = Σ wᵢ·h_Pᵢ(n),
  C's own support value in the face's normal direction n (so x is on ∂C because it is in C);
- boundary planes at ½: those faces clustered by plane (superset_size.py's boundary_planes): a lower bound on
  the true boundary's face count at ½ (coplanar true faces count once); the faces on ∂C at ½ bound it from
  above as a rule (superset_size.py's docstring, "boundary planes");
- on ∂C at some t: the union over the sampled t (TS, --steps values strictly inside (0, 1), ½ among them) of the
  faces on ∂C(t); what any sound pruning must keep (a lower bound, as sampling t can miss a short interval);
- whole face in a supporting plane at every t: faces whose every corner is within tol of C(t)'s supporting plane
  n·x = h_C(n) at every sampled t (flat_at_every_t). Being convex and inside C(t), such a face lies in ∂C(t) at
  all those t; this needs no piece hulls and no face samples, so it is the one column for k = 5 (--flat-ks 5);
- never on ∂C: F minus "on ∂C at some t", the most any pruning could drop (an upper bound);
- of them a pair inside at every t: those whose samples' pair projections wᵢ·pᵢ + wⱼ·pⱼ lie deeper than tol
  inside wᵢ·Pᵢ ⊕ wⱼ·Pⱼ at every sampled t, for some pair i < j (pair_interior): the most a sound test on pairs
  of features (drop a tuple when one of its pairs is interior for every ratio) could drop (an upper bound);
- outside C: faces with a sample more than tol outside C(t) at some t (a bug if any: the superset lies in C).

Sampling: each face gets its corners' mean and SAMPLES random convex combinations of its corners (Dirichlet(½)
weights, so they reach towards edges and corners), the same weights at every t, so a sample moves with its face.
Depth as in superset_size.py (its PrunedDepth: min over piece hulls of the max over facets, hull by hull, exact in
[-DEEP·diag, tol]), tol = 1e-6·diag of C(t)'s bounding box (superset_size.py's "Tolerance").

The oracle's hulls are built incrementally (hull of the hull vertices of the partial sum plus the next weighted
piece: the same sets, as hull(X ⊕ Y) = hull(hull(X) ⊕ hull(Y))); --check compares them with
nonconvex.CombinationOracle's volumes, and runs a convex case (three turned cubes: every face on ∂C at every t)
and a pushed-out check (samples pushed 10·tol out along the face normal must be outside).

Cases: "tori": k copies of nonconvex.round_torus(8, 6) (48 faces) side by side, 2.5 apart (bench_sequence_size.py,
the issue's case); "turned tori": the same, each copy turned by its own generic rotation (fewer parallel faces).

Run:  PIPCORE_PATH=build/cpp /usr/bin/python3 cpp/bench/bench_bezier_superset.py [--check] [--ks 2,3,4,5]
      [--flat-ks 5] [--cases tori,turned] [--steps 33] [--samples 8]
(about 25 minutes with the defaults on a shared 2-core machine; k = 4 side by side takes half of it.)
"""
import argparse
import math
import platform
import time

import numpy as np
import scipy
from scipy.spatial import ConvexHull

import superset_size as Z  # noqa: E402  (sets up sys.path for pipcore, nonconvex and shapes)

pipcore, N, S = Z.pipcore, Z.N, Z.S


# ---------------------------------------------------------------------------------------------- cases

def torus_row(k, turned):
    """k 48-face tori 2.5 apart along x; each turned by its own generic rotation when ``turned``."""
    out = []
    for j in range(k):
        rot = S.random_rotation(np.random.default_rng(100 + j)) if turned else None
        out.append(N.round_torus(8, 6).transformed(rot, (2.5 * j, 0.0, 0.0), name=f"torus{j}"))
    return out


def cubes(k):
    """k cubes, each turned by its own generic rotation (convex: the general superset is the exact boundary)."""
    return [N.convex_shape("cube", S.cube(1.0 - 0.1 * j)).transformed(
        S.random_rotation(np.random.default_rng(200 + j)), (1.5 * j, 0.0, 0.0)) for j in range(k)]


def bernstein(k, t):
    n = k - 1
    return [math.comb(n, i) * t ** i * (1.0 - t) ** (n - i) for i in range(k)]


# ---------------------------------------------------------------------------------------------- oracle

class Hulls:
    """The piece hulls of Σ wₖ·Pₖ (nonconvex.CombinationOracle's sets), built incrementally; ``hulls`` as
    superset_size.PrunedDepth reads them (scipy ConvexHull objects)."""

    def __init__(self, piece_lists, weights):
        level = [np.zeros((1, 3))]
        for w, pieces in zip(weights, piece_lists):
            nxt = []
            last = pieces is piece_lists[-1]
            for base in level:
                for piece in pieces:
                    pts = (base[:, None, :] + w * np.asarray(piece)[None, :, :]).reshape(-1, 3)
                    h = ConvexHull(pts)
                    nxt.append(h if last else pts[h.vertices])
            level = nxt
        self.hulls = level
        allp = np.vstack([h.points[h.vertices] for h in self.hulls])
        self.diag = float(np.linalg.norm(allp.max(axis=0) - allp.min(axis=0)))


# ---------------------------------------------------------------------------------------------- faces

class Samples:
    """Fixed convex combinations of every face's corners: the mean and ``count`` Dirichlet(½) draws per face."""

    def __init__(self, comb, count, rng):
        sizes = np.asarray(comb.face_sizes)
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        idx = np.asarray(comb.face_indices)
        self.F = len(sizes)
        self.groups = []   # (face ids, corner ids (f, s), weights (f, count + 1, s)) per face size s
        for s in np.unique(sizes):
            faces = np.flatnonzero(sizes == s)
            corners = idx[starts[faces][:, None] + np.arange(s)[None, :]]
            alpha = rng.dirichlet(np.full(s, 0.5), size=(len(faces), count))
            alpha = np.concatenate([np.full((len(faces), 1, s), 1.0 / s), alpha], axis=1)
            self.groups.append((faces, corners, alpha))
        self.per_face = count + 1
        self.normals = np.asarray(comb.face_normals)

    def at(self, positions):
        """(points (P, 3), face id (P,)) at the vertex positions of one t."""
        pts, ids = [], []
        for faces, corners, alpha in self.groups:
            pts.append(np.einsum("fms,fsd->fmd", alpha, positions[corners]).reshape(-1, 3))
            ids.append(np.repeat(faces, self.per_face))
        return np.concatenate(pts), np.concatenate(ids)

    def convex_faces(self, positions):
        """How many faces are convex polygons at these positions (every turn about the normal >= -1e-12·size²)."""
        bad = 0
        for faces, corners, _ in self.groups:
            p = positions[corners]
            e = np.roll(p, -1, axis=1) - p
            turn = np.einsum("fsd,fd->fs", np.cross(e, np.roll(e, -1, axis=1)), self.normals[faces])
            scale = (np.linalg.norm(e, axis=2) ** 2).max(axis=1, keepdims=True)
            bad += int((turn < -1e-9 * scale).any(axis=1).sum())
        return self.F - bad


def support_values(normals, piece_lists):
    """(F, k): h_Pᵢ(n_f) = max over shape i's piece points of n_f · p, for every face normal (constant in t)."""
    out = np.empty((len(normals), len(piece_lists)))
    for i, pieces in enumerate(piece_lists):
        points = np.unique(np.vstack(pieces), axis=0).T
        for s in range(0, len(normals), 100_000):   # (faces, points) in slices: 2 million faces for k = 5
            out[s:s + 100_000, i] = (normals[s:s + 100_000] @ points).max(axis=1)
    return out


def diag_of(piece_lists, w):
    """The bounding-box diagonal of Σ wᵢ·Pᵢ: the box of a sum is the sum of the boxes (Hulls.diag, for free)."""
    size = sum(wi * (np.vstack(p).max(axis=0) - np.vstack(p).min(axis=0)) for wi, p in zip(w, piece_lists))
    return float(np.linalg.norm(size))


def flat_at_every_t(comb, support, piece_lists, ts):
    """(F,) bool: faces whose every corner is within tol of C(t)'s supporting plane at the face's normal,
    n·x >= Σ wᵢ·h_Pᵢ(n) - tol, at every t of ts. Such a face (convex, and inside C(t) as every superset face is)
    lies in ∂C(t) for all those t: no sound pruning may drop it. Needs no piece hulls, so it runs for k = 5."""
    sizes = np.asarray(comb.face_sizes)
    owner = np.repeat(np.arange(len(sizes)), sizes)
    idx = np.asarray(comb.face_indices)
    normals = np.asarray(comb.face_normals)
    flat = np.ones(len(sizes), dtype=bool)
    for t in ts:
        w = bernstein(comb.k, t)
        tol = Z.TOL * diag_of(piece_lists, w)
        positions = np.asarray(comb.positions(t))
        gap = np.einsum("pd,pd->p", positions[idx], normals[owner]) - (support @ np.asarray(w))[owner]
        flat &= np.bincount(owner[gap < -tol], minlength=len(sizes)) == 0
    return flat


def classify(samples, comb, piece_lists, t, pushed=0.0, support=None, check=5000, rng=None):
    """(on ∂C(t) per face, outside per face, tol, face offsets at t, faces in a supporting plane): the faces with
    a sample within tol of ∂C(t), with one more than tol outside. ``pushed``: move samples that many tol along
    the face normal.

    Shortcut (with ``support``, support_values' table): a sample x of a face with normal n and n·x within tol of
    h_C(n) = Σ wᵢ·h_Pᵢ(n) (support functions add) lies in C's supporting plane, so it is on ∂C if it is in C at
    all; one more than tol beyond it is outside. Only the other samples go to the hull-by-hull depth, plus
    ``check`` random shortcut samples, whose depth must then say "on ∂C" too (counted as outside if not)."""
    w = bernstein(comb.k, t)
    hulls = Hulls(piece_lists, w)
    tol = Z.TOL * hulls.diag
    depth_of = Z.PrunedDepth(hulls, tol, Z.DEEP * hulls.diag)
    positions = np.asarray(comb.positions(t))
    pts, ids = samples.at(positions)
    pts = pts + pushed * tol * samples.normals[ids]
    depth = np.full(len(pts), np.nan)
    flat = np.zeros(len(pts), dtype=bool)
    if support is not None:
        gap = np.einsum("pd,pd->p", pts, samples.normals[ids]) - (support @ np.asarray(w))[ids]
        flat = gap >= -tol
        depth[flat] = np.where(gap[flat] > tol, gap[flat], 0.0)
        shown = np.flatnonzero(flat)
        if rng is not None and len(shown):
            shown = rng.choice(shown, size=min(check, len(shown)), replace=False)
            d = depth_of.depth(pts[shown])
            depth[shown[np.abs(d) > tol]] = d[np.abs(d) > tol]   # disagreement: reported (as outside or inside)
    rest = ~flat
    depth[rest] = depth_of.depth(pts[rest])
    on = np.bincount(ids[np.abs(depth) <= tol], minlength=samples.F) > 0
    out = np.bincount(ids[depth > tol], minlength=samples.F) > 0
    in_plane = np.bincount(ids[flat & (np.abs(depth) <= tol)], minlength=samples.F) > 0
    centre = np.zeros((samples.F, 3))
    for faces, corners, _ in samples.groups:
        centre[faces] = positions[corners].mean(axis=1)
    offsets = np.einsum("fd,fd->f", centre, samples.normals)
    return on, out, tol, offsets, in_plane


def pair_interior(samples, comb, piece_lists, t, faces):
    """(len(faces), pairs) bool: whether every sample's pair projection wᵢ·pᵢ + wⱼ·pⱼ (pᵢ the sample's point
    on shape i's feature: the same convex combination of the corners' shape-i vertices) is deeper than tol
    inside wᵢ·Pᵢ ⊕ wⱼ·Pⱼ at t, for every pair i < j. A partial sum in the interior puts the whole sum there, so a
    sound pair test could drop a face only where this holds at every t."""
    w = bernstein(comb.k, t)
    parts = [samples.at(np.asarray(comb.controls[i]))[0] for i in range(comb.k)]
    ids = samples.at(np.asarray(comb.controls[0]))[1]
    chosen = np.zeros(samples.F, dtype=bool)
    chosen[faces] = True
    rows = np.flatnonzero(chosen[ids])
    where = np.full(samples.F, -1)
    where[faces] = np.arange(len(faces))
    out = []
    for i in range(comb.k):
        for j in range(i + 1, comb.k):
            hulls = Hulls([piece_lists[i], piece_lists[j]], [w[i], w[j]])
            tol = Z.TOL * hulls.diag
            depth = Z.PrunedDepth(hulls, tol, Z.DEEP * hulls.diag).depth(w[i] * parts[i][rows] + w[j] * parts[j][rows])
            shallow = np.bincount(where[ids[rows]][depth >= -tol], minlength=len(faces))
            out.append(shallow == 0)
    return np.stack(out, axis=1) if out else np.zeros((len(faces), 0), dtype=bool)


def measure_flat(shapes, ts):
    """The faces of a Bézier PIP in a supporting plane at every t (flat_at_every_t) alone: for k = 5."""
    start = time.perf_counter()
    comb = pipcore.bezier([pipcore.Polyhedron(*s.mesh) for s in shapes], method="general")
    t_build = time.perf_counter() - start
    pieces = [s.pieces for s in shapes]
    start = time.perf_counter()
    flat = flat_at_every_t(comb, support_values(np.asarray(comb.face_normals), pieces), pieces, ts)
    return dict(F=comb.num_faces, flat=int(flat.sum()), build=t_build, classify=time.perf_counter() - start)


def measure(shapes, ts, count, rng):
    """One Bézier PIP: the table row's numbers."""
    start = time.perf_counter()
    comb = pipcore.bezier([pipcore.Polyhedron(*s.mesh) for s in shapes], method="general")
    t_build = time.perf_counter() - start
    samples = Samples(comb, count, rng)
    pieces = [s.pieces for s in shapes]
    F = samples.F
    support = support_values(samples.normals, pieces)
    some, outside = np.zeros(F, dtype=bool), np.zeros(F, dtype=bool)
    per_t = []
    start = time.perf_counter()
    for t in ts:
        on, out, tol, offsets, in_plane = classify(samples, comb, pieces, t, support=support, rng=rng)
        some |= on
        outside |= out
        per_t.append(int(on.sum()))
        if t == 0.5:
            half, planes = int(on.sum()), boundary_planes(samples.normals[on], offsets[on], tol)
            flat_half = int(in_plane.sum())
    flat = flat_at_every_t(comb, support, pieces, ts)
    never = np.flatnonzero(~some)
    by_pair = np.ones((len(never), comb.k * (comb.k - 1) // 2), dtype=bool)
    for t in ts:
        if len(never):
            by_pair &= pair_interior(samples, comb, pieces, t, never)
    return dict(F=F, flat=int(flat.sum()), pair=int(by_pair.any(axis=1).sum()),
                convex=samples.convex_faces(np.asarray(comb.positions(0.5))),
                half=half, planes=planes,
                flat_half=flat_half,
                some=int(some.sum()), outside=int(outside.sum()), per_t=per_t, build=t_build,
                classify=time.perf_counter() - start, samples=F * samples.per_face)


def boundary_planes(normals, offsets, tol):
    """superset_size.boundary_planes for many coplanar faces: rows of (normal / PLANE_ANGLE, offset / tol) are
    first merged within cells of side ¼ (points of one cell are within 1 in the max norm, so single linkage joins
    them anyway), then one point per cell is linked as there. The cells spare query_pairs the ~n² pairs of
    thousands of faces in one plane; a link between cells is then decided by their first points (within ¼ of
    every other point of the cell), so the count can differ from the exact single linkage only for clusters
    closer than 1 ± ½ in the max norm: none in practice, as planes of ∂C are far apart on this scale."""
    if len(normals) == 0:
        return 0
    x = np.hstack([normals / Z.PLANE_ANGLE, offsets[:, None] / tol])
    _, first = np.unique(np.floor(4.0 * x).astype(np.int64), axis=0, return_index=True)
    return Z.boundary_planes(normals[first], offsets[first], tol)


# ---------------------------------------------------------------------------------------------- self-check

def self_check(rng):
    report = Z.Report()

    print("Self-check:\n")
    row = torus_row(2, True)
    w = bernstein(2, 0.3)
    ours = sorted(h.volume for h in Hulls([s.pieces for s in row], w).hulls)
    ref = sorted(h.volume for h in N.CombinationOracle([s.pieces for s in row], w).hulls)
    err = max(abs(a - b) for a, b in zip(ours, ref))
    report("incremental hulls = CombinationOracle's (2 turned tori, t = 0.3)", len(ours) == len(ref) and err < 1e-12,
           f"{len(ours)} hulls, max |Δvolume| {err:.1e}")
    cs = cubes(3)
    comb = pipcore.bezier([pipcore.Polyhedron(*s.mesh) for s in cs], method="general")
    samples = Samples(comb, 8, rng)
    worst = comb.num_faces
    for t in (0.1, 0.5, 0.9):
        on, out, _, _, _ = classify(samples, comb, [s.pieces for s in cs], t)
        worst = min(worst, int(on.sum()))
    pushed, pushed_out, _, _, _ = classify(samples, comb, [s.pieces for s in cs], 0.9, pushed=10.0)
    report("3 turned cubes: every face on ∂C at t = 0.1, 0.5, 0.9", worst == comb.num_faces,
           f"at least {worst}/{comb.num_faces} faces on ∂C at each t")
    report("3 turned cubes: every face pushed 10·tol out is outside (t = 0.9)",
           bool(pushed_out.all()) and not pushed.any(),
           f"{int(pushed_out.sum())}/{comb.num_faces} faces outside, {int(pushed.sum())} still on ∂C")
    for turned in (False, True):
        row = torus_row(3, turned)
        comb = pipcore.bezier([pipcore.Polyhedron(*s.mesh) for s in row], method="general")
        samples = Samples(comb, 4, rng)
        pieces = [s.pieces for s in row]
        full, full_out, _, _, _ = classify(samples, comb, pieces, 0.3)
        quick, quick_out, _, _, flat = classify(samples, comb, pieces, 0.3, support=support_values(samples.normals,
                                                                                                 pieces), rng=rng)
        name = f"3 {'turned ' if turned else ''}tori, t = 0.3"
        report(f"{name}: the supporting-plane shortcut changes no face's class",
               bool((full == quick).all() and (full_out == quick_out).all()),
               f"{int(full.sum())} vs {int(quick.sum())} faces on ∂C, {int(flat.sum())} by the shortcut")
        # A face with a sample on ∂C cannot have a pair projection entirely inside (the partial-sum fact).
        on_faces = np.flatnonzero(full)
        bad = int(pair_interior(samples, comb, pieces, 0.3, on_faces).any(axis=1).sum())
        report(f"{name}: no face on ∂C has a pair of features inside its pair sum", bad == 0,
               f"{bad} of {len(on_faces)}")
    return report.done()


# ---------------------------------------------------------------------------------------------- main

def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="run the self-checks first")
    parser.add_argument("--ks", default="2,3,4,5", help="numbers of shapes (comma-separated)")
    parser.add_argument("--cases", default="tori,turned", help="tori (side by side) and/or turned")
    parser.add_argument("--steps", type=int, default=33, help="t = 1/(steps+1) .. steps/(steps+1); odd keeps ½")
    parser.add_argument("--samples", type=int, default=8, help="random samples per face, besides its centre")
    parser.add_argument("--flat-ks", default="5", help="of --ks, those measured by flat_at_every_t only (5)")
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    cpu, cores = Z.G.machine()
    print(f"Machine: {cpu}, {cores} logical cores (shared); Linux {platform.release()}; "
          f"Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}; "
          f"pipcore {pipcore.__file__}\n")
    rng = np.random.default_rng(args.seed)
    if args.check:
        self_check(rng)
    ts = [(j + 1) / (args.steps + 1) for j in range(args.steps)]
    if 0.5 not in ts:
        ts = sorted(ts + [0.5])
    print(f"{len(ts)} values of t from {ts[0]:.4f} to {ts[-1]:.4f} (½ among them); {args.samples} random samples "
          f"per face plus its centre; tol = {Z.TOL:g}·diag\n")
    print("| case | k | superset faces | convex at ½ | on ∂C at ½ | of them in a supporting plane | boundary planes "
          "at ½ | on ∂C at some t | whole face in a supporting plane at every t | never on ∂C "
          "| of them a pair inside at every t | outside C | min / max on ∂C over t | samples per t | build "
          "| classify |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    flat_ks = [int(x) for x in args.flat_ks.split(",") if x]
    for case in args.cases.split(","):
        name = 'turned tori' if case == 'turned' else 'tori'
        for k in (int(x) for x in args.ks.split(",")):
            if k in flat_ks:
                m = measure_flat(torus_row(k, case == "turned"), ts)
                print(f"| {name} | {k} | {m['F']:,} | – | – | – | – | – | {m['flat']:,} "
                      f"({100.0 * m['flat'] / m['F']:.1f} %) | – | – | – | – | – | {Z.fmt(m['build'])} | "
                      f"{Z.fmt(m['classify'])} |", flush=True)
                continue
            m = measure(torus_row(k, case == "turned"), ts, args.samples, rng)
            share = lambda n: f"{n:,} ({100.0 * n / m['F']:.1f} %)"  # noqa: E731
            print(f"| {name} | {k} | {m['F']:,} | {m['convex']:,} | "
                  f"{share(m['half'])} | {m['flat_half']:,} | {m['planes']:,} | {share(m['some'])} | "
                  f"{share(m['flat'])} | {share(m['F'] - m['some'])} | {m['pair']:,} | "
                  f"{m['outside']} | {min(m['per_t']):,} / {max(m['per_t']):,} | {m['samples']:,} | "
                  f"{Z.fmt(m['build'])} | {Z.fmt(m['classify'])} |", flush=True)


if __name__ == "__main__":
    main()
