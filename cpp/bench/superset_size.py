#!/usr/bin/python3
"""Benchmark: how large is the general PIP's superset? Its output faces against the true boundary of C(0.5).

Prints a Markdown table; asserts nothing. pipcore.interpolate(A, B, method="general") returns a superset of the
boundary faces of C(t) = (1-t)·A ⊕ t·B: every face lies in C(t), the faces cover ∂C(t), the extra ones lie
inside (issue 3). For the five cases of bench_general.py (same meshes, checked bit for bit) this script samples
every output face at t = 0.5 and measures, against the independent oracle of tests/python/nonconvex.py
(SumOracle: C(0.5) as the union of the convex hulls of the piece sums 0.5·Aᵢ ⊕ 0.5·Bⱼ, from Qhull):

- output faces: F, pip.num_faces;
- on ∂C: faces with at least one sample on the true boundary (|depth| <= tol), and how many of them have every
  sample there ("entirely");
- inside: faces whose every sample is deeper than tol inside C(0.5): the superset's surplus. Sampling can miss
  a small part of a face on ∂C (a few faces have 1-10 % of their area there), so faces found inside are sampled
  again REFINE = 8 times as densely; in parentheses, how many of them that moved to "on ∂C". Sampling only
  ever errs one way, so "on ∂C" is a lower bound and "inside" an upper bound (and "entirely" an upper bound);
  the number in parentheses says how far off the first pass was, the refined counts are off by less (on case 3,
  32 times as densely instead of 8 moves ~5 more faces of 2,220; the boundary area does not move);
- outside: faces with a sample more than tol outside C(0.5). Guarantee (a) says there are none; any is a bug
  (the worst one is printed under the table);
- boundary area: the fraction of the total output face area on ∂C, area-weighted over the random samples
  (overlapping output faces count their area twice, so this is a fraction of the output, not of ∂C);
- boundary planes: the boundary faces clustered by plane (unit normals within 1e-6 rad, offsets within tol;
  single linkage). Every true face of ∂C(0.5) (maximal connected planar region) lies in one such plane, and each
  plane holds at least one, so planes <= true faces; an output face covers part of at most one true face unless
  it bridges two coplanar ones through the interior, so true faces <= boundary faces as a rule. The planes are a
  lower bound on the true face count, not the count: coplanar true faces (the flat annulus a cube's top face
  sweeps over a torus' top ring, say) are one plane, and a face that only grazes ∂C within tol along a crease
  could add a spurious plane. When planes = boundary faces (no two boundary faces share a plane) the bracket
  closes and the boundary faces are the true face count, up to sampling; when not (the cube case), the true
  count lies between. The exact count would need the boundary's arrangement, which the superset avoids computing;
- "step-out confirmed": boundary samples x whose point x + s·n (n the face's outward normal, s = 1e-4·diag) is
  more than s/2 outside C. A sample of an interior face that passes within tol of a crossing of two piece hulls'
  boundaries inside C fails this; so does a true boundary sample within ~s of a reflex crease. A count close to
  the boundary samples' says the depth test did not count interior slivers as boundary.

Sampling: on every face its area centroid (when inside the polygon) plus clip(32·area/mean area, 16, 512)
uniform random points (rejection sampling in the polygon's plane, at the plane's offset; fixed seed).
depth(x) = SumOracle.depth: min over piece hulls of max over their facets of n·x + d (<= 0 inside; inside, minus
the distance to the boundary of the deepest hull, so |depth| <= distance to ∂C; outside, a lower bound on the
distance to C). It is evaluated hull by hull (PrunedDepth): a hull is skipped at a point its k-DOP (102
supporting planes) puts more than tol outside, and a point is dropped once it is 1e-4·diag deep in some hull, so
the value is exact wherever the classification and the depth table look (between -1e-4·diag and tol). That
makes case 4's 2,400 hulls (~1.9 M facets) affordable; the pruned depth is compared with SumOracle.depth on a
random subset of the samples (the "oracle cross-check" after the tables: the three classes must agree).
Faces are not sub-sampled: every output face of every case is measured.

Tolerance: tol = 1e-6·diag (diag: the bounding-box diagonal of C(0.5), ~4 here). The pieces are rebuilt from
the same float32-rounded vertices as the meshes (not the float64 pieces of nonconvex.round_torus, which differ
by ~1e-7·size), so pipcore and the oracle see the same points. What remains: a Blender torus' quads rounded
to float32 are non-planar by up to ~1 float32 ulp (1.2e-7 at coordinate 1.35), so a quad's sum polygon is
triangulated one way by Qhull and sampled on its mean plane here: ~1e-7 absolute, ~3e-8·diag, plus Qhull's and
the PIP's float64 rounding (~1e-15). 1e-6·diag is 30× that noise, and 3 decades below the smallest feature of
these sums (a 100×100 torus' minor edge at t = 0.5 is 0.011, 2.7e-3·diag), so a face sitting measurably inside
C cannot hide under it. The depth-band table printed below the main one shows the gap: almost every boundary
sample sits at |depth| < 1e-8·diag (no sample is more than ~1e-8·diag outside), and the bands from 1e-7 to 1e-4
hold the samples near a crease, where a face leaves ∂C, in numbers proportional to the band's width. Checked on
cases 1 and 3 (one seed): tol = 1e-7·diag gives the same face classes, 1e-5·diag moves one face of case 1.

--check runs self-checks of the classification first: on a convex pair (cube ⊕ rotated cube, whose general PIP
is the exact boundary) every face must be on ∂C and the boundary area ~1.0; samples pushed 10·tol out along
the face normal must be outside, pushed 10·tol in must be inside; on torus 24×12 ⊕ cube some faces must be
inside; the pruned depth must agree with SumOracle.depth. Prints PASS/FAIL per check.

Run:  PIPCORE_PATH=build/cpp /usr/bin/python3 cpp/bench/superset_size.py [--check] [--cases 1,2,3,4,5]
pipcore is found like the tests find it: $PIPCORE_PATH, else <repo>/build/cpp. Needs numpy and scipy.
"""
import argparse
import math
import platform
import time

