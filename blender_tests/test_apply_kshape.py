"""Apply PIP at Frame and Exact Solid in Renders on non-convex Bézier PIPs, patches and PIP Sequences (#12): the
exact solid Σ wᵢ·Pᵢ of k shapes, folded from pair sums (core.exact_solid.combination_solid).

The shapes are axis-aligned unions of boxes (an L prism, cubes, boxes), so Σ wᵢ·Pᵢ is the union of the boxes
Σ wᵢ·(a box of each shape) over every choice of one box per shape, whose volume inclusion–exclusion gives exactly
(translations do not change it, so the boxes are in each object's own space). Checked with Blender's own
verdicts: bmesh's (every edge in two faces, no boundary edge, calc_volume) and Select Non Manifold; each polygon's
material is that of a polygon of the PIP as Blender draws it at that frame (its loop triangles) in whose plane the
polygon lies, holding a point of it; the PIP's mesh, keys and keyframes are unchanged.
"""
import itertools
import math

import bpy
import numpy as np
import pytest
from mathutils import Vector

from helpers import addon_part
from test_apply_at_frame import is_manifold_by_blender
from test_apply_general import L_BOXES, SLIVER_AREA, VOLUME_RTOL, barycentric, edge_verdicts, hull_object, l_prism
from test_render_exact import scene, state  # noqa: F401
from test_render_general import octahedron, rendered_solids

PLANE_ATOL = 1e-5  # float32 positions of size ~3 (1e-7 each), mixed by shape keys: far below a face's offset
#: The octahedron's faces are 0.14 wide in the sum at t = 0.4: float32 corners (1e-7) move a corner's barycentric
#: coordinates by ~1e-6 and its interpolated UV (of spread ~0.5) by ~5e-7; a wrong face or corner is off by 0.1.
BARYCENTRIC_ATOL, UV_ATOL = 1e-5, 1e-5


@pytest.fixture
def api():
    return addon_part("api")


def cube_object(name, location, size=(1.0, 1.0, 1.0)):
    """A box of ``size`` centred at its origin (the object at ``location``); its box list, in its own space."""
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=location)
    obj = bpy.context.active_object
    obj.name = name
    obj.data.vertices.foreach_set("co", (np.array([v.co[:] for v in obj.data.vertices]) * size).ravel())
    half = np.asarray(size) / 2
    return obj, [(-half, half)]


def coloured(obj, colour):
    material = bpy.data.materials.new(f"{obj.name}_material")
    material.diffuse_color = colour
    obj.data.materials.append(material)
    return obj


def sources(count):
    """``count`` shapes with their boxes: an L prism (red), a cube (blue), a flat box (green), a small L (yellow)."""
    shapes = [(coloured(l_prism(), (1, 0, 0, 1)), [(np.array(lo, float), np.array(hi, float)) for lo, hi in L_BOXES])]
    cube, boxes = cube_object("Cube", (4, 0, 0))
    shapes.append((coloured(cube, (0, 0, 1, 1)), boxes))
    flat, boxes = cube_object("Flat", (8, 0, 0), (1.5, 0.5, 0.75))
    shapes.append((coloured(flat, (0, 1, 0, 1)), boxes))
    small = l_prism("SmallL")
    small.data.vertices.foreach_set("co", (np.array([v.co[:] for v in small.data.vertices]) * 0.5).ravel())
    small.location = (12, 0, 0)
    shapes.append((coloured(small, (1, 1, 0, 1)), [(0.5 * np.array(lo, float), 0.5 * np.array(hi, float))
                                                   for lo, hi in L_BOXES]))
    return shapes[:count]


def union_of_boxes(box_lists, w):
    """Exact volume of Σ wᵢ·shapeᵢ: the union over every choice of a box per shape of Σ wᵢ·box, by
    inclusion–exclusion (the intersection of boxes is a box)."""
    boxes = []
    for choice in itertools.product(*[b for wi, b in zip(w, box_lists) if wi > 0]):
        kept = [wi for wi in w if wi > 0]
        boxes.append((sum(wi * lo for wi, (lo, _) in zip(kept, choice)), sum(wi * hi for wi, (_, hi) in zip(kept,
                                                                                                          choice))))
    total = 0.0
    for r in range(1, len(boxes) + 1):
        for subset in itertools.combinations(boxes, r):
            lo, hi = np.max([b[0] for b in subset], axis=0), np.min([b[1] for b in subset], axis=0)
            total += (-1) ** (r + 1) * float(np.prod(np.clip(hi - lo, 0.0, None)))
    return total


