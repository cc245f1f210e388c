"""pipcore.corner_looks (issue #13): which source loop every PIP corner takes its looks from, its normal, the
smooth flags and the edge flags, against a brute-force reference written here from the rules in the add-on's
looks.py docstring (plain loops over corners and loops, no sorting or vectorising), on PIPs the add-on's core
builds from sources whose corners carry made-up normals and flags.
"""
import os
import pathlib
from types import SimpleNamespace

import numpy as np
import pytest

os.environ.setdefault("PIPCORE_PATH", str(pathlib.Path(__file__).resolve().parents[2] / "build" / "cpp"))

import shapes  # noqa: E402  (tests/python, on sys.path by conftest)
from pip_addon.core import pipeline  # noqa: E402
from pip_addon.core.interpolate import MeshArrays, native  # noqa: E402

#: The C++ sums a corner's few normals in another order than this reference: a few ulps of a unit vector.
NORMAL_TOL = 1e-12
#: looks.SMOOTH_EDGE_COSINE: two shaded normals of an edge's end count as one above this cosine.
SMOOTH_EDGE_COSINE = 1.0 - 1e-5


def mesh_of(shape, rotation=None, translation=(0.0, 0.0, 0.0)):
    """MeshArrays of a shapes.py (vertices, faces) shape moved rigidly."""
    vertices, faces = shapes.transformed(shape, rotation, translation) if rotation is not None else shape
    return MeshArrays(vertices=np.asarray(vertices, np.float64), face_sizes=np.array([len(f) for f in faces], np.int32),
                      face_indices=np.array([i for f in faces for i in f], np.int32))


def source_of(mesh, rng, smooth_share=0.7):
    """A looks.SourceLooks-like source of ``mesh``: loops as Blender numbers them, edges numbered by their first
    loop, each polygon smooth with probability smooth_share, random sharp / seam edges, and corner normals that
    are the vertex's mean polygon normal on smooth polygons (so most edges are smooth) and the polygon's own on
    flat ones."""
    sizes, indices = mesh.face_sizes, mesh.face_indices
    starts = np.cumsum(sizes) - sizes
    polygon = np.repeat(np.arange(len(sizes)), sizes).astype(np.int32)
    following = (starts[polygon] + (np.arange(len(indices)) - starts[polygon] + 1) % sizes[polygon]).astype(np.int32)
    edge_ids, loop_edge = {}, []
    for loop, vertex in enumerate(indices):
        key = frozenset((int(vertex), int(indices[following[loop]])))
        loop_edge.append(edge_ids.setdefault(key, len(edge_ids)))
    normals = np.array([shapes.newell_normal(mesh.vertices[indices[s:s + n]]) for s, n in zip(starts, sizes)])
    vertex_normal = np.zeros_like(mesh.vertices)
    np.add.at(vertex_normal, indices, normals[polygon])
    vertex_normal /= np.linalg.norm(vertex_normal, axis=1, keepdims=True)
    smooth = rng.random(len(sizes)) < smooth_share
    corner = np.where(smooth[polygon][:, None], vertex_normal[indices], normals[polygon])
    edges = len(edge_ids)
    return SimpleNamespace(positions=mesh.vertices, loop_vertex=indices.astype(np.int32), loop_polygon=polygon,
                           loop_next=following, loop_edge=np.array(loop_edge, np.int32), corner_normals=corner,
                           polygon_normals=normals, smooth=smooth, edge_sharp=rng.random(edges) < 0.2,
                           edge_seam=rng.random(edges) < 0.2)


def ends_of(source, controls):
    """(M,) the source vertex at each control position (nearest, by brute force)."""
    return np.array([int(np.argmin(np.linalg.norm(source.positions - p, axis=1))) for p in controls])


def unit(v):
    length = np.linalg.norm(v)
    return v / length if length > 0 else v


