"""Conditioning keeps every valid solid, drops nothing silently, and its errors name faces and problems (#11).

Each test states the "before" it guards against. References are independent of the kernel: signed tetrahedron
volumes of triangles computed here, closed forms, and Blender's own tessellation rule written out here.
"""
import json
import pathlib

import numpy as np
import pytest

import checks
import pipcore
import shapes as S

DATA = pathlib.Path(__file__).resolve().parents[1] / "data"


def tet_volume(vertices, triangles):
    """Signed volume of a closed triangle mesh, sum of tetrahedra to the origin (divergence theorem)."""
    v = np.asarray(vertices, dtype=np.float64)
    t = np.asarray(triangles).reshape(-1, 3)
    return float(np.einsum("ij,ij->i", v[t[:, 0]], np.cross(v[t[:, 1]], v[t[:, 2]])).sum() / 6.0)


def blender_triangles(vertices, sizes, indices):
    """Blender's Mesh.loop_triangles for triangles and quads (mesh_tessellate.cc): a quad splits along 0-2
    unless its first and third triangles face apart (is_quad_flip_v3_first_third_fast, in float32), then
    along 1-3. Convex planar n-gons as a fan (any split of a planar polygon has the same volume)."""
    v32 = np.asarray(vertices, dtype=np.float32)
    out, at = [], 0
    for n in sizes:
        loop = list(indices[at:at + n])
        at += n
        if n == 4:
            a, b, c, d = (v32[i] for i in loop)
            flip = np.dot(np.cross(b - a, c - a), np.cross(d - a, c - a)) > 0
            out += [loop[0], loop[1], loop[3], loop[1], loop[2], loop[3]] if flip else \
                [loop[0], loop[1], loop[2], loop[0], loop[2], loop[3]]
        else:
            for k in range(1, n - 1):
                out += [loop[0], loop[k], loop[k + 1]]
    return out


def flat(faces):
    return [len(f) for f in faces], [i for f in faces for i in f]


def raises(vertices, faces):
    with pytest.raises(pipcore.GeometryError) as info:
        pipcore.Polyhedron(vertices, faces)
    return info.value


# --- structured errors ---------------------------------------------------------------------------------------

def test_open_mesh_names_the_boundary_edge_and_its_face_in_input_numbers():
    """A good cube first, then an open one: the error names vertices and faces of the second, counted in the
    whole input (before: a message only, numbered inside one loose part by the add-on)."""
    v, f = S.cube()
    v2 = np.asarray(v) + [5.0, 0, 0]
    faces = [list(q) for q in f] + [[i + 8 for i in q] for q in f][:-1]  # the second cube lacks its last face
    e = raises(np.vstack([v, v2]), faces)
    assert e.problem == "not_closed"
    assert len(e.vertices) == 2 and all(8 <= x < 16 for x in e.vertices)
    assert f"between vertices {e.vertices[0]} and {e.vertices[1]}" in str(e)
    expected = [k for k, q in enumerate(faces) if set(e.vertices) <= set(q)]
    assert list(e.faces) == expected and len(expected) == 1


def test_non_finite_and_out_of_range_name_vertex_and_face():
    v, f = S.cube()
    bad = np.array(v, dtype=np.float64)
    bad[5, 1] = np.nan
    e = raises(bad, f)
    assert (e.problem, e.vertices, e.faces) == ("non_finite", (5,), ())
    faces = [list(q) for q in f]
    faces[3][2] = 99
    e = raises(v, faces)
    assert (e.problem, e.faces) == ("index_out_of_range", (3,))


def test_geometry_error_raised_from_python_has_the_attributes():
    e = pipcore.GeometryError("made here")
    assert (e.problem, e.vertices, e.faces) == ("invalid", (), ())


# --- Suzanne -------------------------------------------------------------------------------------------------

def suzanne_whole():
    d = json.loads((DATA / "suzanne_filled.json").read_text())
    return np.array(d["vertices"], dtype=np.float64), d["face_sizes"], d["face_indices"]


