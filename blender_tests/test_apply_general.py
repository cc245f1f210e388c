"""Apply PIP at Frame on a non-convex PIP (#12): the exact solid, cut from the PIP's faces by the kernel.

References are not the add-on's: Blender's own verdicts (bmesh is_manifold and is_boundary, calc_volume, Select
Non Manifold, a Solidify modifier), the sources' meshes at the ends, Blender's tessellation of the PIP for UVs
inside its faces, and for the volume of C(t) the union of the convex pieces of the sum: a Blender torus is the
union of its ring segments (each the convex hull of two neighbouring minor rings), so C(t) =
∪ᵢ hull((1-t)·segmentᵢ ⊕ t·cube) (Qhull), whose volume is that of Blender's exact Boolean union of those hulls.

The pairs are a 12 × 8 torus (no flat ring) and an axis-aligned cube at t = 0.5, a 12 × 7 torus and a smaller
cube off its centre at three t, and two 6 × 4 tori, one turned: float32 data, which the kernel closes in its
exact pass. A solid the kernel cannot close is reported (test_a_failed_solid_is_reported).
"""
import bmesh
import bpy
import numpy as np
import pytest
from mathutils import Vector
from scipy.spatial import ConvexHull

from helpers import addon_part, signed_volume, world_mesh
from test_apply_at_frame import is_manifold_by_blender
from test_cancel import state

#: Blender stores float32 coordinates: the solid's vertices and the Boolean's move by ~6e-8 of the size, which
#: moves a volume by a few 1e-7 relative at most (the roundings mostly cancel).
VOLUME_RTOL = 1e-6
UV_ATOL = 1e-5  # float32 UVs, interpolated from float32 positions of size ~1
NORMAL_ATOL = 5e-4  # custom normals are stored as two 16-bit angles (test_apply_at_frame.py)
MIDDLE = 51  # t = 0.5 over frames 1..101
#: The solid has strips 1e-8 wide where float32 rounding tilts rings of the torus that are level in exact
#: arithmetic (and the PIP's faces there have no area Blender can take a normal of): the UV test leaves out
#: polygons under this area (a real face of this pair is above 1e-4).
SLIVER_AREA = 1e-7


@pytest.fixture
def api():
    return addon_part("api")


@pytest.fixture
def torus_cube(empty_scene):
    """(torus A 12 × 8, cube B of side 1 at the origin, the general PIP of them), frames 1..101; A and B each
    have a material and Blender's UV map."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    bpy.ops.mesh.primitive_torus_add(major_segments=12, minor_segments=8, major_radius=1.0, minor_radius=0.35)
    a = bpy.context.active_object
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    b = bpy.context.active_object
    red_and_blue(a, b)
    world = world_mesh(a)[0], world_mesh(b)[0]
    obj = addon_part("api").create_pip(a, b, method="general")
    assert not obj.pip.stat_exact
    return a, b, obj, world


def red_and_blue(a, b):
    """A red material on a, a blue one on b."""
    for obj, colour in ((a, (1, 0, 0, 1)), (b, (0, 0, 1, 1))):
        material = bpy.data.materials.new(f"{obj.name}_material")
        material.diffuse_color = colour
        obj.data.materials.append(material)


def l_prism(name="L"):
    """An L-shaped prism (the union of the boxes L_BOXES), coordinates float32 holds exactly."""
    outline = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
    vertices = [(x, y, 0.0) for x, y in outline] + [(x, y, 1.0) for x, y in outline]
    sides = [(k, (k + 1) % 6, (k + 1) % 6 + 6, k + 6) for k in range(6)]
    faces = [tuple(range(5, -1, -1)), tuple(range(6, 12))] + sides
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(vertices, [], faces)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


L_BOXES = [((0, 0, 0), (2, 1, 1)), ((0, 0, 0), (1, 2, 1))]


def test_l_prism_solid_is_closed_with_the_union_of_boxes_volume(api, empty_scene):
    """(1-t)·L ⊕ t·cube is the union of the boxes (1-t)·Lᵢ ⊕ t·cube: inclusion–exclusion gives its volume."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    a = l_prism()
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    obj = api.create_pip(a, bpy.context.active_object, method="general")
    assert not obj.pip.stat_exact
    copy = api.apply_at_frame(obj, MIDDLE)
    manifold, boundary, volume = edge_verdicts(copy)
    assert manifold and boundary == 0 and is_manifold_by_blender(copy)
    boxes = [(0.5 * np.array(lo) - 0.25, 0.5 * np.array(hi) + 0.25) for lo, hi in L_BOXES]
    overlap = np.prod(np.minimum(boxes[0][1], boxes[1][1]) - np.maximum(boxes[0][0], boxes[1][0]))
    assert volume == pytest.approx(sum(np.prod(hi - lo) for lo, hi in boxes) - overlap, rel=VOLUME_RTOL)
    copy.modifiers.new("Solidify", 'SOLIDIFY').thickness = 0.02
    assert edge_verdicts(copy, modifiers=True)[:2] == (True, 0)