def reference(family, sources, ends):
    """(loops, normals, smooth, sharp set, seam set) by the rules of looks.py, one corner at a time."""
    sizes, indices, dims = family.face_sizes, family.face_indices, family.face_dims
    middle = family.interior_positions()
    starts = np.cumsum(sizes) - sizes
    faces = [list(range(s, s + n)) for s, n in zip(starts, sizes)]
    nxt = {c: ring[(j + 1) % len(ring)] for ring in faces for j, c in enumerate(ring)}
    prv = {c: ring[j - 1] for ring in faces for j, c in enumerate(ring)}
    face_of = {c: f for f, ring in enumerate(faces) for c in ring}
    face_normal = [unit(sum(np.cross(middle[indices[c]], middle[indices[nxt[c]]]) for c in ring)) for ring in faces]
    from_face = [bool((dims[f] == 2).any()) for f in range(len(faces))]
    any_smooth = any(s.smooth.any() for s in sources)
    loops, normals, smooth = {}, {}, [False] * len(faces)
    for c in range(len(indices)):
        f = face_of[c]
        i = family.face_shape[f]
        s, v, p = sources[i], ends[i][indices[c]], family.face_polygons[f, i]
        at = [l for l in range(len(s.loop_vertex)) if s.loop_vertex[l] == v]
        inside = [l for l in at if s.loop_polygon[l] == p] if p >= 0 else []
        scores = [float(np.dot(s.polygon_normals[s.loop_polygon[l]], face_normal[f])) for l in at]
        loops[c] = inside[0] if inside else at[int(np.argmax(scores))]
        normals[c] = face_normal[f]
        if any_smooth and from_face[f]:
            normals[c] = s.corner_normals[loops[c]]
            smooth[f] = bool(s.smooth[s.loop_polygon[loops[c]]])
    touched = {(int(family.face_shape[face_of[c]]), int(indices[c])) for c in range(len(indices))
               if from_face[face_of[c]]}

    def edge_normal(i, c):
        s, e = sources[i], ends[i]
        here, after = e[indices[c]], e[indices[nxt[c]]]
        other = after if after != here else e[indices[prv[c]]]
        run = [l for l in range(len(s.loop_vertex)) if s.loop_vertex[l] == here and s.loop_vertex[s.loop_next[l]] == other]
        back = [l for l in range(len(s.loop_vertex)) if s.loop_vertex[l] == other and s.loop_vertex[s.loop_next[l]] == here]
        if not run or not back:
            return np.zeros(3)
        one, two = s.corner_normals[run[0]], s.corner_normals[s.loop_next[back[0]]]
        ok = np.dot(one, two) > SMOOTH_EDGE_COSINE and s.smooth[s.loop_polygon[run[0]]] and s.smooth[s.loop_polygon[back[0]]]
        return unit(one + two) if ok else np.zeros(3)

    for c in range(len(indices)):
        f = face_of[c]
        if not any_smooth or from_face[f]:
            continue
        parts = [edge_normal(i, c) if dims[f, i] == 1 else np.zeros(3) for i in range(len(sources))]
        given = [np.linalg.norm(q) > 0 for q in parts]
        near = [g and (i, int(indices[c])) in touched for i, g in enumerate(given)]
        use = near if any(near) else given
        if any(given):
            normals[c], smooth[f] = unit(sum(q for q, u in zip(parts, use) if u)), True
    edge = lambda c: frozenset((int(indices[c]), int(indices[nxt[c]])))  # noqa: E731
    sharp = {edge(c) for c in range(len(indices)) for d in range(len(indices))
             if c != d and edge(c) == edge(d) and (dims[face_of[c]] != dims[face_of[d]]).any()}
    seam = set()
    for c in range(len(indices)):
        s = sources[family.face_shape[face_of[c]]]
        if s.loop_next[loops[c]] == loops[nxt[c]]:
            if s.edge_sharp[s.loop_edge[loops[c]]]:
                sharp.add(edge(c))
            if s.edge_seam[s.loop_edge[loops[c]]]:
                seam.add(edge(c))
    return [loops[c] for c in range(len(indices))], np.array([normals[c] for c in range(len(indices))]), smooth, \
        sharp, seam


def call(family, sources, ends):
    return native().corner_looks(family.face_sizes, family.face_indices, family.face_shape, family.face_dims,
                                 family.face_polygons, family.interior_positions(), ends, sources)


PAIRS = {
    "cube ⊕ octahedron": (shapes.cube(), shapes.octahedron()),
    "cylinder ⊕ cone": (shapes.cylinder(8), shapes.cone(6)),
    "uv sphere ⊕ cube": (shapes.uv_sphere(8, 5), shapes.cube()),
    "l prism ⊕ tetrahedron (general)": (shapes.l_prism(), shapes.tetrahedron()),
}