def suzanne():
    """The head of Suzanne (its largest loose part; the eyeballs are parts of their own, which cross the head's
    surface, so the whole mesh is no single solid: see the test below)."""
    v, sizes, indices = suzanne_whole()
    count, face_part, _ = pipcore.mesh_parts(v, np.array(sizes), np.array(indices))
    head = np.bincount(face_part).argmax()
    starts = np.cumsum(sizes) - np.array(sizes)
    faces = [indices[starts[f]:starts[f] + sizes[f]] for f in np.flatnonzero(face_part == head)]
    return v, [len(f) for f in faces], [i for f in faces for i in f]


def test_suzanne_as_one_mesh_intersects_itself_at_the_eyes():
    # the eyeballs are loose parts that sink into the head: as one polyhedron that is a self-intersection
    v, sizes, indices = suzanne_whole()
    pairs = pipcore.self_intersections(v, np.array(sizes), np.array(indices), limit=1000)
    count, face_part, _ = pipcore.mesh_parts(v, np.array(sizes), np.array(indices))
    assert count == 3 and len(pairs) and all(face_part[f] != face_part[g] for f, g in pairs)


def test_suzanne_with_filled_eyes_is_accepted_with_blenders_volume():
    """Blender reports it manifold (make_suzanne.py asserts so). Before: "not 2-manifold: 1 edge shared by
    more than two faces" (a bent chin quad split along a diagonal that was an edge already), then vertices
    where two fans meet (welding the two pairs of coincident vertices where the lips touch)."""
    v, sizes, indices = suzanne()
    p = pipcore.Polyhedron.from_arrays(v, np.array(sizes), np.array(indices))
    reference = tet_volume(v, blender_triangles(v, sizes, indices))
    # 1e-9: double rounding of sums over ~1000 triangles is 1e-13; a different split of one bent quad would
    # move the volume by its bend, 1e-4 here.
    assert p.volume == pytest.approx(reference, rel=1e-9)
    assert reference > 0


def test_pip_of_suzanne_and_a_cube_is_built():
    v, sizes, indices = suzanne()
    a = pipcore.Polyhedron.from_arrays(v, np.array(sizes), np.array(indices))
    b = pipcore.Polyhedron(*S.cube())
    pip = pipcore.interpolate(a, b)
    assert pip.positions(0.0).shape[1] == 3 and len(pip.face_sizes) > 0


# --- small parts ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("size", [1e-8, 1e-6])
def test_a_small_cube_beside_a_unit_cube_is_kept(size):
    """Before: welded at 1.2e-7 of the whole diagonal, the 1e-8 cube collapsed to a point, silently."""
    v1, f1 = S.cube(1.0)
    v2, f2 = S.cube(size, center=(3.0, 0.0, 0.0))
    p = pipcore.Polyhedron(np.vstack([v1, v2]), [list(q) for q in f1] + [[i + 8 for i in q] for q in f2])
    assert (p.num_vertices, p.num_faces) == (16, 12)
    assert p.volume == pytest.approx(1.0 + size ** 3, rel=1e-12)
    assert len(set(p.vertex_map[8:])) == 8


# --- messages ------------------------------------------------------------------------------------------------

def test_zero_area_face_is_named():
    """Cube edge 0-1 carries a midpoint in one face and a flat triangle (0, 1, midpoint) closes the gap."""
    v, f = S.cube()
    v = np.vstack([v, 0.5 * (np.asarray(v[0]) + np.asarray(v[1]))])
    faces = [list(q) for q in f]
    k = next(i for i, q in enumerate(faces) if any({q[j], q[(j + 1) % 4]} == {0, 1} and q[j] == 0 for j in range(4)))
    j = faces[k].index(0)
    faces[k].insert(j + 1, 8)  # ... 0, 8, 1 ...: the midpoint in the face that runs 0 -> 1
    faces.append([0, 1, 8])    # the flat triangle: 8 -> 0 and 1 -> 8 pair with face k, 0 -> 1 with the other
    e = raises(v, faces)
    assert e.problem == "degenerate_face" and e.faces == (len(faces) - 1,)
    assert f"face {len(faces) - 1} has zero area" in str(e)
    assert set(e.vertices) == {0, 1, 8}