def bernstein(k, t):
    return np.array([math.comb(k - 1, i) * t ** i * (1 - t) ** (k - 1 - i) for i in range(k)])


def drawn_triangles(obj, frame):
    """(corners (T,3,3) in world space, unit normals (T,3), material index (T,)) of the PIP as Blender draws it at
    ``frame`` (its evaluated mesh's loop triangles)."""
    bpy.context.scene.frame_set(frame)
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    mesh.calc_loop_triangles()
    matrix = np.array(obj.matrix_world)
    points = np.array([v.co[:] for v in mesh.vertices]) @ matrix[:3, :3].T + matrix[:3, 3]
    tris = np.array([t.vertices[:] for t in mesh.loop_triangles])
    materials = np.array([mesh.polygons[t.polygon_index].material_index for t in mesh.loop_triangles])
    evaluated.to_mesh_clear()
    corners = points[tris]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    area = np.linalg.norm(normals, axis=1)
    keep = area > 1e-9
    return corners[keep], normals[keep] / area[keep, None], materials[keep]


def assert_materials_are_the_drawn_pips(copy, obj, frame):
    """Every polygon of ``copy`` (away from slivers) has the material of a drawn PIP triangle in its plane that
    holds a point inside it (the centroid of one of its own loop triangles); the slots are the PIP's."""
    assert [m.name for m in copy.data.materials] == [m.name for m in obj.data.materials]
    corners, normals, materials = drawn_triangles(obj, frame)
    mesh = copy.data
    mesh.calc_loop_triangles()
    matrix = np.array(copy.matrix_world)
    points = np.array([v.co[:] for v in mesh.vertices]) @ matrix[:3, :3].T + matrix[:3, 3]
    first = {}
    for tri in mesh.loop_triangles:
        if tri.area > 1e-6:
            first.setdefault(tri.polygon_index, points[list(tri.vertices)].mean(axis=0))
    used = set()
    for index, point in first.items():
        polygon = mesh.polygons[index]
        normal = np.array((np.array(copy.matrix_world.to_3x3()) @ np.array(polygon.normal)))
        normal /= np.linalg.norm(normal)
        plane = np.abs(((point - corners[:, 0]) * normals).sum(axis=1)) < PLANE_ATOL
        facing = normals @ normal > 1 - 1e-6
        holds = plane & facing & inside_triangles(point, corners, normals)
        assert holds.any(), f"polygon {index} of the solid lies in no drawn PIP triangle"
        assert polygon.material_index in set(materials[holds]), f"polygon {index} has another material"
        used.add(polygon.material_index)
    return used


def inside_triangles(point, corners, normals):
    """(T,) whether ``point``, projected along each triangle's normal, lies in it (edges within PLANE_ATOL)."""
    inside = np.ones(len(corners), dtype=bool)
    for i in range(3):
        a, b = corners[:, i], corners[:, (i + 1) % 3]
        edge = b - a
        side = (np.cross(edge, point - a) * normals).sum(axis=1) / np.maximum(np.linalg.norm(edge, axis=1), 1e-300)
        inside &= side >= -PLANE_ATOL
    return inside


def check_applied(api, obj, frame, volume):
    """Apply at Frame at ``frame``: a closed manifold by Blender, with the reference ``volume``, the sources'
    materials, the PIP unchanged; returns the material slots its polygons use."""
    bpy.context.scene.frame_set(frame)
    before = state(obj)
    copy = api.apply_at_frame(obj, frame)
    after = state(obj)
    assert after.pop("meshes") == sorted(before.pop("meshes") + [copy.data.name]) and after == before
    manifold, boundary, got = edge_verdicts(copy)
    assert manifold and boundary == 0 and is_manifold_by_blender(copy)
    assert got == pytest.approx(volume, rel=VOLUME_RTOL)
    assert copy.data.shape_keys is None
    return assert_materials_are_the_drawn_pips(copy, obj, frame)