import numpy as np
import scipy
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

import bench_general as G  # noqa: E402  (sets up sys.path for pipcore, nonconvex and shapes)

pipcore, N, S = G.pipcore, G.N, G.S

T = 0.5
#: Boundary tolerance as a fraction of diag; see the docstring ("Tolerance").
TOL = 1e-6
#: Normals of one plane: within this angle (rad). The PIP's normal of a face ⊕ vertex is the input face's own
#: normal, so coplanar faces from one input face agree to rounding; 1e-6 also merges float32 jitter of ~1e-7.
PLANE_ANGLE = 1e-6
#: Step out along the face normal for the step-out confirmation (fraction of diag): 100·tol, out of the band.
STEP = 1e-4
MIN_SAMPLES, MEAN_SAMPLES, MAX_SAMPLES = 16, 32, 512
#: Faces found inside are sampled again, this many times as densely.
REFINE = 8
#: Points deeper than this (fraction of diag) inside a hull are not evaluated further (their depth is only known
#: to be below -DEEP); the depth table's last band.
DEEP = 1e-4
BANDS = (1e-8, 1e-7, 1e-6, 1e-5, DEEP)   # |depth| band edges (fractions of diag) for the depth table


# ---------------------------------------------------------------------------------------------- cases

def placed(shape, rotation=None, translation=(0.0, 0.0, 0.0)):
    """``shape`` moved like bench_general.moved() and rounded to float32, its pieces too (the same rows of the
    same arithmetic, so piece points are mesh vertices exactly)."""
    s = shape.transformed(rotation, translation)
    return N.Shape(s.name, S.to_float32(s.vertices), s.faces, [S.to_float32(p) for p in s.pieces], s.volume)


def cases():
    """bench_general.cases() with nonconvex.Shape objects (mesh + convex pieces): (name, Shape A, Shape B)."""
    z03 = S.rotation_about((0.0, 0.0, 1.0), 0.3)
    generic = S.rotation_about((0.3, -0.5, 0.8), 0.7)
    off = (0.2, -0.1, 0.15)
    big = placed(N.round_torus(24, 12))
    return [
        ("torus 24×12 ⊕ cube", big, placed(N.convex_shape("cube", S.cube(0.6)), z03, off)),
        ("torus 24×12 ⊕ icosphere(2)", big,
         placed(N.convex_shape("icosphere", S.icosphere(2, radius=0.3)), generic, off)),
        ("torus 24×12 ⊕ torus 24×12", big, placed(N.round_torus(24, 12, 0.5, 0.15), generic, off)),
        ("torus 48×24 ⊕ torus 50×40", placed(N.round_torus(48, 24)),
         placed(N.round_torus(50, 40, 0.5, 0.2), generic, off)),
        ("torus 100×100 ⊕ UV sphere 24×21", placed(N.round_torus(100, 100)),
         placed(N.convex_shape("uv sphere", S.uv_sphere(24, 21, radius=0.3)), generic, off)),
    ]


