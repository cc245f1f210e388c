"""Apply PIP at Frame (#12): the exact solid of a convex PIP at a frame, through the API and the operator.

References are Blender's and scipy's, not the add-on's: Blender's Select Non Manifold and its Solidify
modifier, scipy hulls of the sources' world vertices at t, the sources' own corner normals and UVs at the
ends. A non-convex Bézier PIP gives its exact solid too (test_apply_kshape.py; a plain one: test_apply_general.py).
"""
import bpy
import bmesh
import numpy as np
import pytest

from helpers import add_primitive, addon_part, hull_of_sums, signed_volume, world_mesh

VOLUME_RTOL = 1e-6  # float32 storage and mixing of shape keys (test_geometry's module docstring)
#: Blender stores custom normals as two 16-bit angles: a decoded normal is within about 1e-4 of the one set
#: (test_looks measures 2.5e-4 at most); 5e-4 leaves a margin and is far below a faceting error (0.1 and more).
NORMAL_ATOL = 5e-4
UV_ATOL = 1e-6  # UVs are copied float32 values


@pytest.fixture
def api():
    return addon_part("api")


@pytest.fixture
def smooth_pair(empty_scene):
    """A smooth UV sphere with a UV map and a red material, into a rotated cube with a blue one; frames 1..101."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    a = add_primitive("uvsphere", "A", location=(-1, 0, 0))
    a.data.polygons.foreach_set("use_smooth", [True] * len(a.data.polygons))
    b = add_primitive("cube", "B", location=(2, 0, 0.5), rotation=(0.3, 0.2, 0.1), scale=(1.0, 0.7, 1.2))
    for obj, colour in ((a, (1, 0, 0, 1)), (b, (0, 0, 1, 1))):
        material = bpy.data.materials.new(f"{obj.name}_material")
        material.diffuse_color = colour
        obj.data.materials.append(material)
    return a, b


def t_of(frame):
    return (frame - 1) / 100.0


def world_vertices(obj):
    return world_mesh(obj)[0]


def is_manifold_by_blender(obj):
    """Blender's own verdict: Select Non Manifold in Edit Mode selects nothing."""
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_mode(type='VERT')
    bpy.ops.mesh.select_all(action='DESELECT')
    bpy.ops.mesh.select_non_manifold()
    selected = sum(v.select for v in bmesh.from_edit_mesh(obj.data).verts)
    bpy.ops.object.mode_set(mode='OBJECT')
    return selected == 0


@pytest.mark.parametrize("frame", [1, 26, 51, 101])
def test_exact_solid_of_a_convex_pip(api, smooth_pair, empty_scene, frame):
    a, b = smooth_pair
    hull = hull_of_sums(world_vertices(a), world_vertices(b), t_of(frame))  # before the PIP hides them
    obj = api.create_pip(a, b)
    assert not api.apply_keeps_inner_faces(obj)
    copy = api.apply_at_frame(obj, frame)
    assert copy.data.shape_keys is None and copy.animation_data is None
    assert is_manifold_by_blender(copy)
    vertices, polygons = world_mesh(copy)
    assert signed_volume(vertices, polygons) == pytest.approx(hull.volume, rel=VOLUME_RTOL)
    assert len(vertices) == len(hull.vertices)  # every vertex is a corner of the hull, once
    if frame in (1, 101):  # the ends are the sources themselves
        source = a if frame == 1 else b
        assert (len(copy.data.vertices), len(copy.data.polygons)) == (len(source.data.vertices),
                                                                      len(source.data.polygons))


def test_solidify_works_on_the_solid(api, smooth_pair, empty_scene):
    """Solidify on a closed manifold makes an inner shell and no rim: twice the vertices and faces, manifold."""
    obj = api.create_pip(*smooth_pair)
    copy = api.apply_at_frame(obj, 1)  # t = 0: the face strips of B's features have collapsed there
    solidify = copy.modifiers.new("Solidify", 'SOLIDIFY')
    solidify.thickness = 0.05
    evaluated = copy.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    counts = len(mesh.vertices), len(mesh.polygons)
    shell = bmesh.new()
    shell.from_mesh(mesh)
    evaluated.to_mesh_clear()
    assert counts == (2 * len(copy.data.vertices), 2 * len(copy.data.polygons))
    assert all(edge.is_manifold for edge in shell.edges)
    shell.free()


def corner_looks(obj):
    """(world position, polygon normal, corner normal, uv, material name) of every corner of obj's mesh."""
    bpy.context.view_layer.update()  # matrix_world follows a scale set after the primitive was added
    mesh = obj.data
    matrix = np.array(obj.matrix_world)
    rotation = matrix[:3, :3]
    normals = addon_part("compat").corner_normals(mesh).astype(np.float64) @ np.linalg.inv(rotation)
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    uv = np.array([d.uv[:] for d in mesh.uv_layers.active.data]) if mesh.uv_layers.active else None
    rows = []
    for polygon in mesh.polygons:
        face_normal = np.array(polygon.normal) @ np.linalg.inv(rotation)
        for loop in polygon.loop_indices:
            vertex = mesh.vertices[mesh.loops[loop].vertex_index].co
            rows.append((matrix[:3, :3] @ np.array(vertex) + matrix[:3, 3], face_normal / np.linalg.norm(face_normal),
                         normals[loop], None if uv is None else uv[loop],
                         mesh.materials[polygon.material_index].name))
    return rows