def union_of_hulls_volume(piece_lists, w):
    """Volume of Σ wᵢ·shapeᵢ for shapes given as convex pieces (world vertex arrays): the union over every choice
    of a piece per shape of hull(Σ wᵢ·piece) (Qhull), by Blender's exact Boolean union."""
    collection = bpy.data.collections.new("pieces")
    bpy.context.scene.collection.children.link(collection)
    hulls = []
    for j, choice in enumerate(itertools.product(*piece_lists)):
        sums = np.zeros((1, 3))
        for wi, piece in zip(w, choice):
            sums = (sums[:, None, :] + wi * piece[None, :, :]).reshape(-1, 3)
        hulls.append(hull_object(sums, f"hull{j}", collection))
    others = bpy.data.collections.new("others")
    for hull in hulls[1:]:
        others.objects.link(hull)
    boolean = hulls[0].modifiers.new("Union", 'BOOLEAN')
    boolean.operation, boolean.solver, boolean.operand_type = 'UNION', 'EXACT', 'COLLECTION'
    boolean.collection = others
    manifold, boundary, volume = edge_verdicts(hulls[0], modifiers=True)
    assert manifold and boundary == 0, "the reference union is not closed"
    for hull in hulls:
        bpy.data.objects.remove(hull)
    return volume


def box_corners(lo, hi, location):
    return np.array([[(lo, hi)[i][0], (lo, hi)[j][1], (lo, hi)[k][2]] for i in (0, 1) for j in (0, 1)
                     for k in (0, 1)]) + np.asarray(location)


@pytest.mark.parametrize("frame", [31, 51])
def test_bezier_pip_of_three_shapes(api, scene, frame):
    shapes = sources(3)
    obj = api.create_bezier_pip([s for s, _ in shapes])
    assert not obj.pip.stat_exact and not api.apply_keeps_inner_faces(obj)
    w = bernstein(3, (frame - 1) / 100)
    check_applied(api, obj, frame, union_of_boxes([b for _, b in shapes], w))


def test_bezier_pip_with_an_octahedron_has_each_sources_material(api, scene):
    """L prism, cube and an octahedron (faces parallel to none of theirs): faces from several sources, each with
    its own material; the volume is the Boolean union of the hulls of the pieces' weighted sums."""
    (l_obj, l_boxes), (cube, cube_boxes) = sources(2)
    octa = coloured(octahedron("Octa", 0.6), (0, 1, 0, 1))
    octa.location = (8, 0, 0)
    bpy.context.view_layer.update()
    pieces = [[box_corners(lo, hi, l_obj.location) for lo, hi in l_boxes],
              [box_corners(lo, hi, cube.location) for lo, hi in cube_boxes],
              [np.array([v.co[:] for v in octa.data.vertices]) + np.asarray(octa.location)]]
    uv_layer = octa.data.uv_layers.new(name="UVMap")
    for loop in octa.data.loops:  # affine in the position, so any tessellation interpolates the same UVs
        x, y, z = octa.data.vertices[loop.vertex_index].co
        uv_layer.data[loop.index].uv = (0.5 + 0.7 * x - 0.2 * y, 0.5 + 0.3 * y + 0.6 * z)
    obj = api.create_bezier_pip([l_obj, cube, octa])
    w = bernstein(3, 0.4)
    used = check_applied(api, obj, 41, union_of_hulls_volume(pieces, w))
    # the octahedron's faces and the L's (the cube's are parallel to the L's, coplanar in the sum: either's)
    octa_slot = obj.data.materials.find(octa.data.materials[0].name)
    assert len(used) >= 2 and octa_slot in used
    assert uvs_fit_the_drawn_pip(bpy.data.objects[f"{obj.name}_frame_41"], obj, 41, octa_slot) > 4


def uvs_fit_the_drawn_pip(copy, obj, frame, slot):
    """How many polygons of material ``slot`` of ``copy`` have at every corner the UV that a drawn PIP triangle
    of that material holding the corner interpolates there (Blender's own tessellation of the PIP at ``frame``);
    asserts that every such polygon does."""
    bpy.context.scene.frame_set(frame)
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    pip_mesh = evaluated.to_mesh()
    pip_mesh.calc_loop_triangles()
    tris = [([Vector(pip_mesh.vertices[v].co) for v in tri.vertices],
             [Vector(pip_mesh.uv_layers["UVMap"].data[loop].uv) for loop in tri.loops])
            for tri in pip_mesh.loop_triangles if pip_mesh.polygons[tri.polygon_index].material_index == slot]
    evaluated.to_mesh_clear()
    mesh, checked = copy.data, 0
    for polygon in mesh.polygons:
        if polygon.material_index != slot or polygon.area < SLIVER_AREA:
            continue
        for loop in polygon.loop_indices:
            point = Vector(mesh.vertices[mesh.loops[loop].vertex_index].co)
            assert fits(tris, polygon.normal, point, Vector(mesh.uv_layers["UVMap"].data[loop].uv)), \
                f"corner {loop} of polygon {polygon.index} has other UVs than the PIP there"
        checked += 1
    return checked