def test_huge_scale_says_the_size_overflows():
    """Before: a cube scaled by 1e103 was accepted with volume inf."""
    v, f = S.cube()
    e = raises(np.asarray(v) * 1e103, f)
    assert e.problem == "non_finite" and "overflows" in str(e) and "scale it down" in str(e)


def test_slab_thinner_than_the_weld_tolerance_says_so():
    """Before: "the polyhedron has zero volume (0)", which does not say why."""
    v, f = S.cube()
    e = raises(np.asarray(v) * [1.0, 1.0, 1e-9], f)
    assert e.problem == "zero_volume"
    assert f"thinner than the weld tolerance, {pipcore.WELD_TOLERANCE:.3g} of its size" in str(e)
    assert "collapse" in str(e) and e.faces == tuple(range(6))


def test_flat_part_beside_a_cube_is_named():
    v1, f1 = S.cube()
    v2, f2 = S.cube()
    v2 = np.asarray(v2) * [1.0, 1.0, 1e-9] + [5.0, 0, 0]
    e = raises(np.vstack([v1, v2]), [list(q) for q in f1] + [[i + 8 for i in q] for q in f2])
    assert e.problem == "zero_volume" and e.faces == tuple(range(6, 12))
    assert "the loose part of faces 6, 7, ..." in str(e)


# --- bent faces ----------------------------------------------------------------------------------------------

def twisted_cube(degrees):
    """S.cube() with its top face (z = 1) turned about the z axis: its side quads are bent."""
    v, f = S.cube()
    v = np.array(v, dtype=np.float64)
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    top = v[:, 2] > 0
    v[top, :2] = v[top, :2] @ np.array([[c, -s], [s, c]]).T
    return S.to_float32(v), [list(q) for q in f]


def test_twisted_cube_has_the_volume_of_blenders_triangles():
    """Before: each bent side was split along its convex fold, which gives the convex hull (8.42 where
    Blender's loop_triangles give 7.96 for Blender's cube; S.cube() has other loop starts, so other numbers)."""
    from scipy.spatial import ConvexHull
    v, f = twisted_cube(10.0)
    sizes, indices = flat(f)
    reference = tet_volume(v, blender_triangles(v, sizes, indices))
    hull = ConvexHull(v).volume
    assert reference < hull - 0.1  # the two splits differ visibly, so the test can tell them apart
    assert pipcore.Polyhedron(v, f).volume == pytest.approx(reference, rel=1e-12)


# --- convex float32 meshes -----------------------------------------------------------------------------------

def float32_cylinder(n):
    """An n-segment cylinder of radius 1 and height 2 with float32 coordinates, as Blender stores it."""
    a = 2 * np.pi * np.arange(n) / n
    ring = np.stack([np.cos(a), np.sin(a)], 1).astype(np.float32).astype(np.float64)
    v = np.vstack([np.c_[ring, -np.ones(n)], np.c_[ring, np.ones(n)]])
    faces = [[i, (i + 1) % n, n + (i + 1) % n, n + i] for i in range(n)] + [list(range(n))[::-1],
                                                                             list(range(n, 2 * n))]
    return ring, v, faces


def exact_hull_2d(points):
    """Corners of the 2D convex hull (Andrew's monotone chain) in exact integer arithmetic: every double is an
    integer times 2^-1074, and float32 coordinates in [-1, 1] are integers times 2^-149, so scaling by 2^149
    makes them exact Python integers. Collinear points are not corners."""
    pts = sorted({(int(x * 2.0**149), int(y * 2.0**149)) for x, y in points})  # 24 bits below 2^149: exact

    def chain(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]
    return chain(pts) + chain(pts[::-1])