def test_looks_at_the_ends_are_the_sources(api, smooth_pair, empty_scene):
    """At the first frame the solid is A: each corner has A's corner normal (smooth), UV and material at the
    same place, on the polygon facing the same way; at the last it is B with B's material."""
    a, b = smooth_pair
    want = {0: corner_looks(a), 1: corner_looks(b)}
    obj = api.create_pip(a, b)
    for frame, end in ((1, 0), (101, 1)):
        got = corner_looks(api.apply_at_frame(obj, frame))
        assert len(got) == len(want[end])
        for position, face_normal, normal, uv, material in got:
            match = [w for w in want[end] if np.linalg.norm(w[0] - position) < 1e-5 and w[1] @ face_normal > 0.9999]
            assert len(match) == 1, f"no corner of the source at {position}"
            assert np.linalg.norm(match[0][2] - normal) < NORMAL_ATOL
            assert material == match[0][4]
            if end == 0:
                assert np.abs(match[0][3] - uv).max() < UV_ATOL


def test_middle_keeps_the_pips_looks(api, smooth_pair, empty_scene):
    """At a middle frame no face has collapsed: the solid is the PIP's mesh, corner for corner, with its normals."""
    obj = api.create_pip(*smooth_pair)
    empty_scene.frame_set(51)
    copy = api.apply_at_frame(obj, 51)
    pip_mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    pip_normals = addon_part("compat").corner_normals(pip_mesh)
    pip_corners = sorted((tuple(np.round(pip_mesh.vertices[loop.vertex_index].co, 5)), tuple(pip_normals[i]))
                         for i, loop in enumerate(pip_mesh.loops))
    obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh_clear()
    normals = addon_part("compat").corner_normals(copy.data)
    corners = sorted((tuple(np.round(copy.data.vertices[loop.vertex_index].co, 5)), tuple(normals[i]))
                     for i, loop in enumerate(copy.data.loops))
    assert len(corners) == len(pip_corners)
    for (p, n), (q, m) in zip(corners, pip_corners):
        assert p == q
        assert np.linalg.norm(np.subtract(n, m)) < NORMAL_ATOL


def test_bezier_at_its_first_frame_is_its_first_control(api, empty_scene):
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    shapes = [add_primitive("icosphere", "P0", location=(0, 0, 0)), add_primitive("cube", "P1", location=(3, 0, 0)),
              add_primitive("cylinder", "P2", location=(6, 0, 0))]
    volume = signed_volume(*world_mesh(shapes[0]))
    obj = api.create_bezier_pip(shapes)
    copy = api.apply_at_frame(obj, 1)
    assert is_manifold_by_blender(copy)
    assert len(copy.data.vertices) == len(shapes[0].data.vertices)
    assert signed_volume(*world_mesh(copy)) == pytest.approx(volume, rel=VOLUME_RTOL)


@pytest.mark.parametrize("frame", [1, 41])
def test_non_convex_bezier_pip_gives_its_exact_solid(api, empty_scene, capfd, frame):
    """A Bézier torus → cube → icosphere: the exact solid (#12, folded from pair sums; test_apply_kshape.py checks
    its volume), closed by Blender's verdict, and the operator says so (it used to copy the inner faces)."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    bpy.ops.mesh.primitive_torus_add(major_segments=12, minor_segments=6)
    shapes = [bpy.context.active_object, add_primitive("cube", "Cube", location=(3, 0, 0)),
              add_primitive("icosphere", "Ico", location=(6, 0, 0))]
    obj = api.create_bezier_pip(shapes)
    assert not obj.pip.stat_exact and not api.apply_keeps_inner_faces(obj)
    bpy.context.view_layer.objects.active = obj
    empty_scene.frame_set(frame)
    assert bpy.ops.pip.apply_at_frame('EXEC_DEFAULT') == {'FINISHED'}
    printed = capfd.readouterr().out  # Blender prints an operator's reports in background mode
    assert f"Info: Made '{obj.name}_frame_{frame}', the exact solid" in printed
    copy = bpy.data.objects[f"{obj.name}_frame_{frame}"]
    assert is_manifold_by_blender(copy)
    # not the superset: that one's inner faces add area (the count of polygons does not tell: the solid's faces
    # with straight corners are cut into convex pieces, exact_solid.in_convex_pieces)
    empty_scene.frame_set(frame)
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    superset = evaluated.to_mesh()
    superset_area = sum(p.area for p in superset.polygons)
    evaluated.to_mesh_clear()
    if frame == 1:  # t = 0: the torus itself, the superset's other faces of no area
        assert len(copy.data.polygons) == len(shapes[0].data.polygons)
    else:
        assert sum(p.area for p in copy.data.polygons) < 0.99 * superset_area


def test_operator_reports_a_mesh_without_its_family(api, smooth_pair, empty_scene):
    """A PIP mesh whose family attributes were removed: the operator reports it and cancels (no exception)."""
    obj = api.create_pip(*smooth_pair)
    obj.data.attributes.remove(obj.data.attributes["pip_dim_0"])
    with pytest.raises(api.PipError, match="rebuild it"):
        api.apply_at_frame(obj, 1)
    bpy.context.view_layer.objects.active = obj
    with pytest.raises(RuntimeError, match="rebuild it"):  # bpy.ops turns the ERROR report into RuntimeError
        bpy.ops.pip.apply_at_frame('EXEC_DEFAULT')
    assert len(bpy.data.objects) == 3  # A, B and the PIP: nothing made