def fits(tris, normal, point, got):
    """Whether a triangle of ``tris`` facing ``normal`` holds ``point`` and interpolates the UV ``got`` there."""
    for (p, q, r), uvs in tris:
        n = (q - p).cross(r - p)
        if n.length == 0 or n.normalized().dot(normal) < 0.9999 or abs((point - p).dot(n.normalized())) > PLANE_ATOL:
            continue
        w = barycentric(point, p, q, r)
        if min(w) > -BARYCENTRIC_ATOL and (w[0] * uvs[0] + w[1] * uvs[1] + w[2] * uvs[2] - got).length < UV_ATOL:
            return True
    return False


def test_patch(api, scene):
    shapes = sources(4)
    objects = [s for s, _ in shapes]
    obj = api.create_patch([[objects[0], objects[1]], [objects[2], objects[3]]])
    assert not obj.pip.stat_exact
    u, v = 0.3, 0.6  # u and v are keyframed 0 → 1: a key of each at the frame puts them there
    frame = 41
    for name, value in (("u", u), ("v", v)):
        obj[name] = value
        obj.keyframe_insert(f'["{name}"]', frame=frame)
    w = np.array([(1 - u) * (1 - v), (1 - u) * v, u * (1 - v), u * v])  # the patch corners' bilinear weights
    check_applied(api, obj, frame, union_of_boxes([b for _, b in shapes], w))


@pytest.mark.parametrize("frame, s", [(26, 0.5), (76, 1.5)])
def test_sequence_of_three_shapes(api, scene, frame, s):
    shapes = sources(3)
    obj = api.create_sequence([x for x, _ in shapes], frames=[1, 51, 101])
    assert not obj.pip.stat_exact
    w = np.maximum(0.0, 1.0 - np.abs(s - np.arange(3)))
    check_applied(api, obj, frame, union_of_boxes([b for _, b in shapes], w))


def test_the_operator_reports_the_exact_solid(api, scene, capfd):
    shapes = sources(3)
    obj = api.create_bezier_pip([s for s, _ in shapes])
    bpy.context.view_layer.objects.active = obj
    scene.frame_set(41)
    assert bpy.ops.pip.apply_at_frame('EXEC_DEFAULT') == {'FINISHED'}
    assert f"Info: Made '{obj.name}_frame_41', the exact solid" in capfd.readouterr().out
    assert edge_verdicts(bpy.data.objects[f"{obj.name}_frame_41"])[:2] == (True, 0)


def test_a_failed_step_is_reported_with_the_kind_and_the_parameters(api, scene, monkeypatch):
    def fails(*args, **kwargs):
        raise addon_part("core.interpolate").native().GeometryError("the pieces do not close (mocked)")

    monkeypatch.setattr(addon_part("core.exact_solid"), "fold_pair_sums", fails)
    shapes = sources(3)
    obj = api.create_bezier_pip([s for s, _ in shapes])
    count = len(bpy.data.objects)
    with pytest.raises(api.PipError, match=r"at frame 41 \(Bézier PIP, t = 0\.4\): the pieces do not close"):
        api.apply_at_frame(obj, 41)
    assert len(bpy.data.objects) == count


def test_an_animation_render_draws_the_bezier_pips_exact_solid(api, scene):
    shapes = sources(3)
    obj = api.create_bezier_pip([s for s, _ in shapes])
    frames, before = rendered_solids(obj, scene)
    for record in frames:
        w = bernstein(3, (record["frame"] - 1) / 100)
        assert record["volume"] == pytest.approx(union_of_boxes([b for _, b in shapes], w), rel=VOLUME_RTOL)
    assert state(obj) == before
