"""The exact solid is a function of the geometry, not of the order it is given in (#12).

general_family_boundary is called on one family as given and as the same point set renumbered: its faces
permuted, each face's loop rotated, its vertices renumbered, and the vertices of A and of B renumbered (with the
family's sources following them). The solids are compared as geometry: the multiset of polygons, each the cyclic
sequence of its exact corner coordinates rotated to start at its smallest, must be the same (no tolerance: the
same point set must give the same mesh, polygon for polygon). The face origins must still name the caller's faces:
each polygon's origin, mapped back through the permutation, is the same family face as in the first call.
On main before session 15 (the kernel then took the input in the caller's order) the polygons in one solid and
not the other (counted in both) were, for torus 24×12 ⊕ cube (680 polygons): faces permuted 592, loops rotated
366, family vertices renumbered 0, A and B renumbered 1130; for seeds 1, 2 and 5 (152, 185 and 312 polygons):
152, 140, 6, 0; 290, 292, 110, 0; 242, 256, 20, 312; seed 13 (a box pair) 0 in every case. Bent faces (float32
data) are triangulated from their loops' first corners, and cuts, welds and merges go in the input's order: the
kernel now renumbers its input by coordinates first (cpp/src/canonical_order.hpp).
"""
import collections

import numpy as np
import pytest

import nonconvex as N
import pipcore
import shapes as S
import test_general_boundary as G
import test_general_boundary_random as R


def torus_and_cube():
    """bench_boundary's first pair: the float32 torus 24×12 ⊕ a turned, moved float32 cube, t = ½."""
    torus = N.round_torus(24, 12)
    cube_v, cube_f = S.cube(0.6)
    turned = np.asarray(cube_v, dtype=np.float64) @ np.asarray(S.rotation_about((0.0, 0.0, 1.0), 0.3)).T
    a = pipcore.Polyhedron(S.to_float32(torus.vertices), [list(f) for f in torus.faces])
    b = pipcore.Polyhedron(S.to_float32(turned + np.array([0.2, -0.1, 0.15])), [list(f) for f in cube_f])
    return a, b, 0.5


def random_pair(seed):
    sa, sb, t, _ = R.pair(seed)
    return G.polyhedron(sa), G.polyhedron(sb), t