def edge_verdicts(obj, modifiers=False):
    """(all edges manifold, boundary edge count, signed volume) by bmesh, of the mesh or its evaluated form."""
    shell = bmesh.new()
    if modifiers:
        shell.from_object(obj, bpy.context.evaluated_depsgraph_get())
    else:
        shell.from_mesh(obj.data)
    shell.transform(obj.matrix_world)
    verdict = (all(e.is_manifold for e in shell.edges), sum(e.is_boundary for e in shell.edges),
               shell.calc_volume(signed=True))
    shell.free()
    return verdict


def hull_object(points, name, collection):
    """A mesh object of the convex hull of ``points`` (Qhull), faces wound outward, linked to ``collection``."""
    hull = ConvexHull(points)
    faces = []
    for simplex, plane in zip(hull.simplices, hull.equations):
        p = points[simplex]
        faces.append(simplex if np.cross(p[1] - p[0], p[2] - p[0]) @ plane[:3] > 0 else simplex[::-1])
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(v) for v in points], [], [tuple(int(i) for i in f) for f in faces])
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    return obj


def ring_segments(torus_vertices, major, local=None):
    """A Blender torus's ring segments (each the vertices of two neighbouring minor rings, a convex piece), told
    apart by the angle about the torus's own axis (``local``: its vertices in object space, if turned)."""
    own = torus_vertices if local is None else local
    ring = np.round(np.arctan2(own[:, 1], own[:, 0]) / (2 * np.pi / major)).astype(int) % major
    return [torus_vertices[(ring == i) | (ring == (i + 1) % major)] for i in range(major)]


def union_of_pieces_volume(torus_vertices, cube_vertices, t, major=12, b_pieces=None):
    """Volume of ∪ᵢⱼ hull((1-t)·segmentᵢ ⊕ t·Bⱼ) by Blender's exact Boolean union (Qhull's hulls); B is the cube
    (one piece) unless ``b_pieces`` are given."""
    scene = bpy.context.scene
    pieces = bpy.data.collections.new("pieces")
    scene.collection.children.link(pieces)
    hulls = []
    for i, segment in enumerate(ring_segments(torus_vertices, major)):
        for j, other in enumerate(b_pieces or [cube_vertices]):
            sums = ((1 - t) * segment[:, None, :] + t * other[None, :, :]).reshape(-1, 3)
            hulls.append(hull_object(sums, f"piece{i}_{j}", pieces))
    first = hulls[0]
    others = bpy.data.collections.new("others")
    for hull in hulls[1:]:
        others.objects.link(hull)
    boolean = first.modifiers.new("Union", 'BOOLEAN')
    boolean.operation, boolean.solver, boolean.operand_type = 'UNION', 'EXACT', 'COLLECTION'
    boolean.collection = others
    manifold, boundary, volume = edge_verdicts(first, modifiers=True)
    assert manifold and boundary == 0, "the reference union is not closed"
    for hull in hulls:
        bpy.data.objects.remove(hull)
    return volume