def float32_bound(vertices):
    """The rounding bound docs/design.md states: 8·2^-24 of the largest vertex norm (four float32 ulps)."""
    return 8 * 2.0**-24 * np.linalg.norm(vertices, axis=1).max()


def ring_depths(ring, kept):
    """How far each ring point lies inside the polygon of the kept points (all on the ring, taken in angular
    order): its distance from the polygon's edge that spans its angle, negative outside."""
    ka = np.arctan2(kept[:, 1], kept[:, 0])
    order = np.argsort(ka)
    kept, ka = kept[order], ka[order]
    i = np.searchsorted(ka, np.arctan2(ring[:, 1], ring[:, 0])) % len(kept)
    a, b = kept[i - 1], kept[i]
    e = b - a
    return ((ring - a)[:, 1] * e[:, 0] - (ring - a)[:, 0] * e[:, 1]) / np.hypot(e[:, 0], e[:, 1])


# Before (#11): at 24k segments float32 rounding makes the ring non-convex (2D Qhull keeps 22,036 of its 24,000
# points; at 100k, 31,472), so the mesh was convex only up to rounding and took the general method (240,444
# faces in a PIP with a cube where the exact result has about 24,000). Now it is its exact hull, built on the
# Gauss map's grid: its corners are that grid's hull corners, not always the double hull's (docs/design.md), so
# the test checks the bound: every ring point lies within it of the kept polygon, on either side.
@pytest.mark.parametrize("n", [1000, 24000, 100000])
def test_float32_cylinder_stays_convex_with_the_hulls_volume(n):
    """Reference: both rings lie in z = -1 and z = 1 exactly, so the hull is the prism over the rings' 2D hull
    (Qhull in 2D for the area; an exact integer hull to tell whether the float32 ring is convex at all)."""
    from scipy.spatial import ConvexHull
    ring, v, faces = float32_cylinder(n)
    hull = ConvexHull(ring)
    corners = len(exact_hull_2d(ring.tolist()))
    assert (corners < n) == (n >= 24000)  # at 24k and 100k segments the float32 ring is truly non-convex
    p = pipcore.Polyhedron(v, faces)
    assert p.is_convex
    assert p.replaced_by_hull == (corners < n)  # an exactly convex ring is kept as it is
    assert p.volume == pytest.approx(2 * hull.volume, rel=1e-9)  # 2D "volume" is the area; height 2
    out = np.asarray(p.vertices)
    kept = out[out[:, 2] > 0, :2]
    assert p.num_vertices == 2 * len(kept)
    assert set(map(tuple, out[:, :2])) <= set(map(tuple, ring))  # the original coordinates, not the grid's
    # One face per side quad between kept corners, and the caps as single n-gons (not fans): coplanar on the grid.
    sizes = np.sort(np.asarray(p.face_sizes))
    assert p.num_faces == len(kept) + 2 and (sizes[:-2] == 4).all() and (sizes[-2:] == len(kept)).all()
    assert np.abs(ring_depths(ring, kept)).max() <= float32_bound(v)
    assert p.hull_dropped == 2 * (n - len(kept))
    assert (p.hull_deviation > 0) == (corners < n)
    assert p.hull_deviation <= float32_bound(v)
    assert 0.5 <= p.num_faces / (len(hull.vertices) + 2) <= 2  # Qhull's prism: a side per 2D corner, two caps
    # The PIP with the cube [-1, 1]^3 takes the convex method and is exact. At t = 0.5 it is the prism over
    # (ring + square) / 2 of height 2: Qhull in 2D of those sums gives its volume (Qhull in 3D takes minutes on
    # these nearly degenerate points).
    cube = pipcore.Polyhedron(*S.cube())
    pip = pipcore.interpolate(p, cube)
    assert pip.exact and pip.method == "convex"
    square = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], np.float64)
    sums = (0.5 * ring[:, None, :] + 0.5 * square[None, :, :]).reshape(-1, 2)
    assert checks.pip_volume(pip, 0.5) == pytest.approx(2 * ConvexHull(sums).volume, rel=1e-9)
