"""Non-convex test shapes built as unions of convex pieces, and an oracle for their PIPs that needs no pipcore.

Every builder returns a ``Shape``: one closed, oriented 2-manifold mesh (``vertices``, ``faces`` counter-clockwise
seen from outside, for ``pipcore.Polyhedron``) and the list of convex ``pieces`` (vertex arrays) whose union is
exactly the solid the mesh bounds, plus the union's ``volume`` computed independently of the mesh (inclusion–
exclusion of boxes, or a closed form). The rectilinear shapes are prisms over a rectilinear polygon, so their caps
are single non-convex polygons with reflex corners and the vertical edges at those corners meet saddle vertices.

The oracle (``SumOracle``): for A = ∪ Aᵢ and B = ∪ Bⱼ, C(t) = (1-t)·A ⊕ t·B = ∪ᵢⱼ hull((1-t)·Aᵢ ⊕ t·Bⱼ), each hull
from Qhull (scipy.spatial.ConvexHull) of all weighted pairwise vertex sums, kept as half-spaces n·x + d <= 0.
A point is in C(t) iff it is in some piece hull; it is on the true boundary ∂C(t) iff it is on the boundary of
a piece hull and strictly inside none (and, so that faces two pieces share count as interior, a small step out
along the facet normal leaves every hull: see ``SumOracle.sample_boundary``).

Nothing here calls pipcore.
"""
import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import ConvexHull

import shapes as S


# ---------------------------------------------------------------------------------------------- shapes

@dataclass
class Shape:
    name: str
    vertices: np.ndarray                    # (N,3) float64
    faces: list                             # polygons, CCW seen from outside
    pieces: list = field(default_factory=list)  # convex pieces, each an (n,3) float64 vertex array
    volume: float = 0.0                     # volume of the union of the pieces, computed without the mesh

    @property
    def mesh(self):
        return self.vertices, [list(f) for f in self.faces]

    def transformed(self, rotation=None, translation=(0.0, 0.0, 0.0), name=None):
        """The shape rotated (row vectors: v @ R.T) then translated; pieces follow. Volume is kept (proper
        rotations only)."""
        r = np.eye(3) if rotation is None else np.asarray(rotation, dtype=np.float64)
        assert np.linalg.det(r) > 0, "use a proper rotation (a reflection would flip the faces)"
        tr = np.asarray(translation, dtype=np.float64)
        move = lambda p: np.asarray(p, dtype=np.float64) @ r.T + tr  # noqa: E731
        return Shape(name or self.name, move(self.vertices), [list(f) for f in self.faces],
                     [move(p) for p in self.pieces], self.volume)


def _box_corners(lo, hi):
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    return np.array([[(lo, hi)[i][0], (lo, hi)[j][1], (lo, hi)[k][2]]
                     for i in (0, 1) for j in (0, 1) for k in (0, 1)])


def union_volume_of_boxes(boxes):
    """Volume of a union of axis-aligned boxes [(lo, hi), ...] by inclusion–exclusion (exact for the few boxes
    used here: the intersection of boxes is a box)."""
    total = 0.0
    for r in range(1, len(boxes) + 1):
        for subset in itertools.combinations(boxes, r):
            lo = np.max([b[0] for b in subset], axis=0)
            hi = np.min([b[1] for b in subset], axis=0)
            total += (-1) ** (r + 1) * float(np.prod(np.clip(hi - lo, 0.0, None)))
    return total


def rectilinear_prism(name, polygon, rects, z0, z1):
    """A prism over a simple CCW rectilinear ``polygon`` whose region is the union of axis-aligned ``rects``
    [((x0, y0), (x1, y1)), ...]; pieces are the rectangles extruded from z0 to z1."""
    v, f = S.prism(polygon, z0, z1)
    boxes = [((r[0][0], r[0][1], z0), (r[1][0], r[1][1], z1)) for r in rects]
    return Shape(name, v, f, [_box_corners(lo, hi) for lo, hi in boxes], union_volume_of_boxes(boxes))


def l_shape():
    """An L of three unit squares, extruded z in [0, 1]; pieces: a 2x1 box and a 1x1 box touching it along a
    face (pieces with disjoint interiors)."""
    poly = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
    return rectilinear_prism("L", poly, [((0, 0), (2, 1)), ((0, 1), (1, 2))], 0.0, 1.0)