def test_the_solid_is_closed_and_has_the_volume_of_the_union_of_pieces(api, torus_cube):
    a, b, obj, (torus, cube) = torus_cube
    copy = api.apply_at_frame(obj, MIDDLE)
    assert copy.data.shape_keys is None and copy.animation_data is None
    manifold, boundary, volume = edge_verdicts(copy)
    assert manifold and boundary == 0
    assert is_manifold_by_blender(copy)
    assert volume == pytest.approx(union_of_pieces_volume(torus, cube, 0.5), rel=VOLUME_RTOL)
    # the solid is not the superset: that one's volume counts the inner faces' shells
    assert len(copy.data.polygons) != len(obj.data.polygons) or volume != pytest.approx(
        signed_volume(*world_mesh(obj)), rel=1e-3)


def test_materials_and_uvs_are_the_pips(api, torus_cube):
    """Both materials, each on the faces whose PIP face has it; each polygon from the cube lies in one PIP
    polygon whose UVs, as Blender interpolates them on its own tessellation of the PIP at that frame, are the
    polygon's at every corner (cut points too). The cube's UVs are affine on each face, so any tessellation gives
    the same; the torus' quads are not, see looks.of_pieces. Several PIP faces may hold a point (coplanar faces
    overlap in the superset), so the test asks for one that fits the whole polygon."""
    a, b, obj, _ = torus_cube
    copy = api.apply_at_frame(obj, MIDDLE)
    assert [m.name for m in copy.data.materials] == [m.name for m in obj.data.materials]
    assert {p.material_index for p in copy.data.polygons} == {p.material_index for p in obj.data.polygons}
    bpy.context.scene.frame_set(MIDDLE)
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    pip_mesh = evaluated.to_mesh()
    pip_mesh.calc_loop_triangles()
    cube_slot = obj.data.materials.find(b.data.materials[0].name)
    by_polygon = {}
    for tri in pip_mesh.loop_triangles:
        if pip_mesh.polygons[tri.polygon_index].material_index == cube_slot:
            corners = [Vector(pip_mesh.vertices[v].co) for v in tri.vertices]
            uvs = [Vector(pip_mesh.uv_layers.active.data[loop].uv) for loop in tri.loops]
            by_polygon.setdefault(tri.polygon_index, []).append((corners, uvs))
    uv = copy.data.uv_layers.active.data
    checked = 0
    for polygon in copy.data.polygons:
        if polygon.material_index != cube_slot or polygon.area < SLIVER_AREA:
            continue
        corners = [(Vector(copy.data.vertices[copy.data.loops[loop].vertex_index].co), Vector(uv[loop].uv))
                   for loop in polygon.loop_indices]
        fits = [i for i, tris in by_polygon.items()
                if all(uv_fits(tris, polygon.normal, point, got) for point, got in corners)]
        assert fits, f"no PIP polygon has the UVs of polygon {polygon.index} of the solid"
        checked += 1
    evaluated.to_mesh_clear()
    assert checked > 20


def uv_fits(tris, normal, point, got):
    """Whether a triangle of ``tris`` facing ``normal`` holds ``point`` and interpolates the UV ``got`` there."""
    for (p, q, r), uvs in tris:
        n = (q - p).cross(r - p)
        if n.length == 0 or n.normalized().dot(normal) < 0.9999 or abs((point - p).dot(n.normalized())) > 1e-5:
            continue
        w = barycentric(point, p, q, r)
        if min(w) > -1e-6 and (w[0] * uvs[0] + w[1] * uvs[1] + w[2] * uvs[2] - got).length < UV_ATOL:
            return True
    return False


def barycentric(x, p, q, r):
    """Signed barycentric coordinates of x (in the plane of p q r) in that triangle."""
    n = (q - p).cross(r - p)
    total = n.dot(n)
    return ((q - x).cross(r - x).dot(n) / total, (r - x).cross(p - x).dot(n) / total,
            (p - x).cross(q - x).dot(n) / total)