class Family:
    """A PIP's family as arrays (as general_family_boundary takes them)."""

    def __init__(self, controls, sources, sizes, indices, dims):
        self.controls, self.sources, self.sizes, self.indices, self.dims = controls, sources, sizes, indices, dims

    @staticmethod
    def of(pip):
        kinds = np.asarray(pip.face_kinds, dtype=np.int32)
        return Family(np.stack([pip.v0, pip.v1]), np.asarray(pip.sources), np.asarray(pip.face_sizes),
                      np.asarray(pip.face_indices), np.stack([kinds // 3, kinds % 3], axis=1))

    def loops(self):
        starts = np.concatenate([[0], np.cumsum(self.sizes)[:-1]])
        return [self.indices[s:s + n] for s, n in zip(starts, self.sizes)]

    def with_loops(self, loops, order):
        """The family with faces `loops` (in the new order) whose dims are those of old faces `order`."""
        return Family(self.controls, self.sources, np.array([len(f) for f in loops], dtype=np.int32),
                      np.concatenate(loops).astype(np.int32), self.dims[order])


def permuted_faces(f, rng):
    order = rng.permutation(len(f.sizes))
    loops = f.loops()
    return f.with_loops([loops[i] for i in order], order), order


def rotated_loops(f, rng):
    loops = [np.roll(loop, -int(rng.integers(len(loop)))) for loop in f.loops()]
    return f.with_loops(loops, np.arange(len(f.sizes))), np.arange(len(f.sizes))


def renumbered_vertices(f, rng):
    new_of = rng.permutation(len(f.sources))  # old vertex i becomes new_of[i]
    controls, sources = np.empty_like(f.controls), np.empty_like(f.sources)
    controls[:, new_of], sources[new_of] = f.controls, f.sources
    return Family(controls, sources, f.sizes, new_of[f.indices].astype(np.int32), f.dims), np.arange(len(f.sizes))


def renumbered_shape(p, rng):
    """(p with its vertices renumbered, its faces permuted and their loops rotated; new id of each old vertex)."""
    v = np.asarray(p.vertices)
    new_of = rng.permutation(len(v))
    moved = np.empty_like(v)
    moved[new_of] = v
    starts = np.concatenate([[0], np.cumsum(p.face_sizes)[:-1]])
    faces = [new_of[p.face_indices[s:s + n]] for s, n in zip(starts, p.face_sizes)]
    faces = [list(np.roll(face, -int(rng.integers(len(face))))) for face in faces]
    q = pipcore.Polyhedron(moved, [faces[i] for i in rng.permutation(len(faces))])
    assert np.array_equal(np.asarray(q.vertices), moved)  # conditioning left the conditioned vertices as they were
    return q, new_of


def polygons(bd, origin_of=None):
    """Counter of (polygon as exact corner triples from its smallest, the family face it came from)."""
    v = [tuple(map(float, p)) for p in np.asarray(bd.vertices)]
    origins = np.asarray(bd.face_origins)
    if origin_of is not None:
        origins = origin_of[origins]
    found = collections.Counter()
    for face, origin in zip(G.faces_of(bd), origins):
        corners = [v[i] for i in face]
        first = corners.index(min(corners))
        found[(tuple(corners[first:] + corners[:first]), int(origin))] += 1
    return found


def differing(x, y):
    """Polygons (with their origins) in one solid and not the other."""
    return sum(((x - y) + (y - x)).values())


def solid(a, b, f, t):
    return pipcore.general_family_boundary(a, b, f.controls, f.sources, f.sizes, f.indices, f.dims, t)


PAIRS = {"torus 24×12 ⊕ cube": torus_and_cube, "seed 1": lambda: random_pair(1), "seed 2": lambda: random_pair(2),
         "seed 5": lambda: random_pair(5), "seed 13": lambda: random_pair(13)}


def all_of_them(f, rng):
    g, order = permuted_faces(f, rng)
    return renumbered_vertices(rotated_loops(g, rng)[0], rng)[0], order


CASES = {"faces permuted": permuted_faces, "loops rotated": rotated_loops, "vertices renumbered": renumbered_vertices,
         "all three": all_of_them}


def check_origins(bd, f, t):
    """The origins name the caller's family: each vertex's is a family vertex at its place (rounded to doubles:
    within a few units of 1e-16 of coordinates of size 1), each corner's a corner of its face's origin."""
    vo = np.asarray(bd.vertex_origins)
    at = (1 - t) * f.controls[0] + t * f.controls[1]
    named = vo >= 0
    assert np.abs(np.asarray(bd.vertices)[named] - at[vo[named]]).max(initial=0.0) < 1e-14
    face_of_corner = np.repeat(np.arange(len(f.sizes)), f.sizes)
    corners, faces = np.asarray(bd.corner_origins), np.repeat(np.asarray(bd.face_origins), bd.face_sizes)
    assert np.array_equal(face_of_corner[corners[corners >= 0]], faces[corners >= 0])


@pytest.mark.parametrize("name", PAIRS)
@pytest.mark.parametrize("case", CASES)
def test_family_order_does_not_change_the_solid(name, case):
    a, b, t = PAIRS[name]()
    f = Family.of(pipcore.interpolate(a, b, method="general"))
    given = polygons(solid(a, b, f, t))
    rng = np.random.default_rng(15)
    g, order = CASES[case](f, rng)  # new face i is old face order[i]
    bd = solid(a, b, g, t)
    assert differing(polygons(bd, order), given) == 0
    check_origins(bd, g, t)


@pytest.mark.parametrize("name", PAIRS)
def test_shapes_order_does_not_change_the_solid(name):
    """A and B renumbered (vertices, face order, loops), the family's sources following their vertices."""
    a, b, t = PAIRS[name]()
    f = Family.of(pipcore.interpolate(a, b, method="general"))
    given = polygons(solid(a, b, f, t))
    rng = np.random.default_rng(15)
    a2, new_a = renumbered_shape(a, rng)
    b2, new_b = renumbered_shape(b, rng)
    g = Family(f.controls, np.stack([new_a[f.sources[:, 0]], new_b[f.sources[:, 1]]], axis=1).astype(np.int32),
               f.sizes, f.indices, f.dims)
    assert differing(polygons(solid(a2, b2, g, t)), given) == 0