def check_same_meshes(ours, theirs):
    """Max |coordinate difference| between our meshes and bench_general.cases()' (and faces equal), and the
    largest distance from a piece point to the nearest mesh vertex: both 0 when the rebuild is faithful."""
    mesh_diff, piece_gap = 0.0, 0.0
    for (name, sa, sb), (name2, a, b) in zip(ours, theirs):
        assert name == name2
        for sh, (v, f) in ((sa, a), (sb, b)):
            if np.shape(sh.vertices) != np.shape(v) or [list(x) for x in sh.faces] != [list(x) for x in f]:
                return math.inf, math.inf
            mesh_diff = max(mesh_diff, float(np.abs(sh.vertices - v).max()))
            tree = cKDTree(sh.vertices)
            for p in sh.pieces:
                piece_gap = max(piece_gap, float(tree.query(p)[0].max()))
    return mesh_diff, piece_gap


# ---------------------------------------------------------------------------------------------- oracle

class PrunedDepth:
    """SumOracle's depth, evaluated hull by hull on the points that can be within ``tol`` of the hull.

    A hull is skipped for a point when a lower bound on its depth there exceeds tol: the bound is the hull's
    k-DOP, max over K fixed unit directions u of u·x - h(u) with h the hull's support value (supporting
    half-spaces, so the bound is <= the hull's depth), K = 6 axes + a 96-point Fibonacci sphere; before that,
    the hull's bounding box (the axis part) selects the points to look at. Each hull's facets are deduplicated
    (Qhull splits a facet into triangles with one plane each). A point is dropped from later hulls once it is
    deeper than ``deep`` inside some hull.

    Result: the exact SumOracle depth where that is >= -deep and <= tol; below -deep, some value below -deep; above
    tol, a value between tol and the exact depth (so still a lower bound on the distance to C(t))."""

    def __init__(self, orc, tol, deep):
        self.orc, self.tol, self.deep = orc, tol, deep
        k = np.arange(96) + 0.5
        z = 1.0 - 2.0 * k / 96
        phi = math.pi * (1.0 + math.sqrt(5.0)) * k
        r = np.sqrt(1.0 - z * z)
        self.dirs = np.vstack([np.eye(3), -np.eye(3), np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)])
        self.eqs, support = [], []
        for h in orc.hulls:
            eq = h.equations
            _, keep = np.unique(np.round(eq, 12), axis=0, return_index=True)
            self.eqs.append(eq[np.sort(keep)])
            support.append((h.points[h.vertices] @ self.dirs.T).max(axis=0))
        self.support = np.array(support)
        self.hi, self.lo = self.support[:, :3], -self.support[:, 3:6]
        self.num_facets = sum(len(e) for e in self.eqs)

    def depth(self, x, exact_below=None, budget=4_000_000):
        """(P,) depths; exact in [-deep, exact_below] (default tol)."""
        x = np.atleast_2d(np.asarray(x, dtype=np.float64))
        best = np.full(len(x), np.inf)
        order = np.argsort(x[:, 0], kind="stable")
        xs_sorted = x[order, 0]
        done = np.zeros(len(x), dtype=bool)
        tol = self.tol if exact_below is None else exact_below
        for h, eq in enumerate(self.eqs):
            a, b = np.searchsorted(xs_sorted, [self.lo[h, 0] - tol, self.hi[h, 0] + tol])
            idx = order[a:b]
            idx = idx[~done[idx]]
            p = x[idx]
            inbox = np.all((p >= self.lo[h] - tol) & (p <= self.hi[h] + tol), axis=1)
            idx, p = idx[inbox], p[inbox]
            if len(idx) == 0:
                continue
            lb = (p @ self.dirs.T - self.support[h]).max(axis=1)
            near = lb <= tol
            best[idx[~near]] = np.minimum(best[idx[~near]], lb[~near])   # skipped: a bound > tol
            idx, p = idx[near], p[near]
            chunk = max(64, budget // len(eq))
            for s in range(0, len(idx), chunk):
                rows = idx[s:s + chunk]
                d = (p[s:s + chunk] @ eq[:, :3].T + eq[:, 3]).max(axis=1)
                best[rows] = np.minimum(best[rows], d)
            done[idx] |= best[idx] < -self.deep
        return best


# ---------------------------------------------------------------------------------------------- faces

def face_samples(faces, rng, which=None, scale=1, centroid=True):
    """Points on the faces ``which`` (default all): (points, face id, is_random). The area centroid first when it
    is inside the polygon, then scale·clip(MEAN_SAMPLES·area/mean area, MIN, MAX) uniform points by rejection in
    the 2D bounds."""
    mean_area = float(faces.areas.mean())
    which = np.arange(len(faces)) if which is None else np.asarray(which)
    counts = scale * np.clip(np.ceil(MEAN_SAMPLES * faces.areas[which] / mean_area), MIN_SAMPLES,
                             MAX_SAMPLES).astype(int)
    pts, ids, rand = [np.zeros((0, 3))], [np.zeros(0, dtype=int)], [np.zeros(0, dtype=bool)]
    for i, c in zip(which, counts):
        poly = faces.polys2d[i]
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        a2 = 0.5 * (poly[:, 0] * np.roll(poly[:, 1], -1) - np.roll(poly[:, 0], -1) * poly[:, 1])
        cen = ((poly + np.roll(poly, -1, axis=0)) * a2[:, None]).sum(axis=0) / (3.0 * a2.sum()) \
            if abs(a2.sum()) > 0 else poly.mean(axis=0)
        got = [cen[None]] if centroid and N.point_polygon_2d(cen[None], poly)[0][0] else []
        have = len(got)
        frac = faces.areas[i] / max(float(np.prod(hi - lo)), 1e-300)
        random_got = 0
        for _ in range(50):
            q = lo + (hi - lo) * rng.random((int(c / max(frac, 0.02)) + 8, 2))
            q = q[N.point_polygon_2d(q, poly)[0]][:c - random_got]
            got.append(q)
            random_got += len(q)
            if random_got >= c:
                break
        q = np.concatenate(got)
        u, v = faces.bases[i]
        pts.append(q[:, :1] * u + q[:, 1:2] * v + faces.offsets[i] * faces.normals[i])
        ids.append(np.full(len(q), i))
        rand.append(np.arange(len(q)) >= have)
    return np.concatenate(pts), np.concatenate(ids), np.concatenate(rand)


def boundary_planes(normals, offsets, tol):
    """Number of clusters of (normal, offset) under single linkage: normals within PLANE_ANGLE, offsets within
    tol."""
    if len(normals) == 0:
        return 0
    x = np.hstack([normals / PLANE_ANGLE, offsets[:, None] / tol])
    pairs = cKDTree(x).query_pairs(1.0, p=np.inf, output_type="ndarray")
    if len(pairs):
        ang = np.linalg.norm(normals[pairs[:, 0]] - normals[pairs[:, 1]], axis=1)   # chord ≈ angle
        pairs = pairs[ang <= PLANE_ANGLE]
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(normals),) * 2) \
        if len(pairs) else coo_matrix((len(normals),) * 2)
    return connected_components(graph, directed=False)[0]