def test_smooth_normals_are_the_pips(api, empty_scene):
    """A smooth torus: each corner of the solid at a corner of a PIP polygon that holds it (same plane, facing the
    same way) has that PIP corner's normal as Blender evaluates the PIP at that frame; several PIP polygons may
    hold it (coplanar faces overlap), so the test asks for one that fits every such corner of the polygon.
    Blender stores a custom normal relative to the edges of the corner's fan and cannot decode it beside an edge
    of length 0, which the exact solid of float32 shapes has (1e-8 strips where rounding tilted the torus' level
    rings) unless the add-on welds them (core.exact_solid.welded_as_stored): without the weld 4 % of the corners
    come out with other normals and this test fails."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    bpy.ops.mesh.primitive_torus_add(major_segments=12, minor_segments=8, major_radius=1.0, minor_radius=0.35)
    a = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    obj = api.create_pip(a, bpy.context.active_object, method="general")
    copy = api.apply_at_frame(obj, MIDDLE)
    compat = addon_part("compat")
    empty_scene.frame_set(MIDDLE)
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    pip_mesh = evaluated.to_mesh()
    pip_normals = compat.corner_normals(pip_mesh)
    pip_polygons = [(Vector(p.normal), [(Vector(pip_mesh.vertices[pip_mesh.loops[k].vertex_index].co),
                                         Vector(pip_normals[k])) for k in p.loop_indices]) for p in pip_mesh.polygons]
    evaluated.to_mesh_clear()
    normals = compat.corner_normals(copy.data)
    checked = 0
    for polygon in copy.data.polygons:
        if polygon.area < SLIVER_AREA or not polygon.use_smooth:
            continue
        corners = [(Vector(copy.data.vertices[copy.data.loops[k].vertex_index].co), Vector(normals[k]))
                   for k in polygon.loop_indices]
        fits = []
        for normal, pip_corners in pip_polygons:
            if normal.dot(polygon.normal) < 0.9999 or abs((corners[0][0] - pip_corners[0][0]).dot(normal)) > 1e-5:
                continue
            pairs = [(n, m) for x, n in corners for y, m in pip_corners if (x - y).length < 1e-6]
            if pairs:
                fits.append(all((n - m).length < NORMAL_ATOL for n, m in pairs))
        if fits:
            assert any(fits), f"polygon {polygon.index} of the solid has normals no PIP polygon has"
            checked += 1
    assert checked > 20


def test_solidify_on_the_solid_is_closed(api, torus_cube):
    copy = api.apply_at_frame(torus_cube[2], MIDDLE)
    solidify = copy.modifiers.new("Solidify", 'SOLIDIFY')
    solidify.thickness = 0.02
    manifold, boundary, _ = edge_verdicts(copy, modifiers=True)
    assert manifold and boundary == 0


@pytest.mark.parametrize("frame, end", [(1, 0), (101, 1)])
def test_the_ends_are_the_sources(api, torus_cube, frame, end):
    """t = 0 and 1 are the sources themselves, rebuilt from the PIP's own faces (no kernel call)."""
    a, b, obj, _ = torus_cube
    source = (a, b)[end]
    copy = api.apply_at_frame(obj, frame)
    assert (len(copy.data.vertices), len(copy.data.polygons)) == (len(source.data.vertices),
                                                                  len(source.data.polygons))
    assert is_manifold_by_blender(copy)
    assert signed_volume(*world_mesh(copy)) == pytest.approx(signed_volume(*world_mesh(source)), rel=VOLUME_RTOL)
    want = {tuple(np.round(v, 5)) for v in world_mesh(source)[0]}
    assert {tuple(np.round(v, 5)) for v in world_mesh(copy)[0]} == want


def test_cancelled_by_a_token_or_the_progress_callback_changes_nothing(api, torus_cube):
    interpolate = addon_part("core.interpolate")
    obj = torus_cube[2]
    bpy.context.scene.frame_set(30)
    before = state()
    token = interpolate.native().CancelToken()
    token.cancel()
    with interpolate.monitored(cancel=token), pytest.raises(interpolate.native().Cancelled):
        api.apply_at_frame(obj, MIDDLE)
    assert state() == before and bpy.context.scene.frame_current == 30
    calls = []
    with interpolate.monitored(progress=lambda pieces: calls.append(pieces) or False):
        with pytest.raises(interpolate.native().Cancelled):
            api.apply_at_frame(obj, MIDDLE)
    assert calls, "the kernel reported no progress: the callback's cancel was not tested"
    assert state() == before and bpy.context.scene.frame_current == 30