@pytest.mark.parametrize("name", sorted(PAIRS))
@pytest.mark.parametrize("seed", [0, 1])
def test_matches_brute_force(name, seed):
    rng = np.random.default_rng(seed)
    shape_a, shape_b = PAIRS[name]
    rotation = shapes.rotation_about((0.3, 0.5, 0.8), 0.7)
    mesh_a, mesh_b = mesh_of(shape_a), mesh_of(shape_b, rotation, (0.2, -0.1, 0.3))
    family = pipeline.build(mesh_a, mesh_b, pipeline.BuildOptions()).mesh
    sources = [source_of(mesh_a, rng), source_of(mesh_b, rng)]
    ends = [ends_of(s, c) for s, c in zip(sources, family.controls)]
    loops, normals, smooth, sharp, seam, face_normals = call(family, sources, ends)
    want_loops, want_normals, want_smooth, want_sharp, want_seam = reference(family, sources, ends)
    assert loops.tolist() == want_loops
    np.testing.assert_allclose(normals, want_normals, atol=NORMAL_TOL)
    assert smooth.tolist() == want_smooth
    assert {frozenset(p) for p in sharp.tolist()} == want_sharp
    assert {frozenset(p) for p in seam.tolist()} == want_seam
    np.testing.assert_allclose(np.linalg.norm(face_normals, axis=1), 1.0, atol=1e-12)
    assert (~(family.face_dims == 2).any(axis=1)).any(), "the pair must have edge ⊕ edge faces to test the blend"


def test_flat_sources_keep_face_normals():
    """No smooth polygon anywhere: every corner gets its face's Newell normal, no face is smooth."""
    rng = np.random.default_rng(3)
    mesh_a, mesh_b = mesh_of(shapes.cube()), mesh_of(shapes.octahedron(), shapes.rotation_about((1, 2, 3), 0.4))
    family = pipeline.build(mesh_a, mesh_b, pipeline.BuildOptions()).mesh
    sources = [source_of(mesh_a, rng, 0.0), source_of(mesh_b, rng, 0.0)]
    _, normals, smooth, _, _, face_normals = call(family, sources, [ends_of(s, c) for s, c in
                                                                    zip(sources, family.controls)])
    assert not smooth.any()
    np.testing.assert_array_equal(normals, np.repeat(face_normals, family.face_sizes, axis=0))


def test_errors_name_what_is_wrong():
    rng = np.random.default_rng(4)
    mesh_a, mesh_b = mesh_of(shapes.cube()), mesh_of(shapes.octahedron())
    family = pipeline.build(mesh_a, mesh_b, pipeline.BuildOptions()).mesh
    sources = [source_of(mesh_a, rng), source_of(mesh_b, rng)]
    ends = [ends_of(s, c) for s, c in zip(sources, family.controls)]
    with pytest.raises(ValueError, match="ends out of range"):
        call(family, sources, [ends[0], ends[1] + 100])
    with pytest.raises(ValueError, match="one entry per control"):
        call(family, sources, ends[:1])
    broken = SimpleNamespace(**{**vars(sources[1]), "loop_next": sources[1].loop_next + 1000})
    with pytest.raises(ValueError, match="loop_next out of range"):
        call(family, [sources[0], broken], ends)
    short = SimpleNamespace(**{**vars(sources[0]), "corner_normals": sources[0].corner_normals[:-1]})
    with pytest.raises(ValueError, match="corner_normals has"):
        call(family, [short, sources[1]], ends)
    with pytest.raises(ValueError, match="dtype"):
        call(family, [SimpleNamespace(**{**vars(sources[0]), "loop_vertex": sources[0].loop_vertex + 0.5}),
                      sources[1]], ends)


def test_exact_vertices_finds_used_vertices_bit_for_bit():
    """A point finds the used vertex at its position to the bit; an unused vertex at that place, a point a
    rounding step away, and every point once two used vertices coincide find -1 (the k-d tree's cases)."""
    positions = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [0.1, 0.2, 0.3], [5.0, 5.0, 5.0]])
    loop_vertex = np.array([0, 1, 2, 1], np.int32)  # vertex 3 is loose
    points = np.array([[0.1, 0.2, 0.3], [1.0, 2.0, 3.0], [5.0, 5.0, 5.0], [np.nextafter(1.0, 2.0), 2.0, 3.0],
                       [0.0, 0.0, 0.0]])
    found = native().exact_vertices(positions, loop_vertex, points)
    assert found.tolist() == [2, 1, -1, -1, 0]
    twice = np.vstack([positions, positions[1:2]])
    assert native().exact_vertices(twice, np.array([0, 1, 2, 4], np.int32), points).tolist() == [-1] * 5
    with pytest.raises(ValueError, match="loop_vertex out of range"):
        native().exact_vertices(positions, np.array([0, 4], np.int32), points)
    with pytest.raises(ValueError, match="points has"):
        native().exact_vertices(positions, loop_vertex, np.zeros((2, 2)))