def u_shape():
    """A U, 3x3 outline with a 1x2 notch, z in [0, 1]; pieces: the base and two arms, which overlap the base
    (pieces with overlapping interiors)."""
    poly = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]
    return rectilinear_prism("U", poly, [((0, 0), (3, 1)), ((0, 0), (1, 3)), ((2, 0), (3, 3))], 0.0, 1.0)


def cross_shape():
    """A plus sign, arms of width 1 reaching ±1.5, z in [-0.5, 0.5]; pieces: two crossing bars (overlapping in
    the centre). Four reflex corners."""
    poly = [(-0.5, -1.5), (0.5, -1.5), (0.5, -0.5), (1.5, -0.5), (1.5, 0.5), (0.5, 0.5), (0.5, 1.5),
            (-0.5, 1.5), (-0.5, 0.5), (-1.5, 0.5), (-1.5, -0.5), (-0.5, -0.5)]
    return rectilinear_prism("cross", poly, [((-1.5, -0.5), (1.5, 0.5)), ((-0.5, -1.5), (0.5, 1.5))], -0.5, 0.5)


def comb():
    """A spine [0,5]x[0,1] with three teeth of width 1 and length 2 (gaps of width 1), z in [0, 0.75];
    pieces: the spine and the three teeth (touching it)."""
    poly = [(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (3, 1), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]
    rects = [((0, 0), (5, 1)), ((0, 1), (1, 3)), ((2, 1), (3, 3)), ((4, 1), (5, 3))]
    return rectilinear_prism("comb", poly, rects, 0.0, 0.75)


def torus(n=12, major=2.0, minor=0.5):
    """A polygonal torus about z with square cross-section of side 2·minor, n cross-sections around.

    Cross-section k (at angle 2πk/n) has corners (radius, z) = (R+a, -a), (R+a, a), (R-a, a), (R-a, -a);
    vertex 4k+j. Faces: 4n planar quads (outer, top, inner, bottom bands). Piece k is the convex hull of
    cross-sections k and k+1 (a wedge); consecutive pieces share a cross-section, their union is the torus.
    """
    R, a = float(major), float(minor)
    ring = [(R + a, -a), (R + a, a), (R - a, a), (R - a, -a)]
    v = []
    for k in range(n):
        th = 2.0 * math.pi * k / n
        c, s = math.cos(th), math.sin(th)
        v += [(r * c, r * s, z) for r, z in ring]
    v = np.array(v, dtype=np.float64)
    faces = []
    for k in range(n):
        k1 = (k + 1) % n
        for j in range(4):
            j1 = (j + 1) % 4
            faces.append([4 * k + j, 4 * k1 + j, 4 * k1 + j1, 4 * k + j1])
    pieces = [np.vstack([v[4 * k:4 * k + 4], v[4 * ((k + 1) % n):4 * ((k + 1) % n) + 4]]) for k in range(n)]
    # Each wedge: an annular sector of angle 2π/n between radii R±a (area ½·sin(2π/n)·((R+a)²-(R-a)²) as a
    # polygon sector), times the height 2a.
    volume = n * 0.5 * math.sin(2.0 * math.pi / n) * ((R + a) ** 2 - (R - a) ** 2) * 2.0 * a
    return Shape(f"torus{n}", v, faces, pieces, volume)


def round_torus(major_segments=24, minor_segments=12, major=1.0, minor=0.35, rotation=None, float32=False):
    """A torus as Blender's primitive makes it: minor_segments-gon cross-sections, planar quads, optionally
    rotated and rounded to float32 (as Blender stores world coordinates). Piece k is the convex hull of
    cross-sections k and k+1: each wedge between two cross-sections is convex, their union is the torus."""
    v = []
    for k in range(major_segments):
        th = 2.0 * math.pi * k / major_segments
        for j in range(minor_segments):
            ph = 2.0 * math.pi * j / minor_segments
            r = major + minor * math.cos(ph)
            v.append((r * math.cos(th), r * math.sin(th), minor * math.sin(ph)))
    v = np.array(v, dtype=np.float64)
    if rotation is not None:
        v = v @ np.asarray(rotation, dtype=np.float64).T
    if float32:
        v = v.astype(np.float32).astype(np.float64)
    n, m = major_segments, minor_segments
    faces = [[m * k + j, m * ((k + 1) % n) + j, m * ((k + 1) % n) + (j + 1) % m, m * k + (j + 1) % m]
             for k in range(n) for j in range(m)]
    pieces = [np.vstack([v[m * k:m * k + m], v[m * ((k + 1) % n):m * ((k + 1) % n) + m]]) for k in range(n)]
    return Shape(f"round_torus{n}x{m}", v, faces, pieces, float("nan"))


def convex_shape(name, shape):
    """A convex library shape (vertices, faces) as a one-piece Shape (its volume from Qhull)."""
    v, f = shape
    v = np.asarray(v, dtype=np.float64)
    return Shape(name, v, [list(x) for x in f], [v], float(ConvexHull(v).volume))


def two_copies(shape, rotation=None, translation=(0.0, 0.0, 0.0)):
    """(shape, a copy of the same model moved rigidly): the "two copies of one model" pair, whose sum has every
    face of one parallel to a face of the other."""
    return shape, shape.transformed(rotation, translation, name=shape.name + "'")


def exact_quarter_turn(axis, quarters=1):
    """A rotation by quarters·90° about coordinate axis 0, 1 or 2 with exact 0/±1 entries (rotation_about
    rounds cos(π/2) to 6e-17, which leaves faces parallel only to ~1e-16)."""
    r = S.rotation_about(np.eye(3)[axis], quarters * math.pi / 2.0)
    return np.round(r)


# ---------------------------------------------------------------------------------------------- mesh facts

def directed_edge_problems(faces):
    """Problems of a polygon mesh as a closed oriented 2-manifold: directed edges used twice, edges without
    their reverse. Empty when every directed edge appears once and its reverse once."""
    from collections import Counter
    directed = Counter((f[k], f[(k + 1) % len(f)]) for f in faces for k in range(len(f)))
    problems = [f"edge {e} used {c} times" for e, c in directed.items() if c != 1]
    problems += [f"edge {e} has no twin" for e in directed if (e[1], e[0]) not in directed]
    return problems


def monte_carlo_volume(pieces, rng, n=200_000):
    """(estimate, standard error) of the volume of the union of convex pieces, by uniform sampling of their
    common bounding box."""
    allp = np.vstack(pieces)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    x = lo + (hi - lo) * rng.random((n, 3))
    inside = np.zeros(n, dtype=bool)
    for p in pieces:
        eq = ConvexHull(p).equations
        inside |= (x @ eq[:, :3].T + eq[:, 3]).max(axis=1) <= 0.0
    box = float(np.prod(hi - lo))
    frac = inside.mean()
    return box * frac, box * math.sqrt(frac * (1.0 - frac) / n)


# ---------------------------------------------------------------------------------------------- oracle

class SumOracle:
    """C(t) = ∪ᵢⱼ hull((1-t)·Aᵢ ⊕ t·Bⱼ) of convex pieces, as half-spaces; independent of pipcore.
    ``CombinationOracle`` is the same for Σ wₖ·Pₖ of any number of shapes."""

    def __init__(self, a_pieces, b_pieces, t):
        self.t = float(t)
        self._build([a_pieces, b_pieces], [1.0 - t, t])

    def _build(self, piece_lists, weights):
        """One hull per choice of a piece of every shape: hull(Σ wₖ·piece) = Σ wₖ·piece (each piece convex)."""
        self.hulls = []
        for choice in itertools.product(*piece_lists):
            pts = np.zeros((1, 3))
            for w, piece in zip(weights, choice):
                pts = (pts[:, None, :] + w * np.asarray(piece, dtype=np.float64)[None, :, :]).reshape(-1, 3)
            self.hulls.append(ConvexHull(pts))
        eqs = [h.equations for h in self.hulls]
        self.normals = np.vstack([e[:, :3] for e in eqs])          # unit outward
        self.offsets = np.concatenate([e[:, 3] for e in eqs])       # n·x + d <= 0 inside
        self.starts = np.cumsum([0] + [len(e) for e in eqs])[:-1]   # first facet of each hull
        allp = np.vstack([h.points[h.vertices] for h in self.hulls])
        self.lo, self.hi = allp.min(axis=0), allp.max(axis=0)
        self.diag = float(np.linalg.norm(self.hi - self.lo))

    @property
    def num_hulls(self):
        return len(self.hulls)

    def hull_depths(self, x, chunk=4096):
        """(P, H): max over hull h's facets of n·x + d. <= 0 inside h; inside, minus the distance to ∂h; outside,
        a positive lower bound on the distance to h."""
        x = np.atleast_2d(np.asarray(x, dtype=np.float64))
        out = np.empty((len(x), self.num_hulls))
        for s in range(0, len(x), chunk):
            vals = x[s:s + chunk] @ self.normals.T + self.offsets
            out[s:s + chunk] = np.maximum.reduceat(vals, self.starts, axis=1)
        return out

    def depth(self, x):
        """(P,): min over hulls of hull_depths; <= 0 iff x in C(t)."""
        return self.hull_depths(x).min(axis=1)

    def sample_boundary(self, rng, n, margin, step=None, max_rounds=50):
        """n points on the true boundary ∂C(t) with the outward normal there: points sampled uniformly by area
        on the piece hulls' facets, kept when strictly inside (deeper than ``margin``) no other piece hull and
        when the point moved ``step`` (default 1000·margin) along its facet's outward normal is outside every
        hull by more than step/2. The second test drops the faces two pieces share with disjoint interiors
        (the L's two boxes at t = 0): there a point is inside no piece strictly yet inside the union; it also
        drops the points within ~step of a reflex crease, a negligible and unbiased-enough sliver.
        Returns (points (n,3), normals (n,3), hull index (n,))."""
        step = 1000.0 * margin if step is None else step
        tris, norms, owner = [], [], []
        for h_i, h in enumerate(self.hulls):
            tris.append(h.points[h.simplices])
            norms.append(h.equations[:, :3])
            owner.append(np.full(len(h.simplices), h_i))
        tris, norms, owner = np.concatenate(tris), np.concatenate(norms), np.concatenate(owner)
        area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
        prob = area / area.sum()
        kept_p, kept_n, kept_h = [], [], []
        count = 0
        for _ in range(max_rounds):
            m = 4 * n
            k = rng.choice(len(tris), size=m, p=prob)
            r1, r2 = rng.random(m), rng.random(m)
            flip = r1 + r2 > 1.0
            r1[flip], r2[flip] = 1.0 - r1[flip], 1.0 - r2[flip]
            tri = tris[k]
            p = tri[:, 0] + r1[:, None] * (tri[:, 1] - tri[:, 0]) + r2[:, None] * (tri[:, 2] - tri[:, 0])
            d = self.hull_depths(p)
            d[np.arange(m), owner[k]] = np.inf              # the hull the point was sampled on
            keep = d.min(axis=1) >= -margin
            keep[keep] = self.depth(p[keep] + step * norms[k][keep]) > 0.5 * step
            kept_p.append(p[keep]), kept_n.append(norms[k][keep]), kept_h.append(owner[k][keep])
            count += int(keep.sum())
            if count >= n:
                break
        p, nn, hh = np.concatenate(kept_p)[:n], np.concatenate(kept_n)[:n], np.concatenate(kept_h)[:n]
        assert len(p) == n, f"only {len(p)} of {n} boundary points after {max_rounds} rounds"
        return p, nn, hh


class CombinationOracle(SumOracle):
    """Σ wₖ·Pₖ = ∪ hull(Σ wₖ·Pₖ,ⱼₖ) over one convex piece of every shape (a Bézier PIP of degree n at t has the
    Bernstein weights); independent of pipcore."""

    def __init__(self, piece_lists, weights):
        self.weights = [float(w) for w in weights]
        self._build(piece_lists, self.weights)


# ---------------------------------------------------------------------------------------------- polygons

def plane_basis(normal):
    """Two unit vectors (u, v) with (u, v, normal) a right-handed orthonormal frame."""
    n = np.asarray(normal, dtype=np.float64)
    helper = np.eye(3)[int(np.argmin(np.abs(n)))]
    u = np.cross(helper, n)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def point_polygon_2d(q, poly):
    """For points q (P,2) and a closed polygon (k,2), simple or not: (inside by the even-odd rule (P,),
    distance to the polygon's edges (P,))."""
    a = poly
    b = np.roll(poly, -1, axis=0)
    qx, qy = q[:, 0:1], q[:, 1:2]
    ax, ay, bx, by = a[None, :, 0], a[None, :, 1], b[None, :, 0], b[None, :, 1]
    straddle = (ay > qy) != (by > qy)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = ax + (qy - ay) * (bx - ax) / (by - ay)
    inside = (np.count_nonzero(straddle & (qx < x_cross), axis=1) % 2) == 1
    ab = b - a
    len2 = np.einsum("ij,ij->i", ab, ab)
    len2 = np.where(len2 > 0, len2, 1.0)
    s = np.clip(((q[:, None, :] - a[None]) * ab[None]).sum(axis=2) / len2[None], 0.0, 1.0)
    closest = a[None] + s[..., None] * ab[None]
    dist = np.linalg.norm(q[:, None, :] - closest, axis=2).min(axis=1)
    return inside, dist


class FaceSet:
    """The polygons of a PIP at one t, with per-face planes and 2D projections, for distance queries."""

    def __init__(self, positions, faces, normals):
        self.positions = np.asarray(positions, dtype=np.float64)
        self.faces = [list(f) for f in faces]
        self.normals = np.asarray(normals, dtype=np.float64)
        self.offsets = np.array([float(np.mean(self.positions[f] @ n)) for f, n in zip(self.faces, self.normals)])
        self.bases = [plane_basis(n) for n in self.normals]
        self.polys2d = [np.stack([self.positions[f] @ u, self.positions[f] @ v], axis=1)
                        for f, (u, v) in zip(self.faces, self.bases)]
        self.areas = np.array([0.5 * abs(float(np.sum(p[:, 0] * np.roll(p[:, 1], -1)
                                                       - np.roll(p[:, 0], -1) * p[:, 1])))
                               for p in self.polys2d])

    def __len__(self):
        return len(self.faces)

    def distances(self, x, face_ids):
        """(P, len(face_ids)) distances from points x to the given face polygons (plane offset and in-plane
        distance combined), and the in-plane depth inside each polygon (>= 0 inside: distance to its edges)."""
        x = np.atleast_2d(x)
        dist = np.empty((len(x), len(face_ids)))
        depth = np.empty_like(dist)
        for col, i in enumerate(face_ids):
            u, v = self.bases[i]
            off = x @ self.normals[i] - self.offsets[i]
            inside, edge = point_polygon_2d(np.stack([x @ u, x @ v], axis=1), self.polys2d[i])
            dist[:, col] = np.where(inside, np.abs(off), np.hypot(off, edge))
            depth[:, col] = np.where(inside, edge, -edge)
        return dist, depth

    def covering(self, x, tol, chunk=512):
        """For points x (P,3): a list per point of (face id, in-plane depth) for the faces within ``tol``."""
        x = np.atleast_2d(x)
        hits = [[] for _ in range(len(x))]
        for s in range(0, len(self), chunk):
            ids = np.arange(s, min(s + chunk, len(self)))
            off = np.abs(x @ self.normals[ids].T - self.offsets[ids])       # (P, chunk)
            for col in np.flatnonzero((off <= tol).any(axis=0)):
                i = int(ids[col])
                rows = np.flatnonzero(off[:, col] <= tol)
                d, dep = self.distances(x[rows], [i])
                for r, dd, de in zip(rows, d[:, 0], dep[:, 0]):
                    if dd <= tol:
                        hits[r].append((i, float(de)))
        return hits

    def nearest(self, x):
        """(distance to the nearest face, its id) for each point (brute force, for failure reports)."""
        d, _ = self.distances(x, list(range(len(self))))
        return d.min(axis=1), d.argmin(axis=1)

    def sample(self, rng, n, min_area):
        """About n points uniformly by area on the faces with area > min_area, at least 2 on each such face
        (rejection sampling in each polygon's 2D bounding box: valid for non-convex polygons).
        Returns (points, face id of each)."""
        ok = np.flatnonzero(self.areas > min_area)
        share = self.areas[ok] / self.areas[ok].sum()
        counts = np.maximum(2, np.ceil(n * share).astype(int))
        pts, ids = [], []
        for i, c in zip(ok, counts):
            poly = self.polys2d[i]
            lo, hi = poly.min(axis=0), poly.max(axis=0)
            frac = self.areas[i] / max(float(np.prod(hi - lo)), 1e-300)
            got = []
            need = int(c)
            for _ in range(20):
                q = lo + (hi - lo) * rng.random((int(need / max(frac, 0.05)) + 8, 2))
                inside, _ = point_polygon_2d(q, poly)
                got.append(q[inside])
                if sum(len(g) for g in got) >= c:
                    break
            q = np.concatenate(got)[:c]
            u, v = self.bases[i]
            pts.append(q[:, :1] * u + q[:, 1:2] * v + self.offsets[i] * self.normals[i])
            ids.append(np.full(len(q), i))
        return np.concatenate(pts), np.concatenate(ids)