def test_worker_thread_cancelled_changes_nothing_and_its_result_is_the_solid(api, torus_cube):
    """The operator's modal path without the event loop (as Esc does it): capture, worker thread, replay."""
    objects = addon_part("objects")
    obj = torus_cube[2]
    before = state()
    for cancel in (True, False):
        capture = objects.Capture()
        with objects.builds_run_by(capture), pytest.raises(objects.Deferred):
            api.apply_at_frame(obj, MIDDLE)
        assert state() == before
        job = objects.BuildThread(capture.build)
        if cancel:
            job.token.cancel()
        job._thread.join()
        if cancel:
            assert isinstance(job.error, addon_part("core.interpolate").native().Cancelled)
            assert state() == before
    assert job.error is None and job.units > 0
    with objects.builds_run_by(objects.Replay(job.result)):
        copy = api.apply_at_frame(obj, MIDDLE)
    manifold, boundary, _ = edge_verdicts(copy)
    assert manifold and boundary == 0


@pytest.mark.parametrize("frame", [26, 51, 81])
def test_torus_with_odd_rings_and_an_off_centre_cube(api, empty_scene, frame):
    """A 12 × 7 torus ⊕ a cube of side 0.6 at (0.2, -0.1, 0.15): cut points of the exact pass 1e-17 apart on one
    edge were put in the wrong order when joining (the double distances tie), which left 5 edges open at every t
    (GeometryError before)."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    bpy.ops.mesh.primitive_torus_add(major_segments=12, minor_segments=7, major_radius=1.0, minor_radius=0.35)
    a = bpy.context.active_object
    bpy.ops.mesh.primitive_cube_add(size=0.6, location=(0.2, -0.1, 0.15))
    b = bpy.context.active_object
    obj = api.create_pip(a, b, method="general")
    copy = api.apply_at_frame(obj, frame)
    manifold, boundary, volume = edge_verdicts(copy)
    assert manifold and boundary == 0 and is_manifold_by_blender(copy)
    t = (frame - 1) / 100
    assert volume == pytest.approx(union_of_pieces_volume(world_mesh(a)[0], world_mesh(b)[0], t), rel=VOLUME_RTOL)


def test_two_float32_tori_give_a_closed_solid_with_the_union_of_pieces_volume(api, empty_scene):
    """Blender's float32 tori, one turned: their quads are bent by ~1e-8 and the general method's superset misses
    the exact sum's thin strips there; the kernel's second, exact pass remakes those faces (pipcore near sums) and
    the solid closes (GeometryError before)."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    bpy.ops.mesh.primitive_torus_add(major_segments=6, minor_segments=4, major_radius=1.0, minor_radius=0.35)
    a = bpy.context.active_object
    bpy.ops.mesh.primitive_torus_add(major_segments=6, minor_segments=4, major_radius=0.5, minor_radius=0.2,
                                     location=(0.3, -0.2, 0.1), rotation=(0.7, 0.3, 0.2))
    b = bpy.context.active_object
    obj = api.create_pip(a, b, method="general")
    copy = api.apply_at_frame(obj, MIDDLE)
    manifold, boundary, volume = edge_verdicts(copy)
    assert manifold and boundary == 0 and is_manifold_by_blender(copy)
    b_world = world_mesh(b)[0]
    b_local = np.array([tuple(v.co) for v in b.data.vertices], dtype=np.float64)
    reference = union_of_pieces_volume(world_mesh(a)[0], None, 0.5, major=6,
                                       b_pieces=ring_segments(b_world, 6, local=b_local))
    assert volume == pytest.approx(reference, rel=VOLUME_RTOL)
    copy.modifiers.new("Solidify", 'SOLIDIFY').thickness = 0.02
    assert edge_verdicts(copy, modifiers=True)[:2] == (True, 0)