def measure(sa, sb, rng, cross_check=2000):
    """Everything for one pair at T; returns a dict."""
    start = time.perf_counter()
    pa, pb = pipcore.Polyhedron(*sa.mesh), pipcore.Polyhedron(*sb.mesh)
    pip = pipcore.interpolate(pa, pb, method="general")
    t_pip = time.perf_counter() - start
    start = time.perf_counter()
    orc = N.SumOracle(sa.pieces, sb.pieces, T)
    tol = TOL * orc.diag
    pruned = PrunedDepth(orc, tol, DEEP * orc.diag)
    t_oracle = time.perf_counter() - start
    faces = N.FaceSet(pip.positions(T), polygons(pip), pip.face_normals)
    start = time.perf_counter()
    pts, ids, rand = face_samples(faces, rng)
    t_sample = time.perf_counter() - start
    start = time.perf_counter()
    depth = pruned.depth(pts)
    F = len(faces)
    # Refinement: a face with a small part on ∂C (a few % of its area) can have no sample there. The faces found
    # inside get REFINE times as many random samples again; "refined" counts those that turn out on ∂C after all.
    first_inside = np.flatnonzero(np.bincount(ids[depth < -tol], minlength=F) == np.bincount(ids, minlength=F))
    more_pts, more_ids, more_rand = face_samples(faces, rng, first_inside, REFINE, centroid=False)
    pts, ids, rand = np.vstack([pts, more_pts]), np.concatenate([ids, more_ids]), np.concatenate([rand, more_rand])
    depth = np.concatenate([depth, pruned.depth(more_pts)])
    t_depth = time.perf_counter() - start
    on = np.abs(depth) <= tol
    outside = depth > tol
    on_face = np.bincount(ids[on], minlength=F) > 0
    all_on = np.bincount(ids[on], minlength=F) == np.bincount(ids, minlength=F)
    out_face = np.bincount(ids[outside], minlength=F) > 0
    inside_face = np.bincount(ids[depth < -tol], minlength=F) == np.bincount(ids, minlength=F)
    refined = len(first_inside) - int(inside_face.sum())
    n_rand = np.bincount(ids[rand], minlength=F)
    n_rand_on = np.bincount(ids[rand & on], minlength=F)
    area_on = float((faces.areas * n_rand_on / np.maximum(n_rand, 1)).sum() / faces.areas.sum())
    planes = boundary_planes(faces.normals[on_face], faces.offsets[on_face], tol)
    # step-out confirmation of the boundary samples
    step = STEP * orc.diag
    b = np.flatnonzero(on)
    confirmed = int((pruned.depth(pts[b] + step * faces.normals[ids[b]], 0.5 * step) > 0.5 * step).sum())
    # cross-check of the pruned depth against SumOracle.depth: the three classes must agree (SumOracle's depth
    # outside is a weaker lower bound, so only "<= tol vs > tol" disagreements in its favour would be a problem)
    # (SumOracle evaluates every facet of every hull: at most ~1e9 point-facet values here.)
    n_sub = int(min(cross_check, len(pts), 1e9 // len(orc.normals)))
    sub = rng.choice(len(pts), size=n_sub, replace=False)
    sub = np.concatenate([sub, b[rng.choice(len(b), size=min(n_sub // 10, len(b)), replace=False)]])
    batch = max(1, int(2e7 // len(orc.normals)))    # keeps SumOracle's (points, facets) array near 160 MB
    ref = np.concatenate([orc.depth(pts[sub[s:s + batch]]) for s in range(0, len(sub), batch)])
    cls = lambda d: np.where(d > tol, 1, np.where(d < -tol, -1, 0))  # noqa: E731
    disagree = int((cls(ref) != cls(depth[sub])).sum())
    exact = (ref <= 0) & (ref >= -DEEP * orc.diag)
    inside_err = float(np.abs(ref - depth[sub])[exact].max()) if exact.any() else 0.0
    worst = None
    if outside.any():
        w = int(np.argmax(np.where(outside, depth, -np.inf)))
        worst = (int(ids[w]), pts[w], float(orc.depth(pts[w:w + 1])[0]), int(np.bincount(ids[outside]).max()))
    rel = np.abs(depth) / orc.diag
    bands = np.histogram(np.where(depth < -DEEP * orc.diag, np.inf, rel)[depth <= tol],
                         bins=(0.0,) + BANDS + (np.inf,))[0]
    return dict(F=F, refined=refined, on=int(on_face.sum()), all_on=int(all_on.sum()), inside=int(inside_face.sum()),
                outside=int(out_face.sum()), out_samples=int(outside.sum()), area_on=area_on, planes=planes,
                samples=len(pts), on_samples=int(on.sum()), confirmed=confirmed, hulls=orc.num_hulls,
                facets=pruned.num_facets, diag=orc.diag, tol=tol, disagree=disagree, checked=len(sub),
                inside_err=inside_err, worst=worst, bands=bands, max_out=float(depth.max() / orc.diag),
                faces=faces, depth=depth, ids=ids, pts=pts, pruned=pruned, orc=orc,
                times=dict(pip=t_pip, oracle=t_oracle, sample=t_sample, depth=t_depth))


def polygons(pip):
    sizes = np.asarray(pip.face_sizes)
    return [list(map(int, f)) for f in np.split(np.asarray(pip.face_indices), np.cumsum(sizes)[:-1])]


def fmt(seconds):
    return f"{seconds * 1e3:.0f} ms" if seconds < 1 else f"{seconds:.1f} s"


# ---------------------------------------------------------------------------------------------- self-check

class Report:
    """A bench's self-check lines: report(what, ok, detail) prints PASS/FAIL, done() the verdict."""

    def __init__(self):
        self.results = []

    def __call__(self, what, ok, detail):
        self.results.append(ok)
        print(f"- {'PASS' if ok else 'FAIL'}: {what} ({detail})", flush=True)

    def done(self):
        print(f"\nSelf-check: {'all passed' if all(self.results) else 'FAILURES'}\n", flush=True)
        return all(self.results)


def self_check(rng):
    report = Report()

    print("Self-check of the classification:\n")
    rot = S.rotation_about((0.3, -0.5, 0.8), 0.7)
    ca = placed(N.convex_shape("cube", S.cube(1.0)))
    cb = placed(N.convex_shape("cube", S.cube(0.6)), rot, (0.2, -0.1, 0.15))
    m = measure(ca, cb, rng)
    convex = pipcore.interpolate(pipcore.Polyhedron(*ca.mesh), pipcore.Polyhedron(*cb.mesh), method="convex")
    report("cube ⊕ rotated cube: every general face on ∂C", m["on"] == m["F"] and m["all_on"] == m["F"],
           f"{m['on']}/{m['F']} faces on ∂C, {m['all_on']} entirely; convex PIP has {convex.num_faces} faces")
    report("cube ⊕ rotated cube: boundary area ~1", abs(m["area_on"] - 1.0) < 1e-9, f"{m['area_on']:.12f}")
    report("cube ⊕ rotated cube: boundary planes = faces", m["planes"] == m["F"], f"{m['planes']} planes")
    faces, ids, pts, tol = m["faces"], m["ids"], m["pts"], m["tol"]
    d_out = m["pruned"].depth(pts + 10.0 * tol * faces.normals[ids])
    d_in = m["pruned"].depth(pts - 10.0 * tol * faces.normals[ids])
    report("samples pushed 10·tol out are outside, 10·tol in are inside",
           bool((d_out > tol).all() and (d_in < -tol).all()),
           f"out: min depth {d_out.min() / tol:.2f}·tol; in: max depth {d_in.max() / tol:.2f}·tol")
    report("pruned depth agrees with SumOracle.depth (cube pair)", m["disagree"] == 0,
           f"{m['disagree']}/{m['checked']} class disagreements, inside |Δ| {m['inside_err']:.1e}")
    name, ta, tb = cases()[0]
    m = measure(ta, tb, rng)
    report(f"{name}: some faces strictly inside", m["inside"] > 0, f"{m['inside']}/{m['F']} inside")
    report(f"{name}: no face outside C(0.5)", m["outside"] == 0, f"{m['outside']} outside")
    report(f"{name}: pruned depth agrees with SumOracle.depth", m["disagree"] == 0,
           f"{m['disagree']}/{m['checked']} class disagreements, inside |Δ| {m['inside_err']:.1e}")
    # A boundary face pushed out by 100·tol (a broken PIP) must be seen outside C, an interior one must not.
    on = np.abs(m["depth"]) <= m["tol"]
    i = int(m["ids"][on][0])
    sel = m["ids"] == i
    pushed = m["pruned"].depth(m["pts"][sel] + 100.0 * m["tol"] * m["faces"].normals[i])
    report(f"{name}: a boundary face pushed out by 100·tol has samples outside", bool((pushed > m["tol"]).any()),
           f"{int((pushed > m['tol']).sum())}/{int(sel.sum())} samples of face {i} outside")
    # ... and the interior face farthest inside, pushed out by 10·tol, must stay inside.
    shallowest = np.full(m["F"], -np.inf)
    np.maximum.at(shallowest, m["ids"], m["depth"])
    j = int(np.argmin(shallowest))
    sel = m["ids"] == j
    pushed = m["pruned"].depth(m["pts"][sel] + 10.0 * m["tol"] * m["faces"].normals[j])
    report(f"{name}: the deepest interior face pushed out by 10·tol stays inside",
           bool(shallowest[j] < -11.0 * m["tol"] and (pushed < -m["tol"]).all()),
           f"face {j}, at least {-shallowest[j] / m['tol']:.0f}·tol deep: {int((pushed < -m['tol']).sum())}/"
           f"{int(sel.sum())} samples still inside")
    return report.done()


# ---------------------------------------------------------------------------------------------- main

def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="run the classification self-checks first")
    parser.add_argument("--cases", default="1,2,3,4,5", help="which of the five cases (1-based, comma-separated)")
    parser.add_argument("--seed", type=int, default=3)
    args = parser.parse_args()
    cpu, cores = G.machine()
    print(f"Machine: {cpu}, {cores} logical cores (shared); Linux {platform.release()}; "
          f"Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}; "
          f"pipcore {pipcore.__file__}\n")
    rng = np.random.default_rng(args.seed)
    if args.check:
        self_check(rng)
    ours = cases()
    mesh_diff, piece_gap = check_same_meshes(ours, G.cases())
    print(f"Meshes vs bench_general.cases(): max |Δ| {mesh_diff:g}; piece points off mesh vertices by at most "
          f"{piece_gap:g}. t = {T}, tol = {TOL:g}·diag.\n")
    wanted = [int(c) for c in args.cases.split(",")]
    rows = []
    print("| case | output faces F | on ∂C (entirely) | inside (to ∂C on resampling) | outside C | boundary area "
          "| boundary planes | samples (on ∂C, step-out confirmed) | piece hulls (facets) | oracle build "
          "| depth eval |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for k, (name, sa, sb) in enumerate(ours, start=1):
        if k not in wanted:
            continue
        start = time.perf_counter()
        m = measure(sa, sb, rng)
        total = time.perf_counter() - start
        tm = m["times"]
        print(f"| {name} | {m['F']} | {m['on']} ({m['all_on']}) | {m['inside']} ({m['refined']}) | {m['outside']} | "
              f"{100 * m['area_on']:.1f} % | {m['planes']} | {m['samples']:,} ({m['on_samples']:,}, "
              f"{m['confirmed']:,}) | {m['hulls']:,} ({m['facets']:,}) | {fmt(tm['oracle'])} | "
              f"{fmt(tm['depth'])} |", flush=True)
        rows.append((name, m, total))
    print("\nSamples in C(0.5) by |depth| / diag (boundary: the first three bands, tol = 1e-6):\n")
    edges = ("0",) + tuple(f"{e:g}" for e in BANDS) + ("∞",)
    print("| case | " + " | ".join(f"[{a}, {b})" for a, b in zip(edges[:-1], edges[1:])) + " | max depth / diag |")
    print("|---|" + "---:|" * (len(edges) - 1) + "---:|")
    for name, m, _ in rows:
        print(f"| {name} | " + " | ".join(f"{c:,}" for c in m["bands"]) + f" | {m['max_out']:.1e} |")
    print()
    for name, m, total in rows:
        tm = m["times"]
        line = (f"{name}: diag {m['diag']:.3f}; oracle cross-check {m['disagree']}/{m['checked']} class "
                f"disagreements (inside |Δdepth| <= {m['inside_err']:.1e}); times: PIP {fmt(tm['pip'])}, oracle "
                f"{fmt(tm['oracle'])}, sampling {fmt(tm['sample'])}, depth {fmt(tm['depth'])}, total {fmt(total)}")
        if m["worst"]:
            i, p, d, most = m["worst"]
            line += (f"; OUTSIDE C: {m['out_samples']} samples on {m['outside']} faces, worst face {i} "
                     f"{m['faces'].faces[i]} at {np.round(p, 6).tolist()}, SumOracle depth {d:.2e} "
                     f"({d / m['diag']:.1e}·diag); at most {most} samples on one face")
        print(line)


if __name__ == "__main__":
    main()