def test_a_failed_solid_is_reported(api, torus_cube, monkeypatch, capfd):
    """The kernel's GeometryError: the operator reports it with the PIP's name and the frame; nothing is made."""
    exact_solid = addon_part("core.exact_solid")

    def fails(*args, **kwargs):
        raise addon_part("core.interpolate").native().GeometryError("the exact solid's pieces do not close")

    monkeypatch.setattr(exact_solid, "general_solid", fails)
    obj = torus_cube[2]
    bpy.context.view_layer.objects.active = obj
    bpy.context.scene.frame_set(40)
    before = state()
    with pytest.raises(RuntimeError, match="exact solid of 'PIP_Torus_Cube' at frame 40"):
        bpy.ops.pip.apply_at_frame('EXEC_DEFAULT')
    assert state() == before


def test_operator_reports_the_solid(api, torus_cube, capfd):
    obj = torus_cube[2]
    bpy.context.view_layer.objects.active = obj
    bpy.context.scene.frame_set(MIDDLE)
    assert bpy.ops.pip.apply_at_frame('EXEC_DEFAULT') == {'FINISHED'}
    assert "Info: Made 'PIP_Torus_Cube_frame_51', the exact solid" in capfd.readouterr().out
    assert edge_verdicts(bpy.data.objects["PIP_Torus_Cube_frame_51"])[:2] == (True, 0)


#: A triangle whose largest angle is within this of 180° has its three corners on one line up to float32: no area.
CAP_ANGLE = 1e-4


def caps(mesh):
    """How many of Blender's own triangles of ``mesh`` (loop_triangles) have no area by CAP_ANGLE."""
    mesh.calc_loop_triangles()
    points = np.array([v.co for v in mesh.vertices], dtype=np.float64)
    corners = points[np.array([t.vertices[:] for t in mesh.loop_triangles])]  # (T, 3, 3)
    sides = np.roll(corners, -1, axis=1) - corners
    lengths = np.linalg.norm(sides, axis=2)
    cosines = -np.sum(sides * np.roll(sides, 1, axis=1), axis=2) / np.maximum(lengths * np.roll(lengths, 1, axis=1),
                                                                                1e-300)
    largest = np.arccos(np.clip(cosines, -1.0, 1.0)).max(axis=1)
    return int((largest > np.pi - CAP_ANGLE).sum())


def test_blenders_tessellation_of_the_solid_has_no_zero_area_triangles(api, empty_scene):
    """examples/xray_exact.py's pair: a smooth 24 × 12 torus into a flat cube at t = ½. The solid's flat faces keep
    corners on their straight sides (where a neighbour's vertex is, so the mesh is closed); Blender's tessellation
    of such n-gons made 398 triangles of no area among 2,298, which Workbench X-ray drew as a 5 × 5 px black spot
    (a NaN under the anti-aliasing filter) near the flat top in xray_exact's scene with an 85 mm lens. The add-on
    cuts those faces into convex pieces without straight corners (pipcore.convex_pieces): the solid stays closed
    with the union of pieces' volume."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    bpy.ops.mesh.primitive_torus_add(major_segments=24, minor_segments=12, major_radius=1.0, minor_radius=0.3)
    torus = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    bpy.ops.mesh.primitive_cube_add(size=0.7, rotation=(0.0, 0.0, 0.4))
    bpy.ops.object.transform_apply(location=False, rotation=True, scale=True)
    cube = bpy.context.active_object
    world = world_mesh(torus)[0], world_mesh(cube)[0]
    obj = api.create_pip(torus, cube, method="general")
    copy = api.apply_at_frame(obj, MIDDLE)
    assert caps(copy.data) == 0
    manifold, boundary, volume = edge_verdicts(copy)
    assert manifold and boundary == 0
    assert volume == pytest.approx(union_of_pieces_volume(*world, 0.5, major=24), rel=VOLUME_RTOL)
