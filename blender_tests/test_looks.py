"""The PIP looks like its sources (issue #12): corner normals, UVs, attributes, smooth flags and sharp edges.

References are Blender's own: the sources' and the PIP's corner normals as Blender shades their evaluated
meshes, and the sources' UVs, read corner by corner here and matched by position and face normal, not through
the add-on's matching.
"""
import bpy
import numpy as np
import pytest
from mathutils import Vector

from helpers import add_primitive, compat, pip_object, rebuild, run_pip, select_pair

#: Blender stores custom normals as two 16-bit angles in each smooth fan's own frame
#: (BKE_lnor_space_custom_normal_to_data), steps of about π/2 / 32767 ≈ 4.8e-5 rad: the PIP's normals can be
#: off their sources' by half a step in each angle, so the comparison allows 1e-4 ...
NORMAL_TOLERANCE = 1e-4
#: ... and a source with custom normals of its own was quantised that way too, in a frame up to π wide and far
#: from its default normal: twice two such steps.
CUSTOM_NORMAL_TOLERANCE = 5e-4
#: UVs are copied as float32, unchanged.
UV_TOLERANCE = 1e-6
#: A face counts as not collapsed at an end when twice its area there is above this: a collapsed face has area
#: 0 up to float32 rounding of its vertices (steps of 2.4e-7 near 2, times edges of about 2: ~1e-6).
AREA_FLOOR = 1e-5
#: Two face normals are the same plane's (a PIP face and its source polygon) within float32 rounding.
SAME_NORMAL = 1 - 1e-5

PLACE_A = {"location": (-1.5, 0.3, 0.0), "rotation": (0.3, 0.2, 0.1)}
PLACE_B = {"location": (1.5, 0.0, 0.5), "rotation": (0.1, 0.5, 0.4)}  # no face or edge parallel to A's


def corners(obj):
    """Per polygon of obj's evaluated mesh at the current frame: (world corner positions (n,3), world corner
    normals (n,3), face normal (3,), loop indices), read with Blender's own corner normals."""
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    matrix = evaluated.matrix_world
    normal_matrix = matrix.to_3x3().inverted().transposed()
    normals = compat().corner_normals(mesh)
    result = []
    for polygon in mesh.polygons:
        loops = list(polygon.loop_indices)
        points = np.array([tuple(matrix @ mesh.vertices[mesh.loops[i].vertex_index].co) for i in loops])
        world = np.array([tuple((normal_matrix @ Vector(normals[i])).normalized()) for i in loops])
        result.append((points, world, newell(points), loops))
    evaluated.to_mesh_clear()
    return result


def newell(points):
    """Unit normal of the polygon ``points`` (n,3); zero for a collapsed one."""
    normal = np.cross(points, np.roll(points, -1, axis=0)).sum(axis=0)
    length = np.linalg.norm(normal)
    return normal / length if length > AREA_FLOOR else np.zeros(3)


def source_corner(source_corners, point, normal):
    """(polygon index, corner index) of the source's corner at ``point`` in a polygon facing ``normal``."""
    for p, (points, _, face_normal, _) in enumerate(source_corners):
        if face_normal @ normal > SAME_NORMAL:
            distances = np.linalg.norm(points - point, axis=1)
            if distances.min() < 1e-4:
                return p, int(distances.argmin())
    raise AssertionError(f"no source corner at {point} facing {normal}")


def matched_corners(pip, source):
    """[(PIP polygon, PIP corner, source polygon, source corner)] for every corner of every PIP face that is
    not collapsed at the current frame."""
    pip_corners, source_corners = corners(pip), corners(source)
    found = []
    for f, (points, _, normal, _) in enumerate(pip_corners):
        if not normal.any():
            continue
        for c, point in enumerate(points):
            found.append((f, c, *source_corner(source_corners, point, normal)))
    return pip_corners, source_corners, found


def at_end(scene, end):
    """Go to the frame where the PIP is A (end 0) or B (end 1)."""
    scene.frame_set(scene.frame_start if end == 0 else scene.frame_end)


def shade(obj, style):
    """Shade obj "smooth", "flat", "auto" (smooth by a 30° angle) or "custom" (smooth, custom normals tilted
    off the vertex normals), as a user would (a source the PIP hid is shown again first)."""
    obj.hide_set(False)
    for selected in bpy.context.view_layer.objects:
        selected.select_set(selected == obj)
    bpy.context.view_layer.objects.active = obj
    if style == "flat":
        bpy.ops.object.shade_flat()
        return
    bpy.ops.object.shade_smooth()
    if style == "auto":
        compat().shade_smooth_by_angle(obj, np.radians(30.0))
    elif style == "custom":
        mesh = obj.data
        tilted = [tuple((mesh.vertices[loop.vertex_index].normal + Vector((0.4, 0.0, 0.2))).normalized())
                  for loop in mesh.loops]
        compat().set_custom_normals(mesh, tilted)


def make_pip(a_kind, b_kind, a_style, b_style):
    """PIP of a primitive a_kind shaded a_style into b_kind shaded b_style; returns (A, B, PIP)."""
    a = add_primitive(a_kind, "A", **PLACE_A)
    shade(a, a_style)
    b = add_primitive(b_kind, "B", **PLACE_B)
    shade(b, b_style)
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    return a, b, pip_object()


STYLES = ["smooth", "flat", "auto", "custom"]


#: Sources per shading style: a cylinder smoothed by angle has smooth sides and sharp rims.
STYLE_SOURCES = {"smooth": ("uvsphere", "icosphere"), "flat": ("uvsphere", "icosphere"),
                 "auto": ("cylinder", "cylinder"), "custom": ("uvsphere", "cylinder")}


@pytest.mark.parametrize("style", STYLES)
@pytest.mark.parametrize("end", [0, 1])
def test_corner_normals_at_the_ends_are_the_sources(empty_scene, style, end):
    """At t = 0 every corner of a face that is not collapsed shades like A's corner there, at t = 1 like B's."""
    a, b, pip = make_pip(*STYLE_SOURCES[style], style, style)
    at_end(empty_scene, end)
    pip_corners, source_corners, found = matched_corners(pip, a if end == 0 else b)
    assert len(found) >= len(source_corners) * 3  # every face of the source is there, with its corners
    errors = [np.linalg.norm(pip_corners[f][1][c] - source_corners[p][1][k]) for f, c, p, k in found]
    tolerance = CUSTOM_NORMAL_TOLERANCE if style == "custom" else NORMAL_TOLERANCE
    assert max(errors) < tolerance, (style, end, max(errors))


def test_uvs_at_the_start_are_a_s(empty_scene):
    a, b, pip = make_pip("uvsphere", "cube", "smooth", "flat")
    at_end(empty_scene, 0)
    pip_corners, source_corners, found = matched_corners(pip, a)
    pip_uv, a_uv = pip.data.uv_layers["UVMap"].data, a.data.uv_layers["UVMap"].data
    errors = [(Vector(pip_uv[pip_corners[f][3][c]].uv) - Vector(a_uv[source_corners[p][3][k]].uv)).length
              for f, c, p, k in found]
    assert max(errors) < UV_TOLERANCE


def test_uvs_at_the_end_are_b_s(empty_scene):
    a, b, pip = make_pip("cube", "uvsphere", "flat", "smooth")
    at_end(empty_scene, 1)
    pip_corners, source_corners, found = matched_corners(pip, b)
    pip_uv, b_uv = pip.data.uv_layers["UVMap"].data, b.data.uv_layers["UVMap"].data
    errors = [(Vector(pip_uv[pip_corners[f][3][c]].uv) - Vector(b_uv[source_corners[p][3][k]].uv)).length
              for f, c, p, k in found]
    assert max(errors) < UV_TOLERANCE


def checker_material():
    """A material showing Blender's generated UV grid image through the object's UV map."""
    material = bpy.data.materials.new("Checker")
    material.use_nodes = True
    nodes = material.node_tree.nodes
    texture = nodes.new("ShaderNodeTexImage")
    texture.image = bpy.data.images.new("Grid", 256, 256)
    texture.image.generated_type = 'UV_GRID'
    nodes.active = texture
    material.node_tree.links.new(texture.outputs["Color"], nodes["Principled BSDF"].inputs["Base Color"])
    return material


@pytest.fixture
def textured_scene(empty_scene):
    """A UV-checker textured flat cube → smooth UV sphere PIP, a camera, Workbench with texture colours and
    studio light (so both UVs and normals show), 160×120, no anti-aliasing."""
    from test_render import add_camera  # the render tests' camera, looking at the origin
    material = checker_material()
    a = add_primitive("cube", "A", location=(-0.4, 0.2, 0.0), rotation=(0.3, 0.2, 0.1))
    b = add_primitive("uvsphere", "B", location=(0.4, 0.0, 0.3), rotation=(0.1, 0.5, 0.4))
    shade(b, "smooth")
    for obj in (a, b):
        obj.data.materials.append(material)
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    add_camera(empty_scene, location=(0.0, -7.0, 2.5), target=(0.0, 0.0, 0.2))
    empty_scene.render.engine = 'BLENDER_WORKBENCH'
    shading = empty_scene.display.shading
    shading.light, shading.color_type = 'STUDIO', 'TEXTURE'
    empty_scene.display.render_aa = 'OFF'
    render = empty_scene.render
    render.resolution_x, render.resolution_y, render.resolution_percentage = 160, 120, 100
    render.image_settings.file_format = 'PNG'
    return empty_scene


@pytest.mark.parametrize("end", [0, 1])
def test_textured_render_at_an_end_is_the_source_s(textured_scene, tmp_path, end):
    """The PIP rendered at t = 0 looks like the textured cube, at t = 1 like the textured sphere: mean pixel
    difference below 2/255 (what stays: pixels along the outline, where collapsed faces tie in depth)."""
    from helpers import render_rgba
    source, pip = bpy.data.objects["A" if end == 0 else "B"], pip_object()
    at_end(textured_scene, end)
    pip_pixels = render_rgba(textured_scene, tmp_path / "pip.png")
    pip.hide_render, source.hide_render = True, False
    for collection in source.users_collection:  # "PIP Sources", excluded from renders (#14)
        collection.hide_render = False
    source_pixels = render_rgba(textured_scene, tmp_path / "source.png")
    difference = np.abs(pip_pixels[..., :3] - source_pixels[..., :3])
    covered = np.abs(source_pixels[..., :3] - source_pixels[0, 0, :3]).max(axis=2) > 3 / 255
    assert covered.mean() > 0.05  # the shape fills a good part of the frame
    assert difference.mean() < 2 / 255, difference.mean() * 255
    assert np.abs(pip_pixels - source_pixels)[covered].mean() < 2 / 255  # and within the shape itself


def corner_normals_by_vertex(pip):
    """{(face, vertex): corner normal} and [(face, vertices)] of the PIP's evaluated mesh at this frame."""
    mesh = pip.data
    normals = {}
    faces = []
    for f, (_, world, _, loops) in enumerate(corners(pip)):
        vertices = [mesh.loops[i].vertex_index for i in loops]
        faces.append(vertices)
        for vertex, normal in zip(vertices, world):
            normals[f, vertex] = normal
    return normals, faces


def edge_faces(faces):
    """{frozenset(edge): [faces]} of polygons given as vertex lists."""
    found = {}
    for f, vertices in enumerate(faces):
        for i, vertex in enumerate(vertices):
            found.setdefault(frozenset((vertex, vertices[i - 1])), []).append(f)
    return found


def test_smooth_sphere_into_smooth_cube_is_smooth_in_the_middle(empty_scene):
    """At t = 0.5 the strips of edge ⊕ edge faces are shaded smooth: their corner normals vary across each
    face, match their neighbour strips' at every shared corner, and match the faces of A beside them wherever
    a vertex has faces of A but none of B (flat shading would jump by the whole dihedral angle there)."""
    _, _, pip = make_pip("uvsphere", "cube", "smooth", "smooth")
    empty_scene.frame_set((empty_scene.frame_start + empty_scene.frame_end) // 2)
    kinds = [item.value for item in pip.data.attributes["pip_kind"].data]
    edge_edge, from_a, from_b = ({f for f, k in enumerate(kinds) if k == kind} for kind in (4, 6, 2))
    normals, faces = corner_normals_by_vertex(pip)
    with_b = {v for f in from_b for v in faces[f]}
    spreads = [max(np.linalg.norm(normals[f, v] - normals[f, faces[f][0]]) for v in faces[f]) for f in edge_edge]
    assert min(spreads) > 1e-3  # not one flat normal per face
    checked = {"strip": 0, "A": 0}
    for edge, (f, g) in edge_faces(faces).items():
        if f not in edge_edge and g not in edge_edge:
            continue
        other = g if f in edge_edge else f
        if other in edge_edge or (other in from_a and not edge & with_b):
            jump = max(np.linalg.norm(normals[f, v] - normals[g, v]) for v in edge)
            # two stored normals, each off by up to NORMAL_TOLERANCE (Blender 4.3 gave a jump of 1.02e-4)
            assert jump < 2 * NORMAL_TOLERANCE, (edge, jump)
            checked["strip" if other in edge_edge else "A"] += 1
    assert checked["strip"] > 20 and checked["A"] > 20, checked


def test_colour_and_other_attributes_follow_their_sources(empty_scene):
    """A's corner colours and a point attribute of A's are on the PIP's faces from A at t = 0, B's on B's."""
    a = add_primitive("uvsphere", "A", **PLACE_A)
    b = add_primitive("icosphere", "B", **PLACE_B)
    for obj, base in ((a, 0.1), (b, 0.6)):
        colours = obj.data.color_attributes.new("Paint", 'BYTE_COLOR', 'CORNER')
        for i, item in enumerate(colours.data):
            item.color = (base, (i % 7) / 7, (i % 3) / 3, 1.0)
        obj.data.color_attributes.new("Unused", 'FLOAT_COLOR', 'POINT')
        obj.data.color_attributes.active_color = colours
        heights = obj.data.attributes.new("height", 'FLOAT', 'POINT')
        for vertex, item in zip(obj.data.vertices, heights.data):
            item.value = vertex.co.z + base
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    pip = pip_object()
    assert pip.data.attributes["Paint"].data_type == 'BYTE_COLOR'
    assert pip.data.color_attributes.active_color.name == "Paint"
    for end, source in ((0, a), (1, b)):
        at_end(empty_scene, end)
        pip_corners, source_corners, found = matched_corners(pip, source)
        for name, key in (("Paint", "color"), ("height", "value")):
            pip_data, source_data = pip.data.attributes[name], source.data.attributes[name]
            for f, c, p, k in found[::7]:
                loop = source_corners[p][3][k]
                index = loop if source_data.domain == 'CORNER' else source.data.loops[loop].vertex_index
                expected = np.array(getattr(source_data.data[index], key)).ravel()
                got = np.array(getattr(pip_data.data[pip_corners[f][3][c]], key)).ravel()
                assert np.allclose(got, expected, atol=1e-6), (name, end, got, expected)


def test_seams_sharp_edges_and_smooth_flags_follow_the_sources(empty_scene):
    """A cylinder with seams and sharp edges on some edges and half its faces smooth: the PIP's edges along
    them at t = 0 carry the same flags, and its faces from A the same smooth flags."""
    a = add_primitive("cylinder", "A", **PLACE_A)
    b = add_primitive("icosphere", "B", **PLACE_B)
    mesh = a.data
    for edge in mesh.edges:
        edge.use_seam = edge.index % 3 == 0
        edge.use_edge_sharp = edge.index % 4 == 1
    for polygon in mesh.polygons:
        polygon.use_smooth = polygon.index % 2 == 0
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    pip = pip_object()
    at_end(empty_scene, 0)
    pip_corners, source_corners, found = matched_corners(pip, a)
    pip_mesh = pip.data
    pip_edges = {frozenset(e.vertices): e for e in pip_mesh.edges}
    counted = {"seam": 0, "sharp": 0}
    for f, c, p, k in found:
        assert pip_mesh.polygons[f].use_smooth == mesh.polygons[p].use_smooth
        polygon, following = mesh.polygons[p], (k + 1) % len(source_corners[p][3])
        source_edge = mesh.edges[mesh.loops[source_corners[p][3][k]].edge_index]
        assert set(source_edge.vertices) == {polygon.vertices[k], polygon.vertices[following]}
        loops = pip_corners[f][3]
        pip_edge = pip_edges[frozenset((pip_mesh.loops[loops[c]].vertex_index,
                                        pip_mesh.loops[loops[(c + 1) % len(loops)]].vertex_index))]
        assert pip_edge.use_seam == source_edge.use_seam
        counted["seam"] += source_edge.use_seam
        if source_edge.use_edge_sharp:
            assert pip_edge.use_edge_sharp
            counted["sharp"] += 1
    assert counted["seam"] > 10 and counted["sharp"] > 10, counted


def smooth_primitive(kind, name, location, rotation):
    """A smooth-shaded primitive ``kind`` (helpers.PRIMITIVES) at ``location``, turned by ``rotation``."""
    obj = add_primitive(kind, name, location=location, rotation=rotation)
    shade(obj, "smooth")
    return obj


def select_all(objects, active):
    """Select exactly ``objects``, ``active`` active."""
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in objects)
    bpy.context.view_layer.objects.active = active


def aligned_pip():
    """A plain PIP with B aligned onto A by principal axes and moved back by the rigid motion."""
    a = smooth_primitive("uvsphere", "A", (-1.5, 0.3, 0.0), (0.3, 0.2, 0.1))
    b = smooth_primitive("cylinder", "B", (1.5, 0.0, 0.5), (0.1, 0.5, 0.4))
    b.scale = (0.6, 0.9, 1.3)
    select_pair(a, b)
    assert run_pip(alignment="PRINCIPAL", motion="RIGID") == {'FINISHED'}
    return a, b, pip_object()


def bezier_pip():
    """A degree-2 Bézier PIP of a smooth sphere, a flat cube and a smooth icosphere."""
    controls = [smooth_primitive("uvsphere", "P0", (-2.0, 0.0, 0.0), (0.3, 0.2, 0.1)),
                add_primitive("cube", "P1", location=(0.0, 0.5, 0.0), rotation=(0.7, 0.1, 0.3)),
                smooth_primitive("icosphere", "P2", (2.0, 0.0, 0.3), (0.1, 0.5, 0.4))]
    select_all(controls, controls[-1])
    assert bpy.ops.pip.bezier('EXEC_DEFAULT', True) == {'FINISHED'}
    return controls[0], controls[-1], bpy.context.active_object


def patch_pip():
    """A PIP patch of four smooth shapes; frame_start is S(0,0), frame_end S(1,1)."""
    controls = [smooth_primitive("uvsphere", "S00", (-2.0, -2.0, 0.0), (0.3, 0.2, 0.1)),
                smooth_primitive("cylinder", "S01", (-2.0, 2.0, 0.0), (0.6, 0.1, 0.2)),
                smooth_primitive("cone", "S10", (2.0, -2.0, 0.0), (0.2, 0.7, 0.1)),
                smooth_primitive("icosphere", "S11", (2.0, 2.0, 0.3), (0.1, 0.5, 0.4))]
    select_all(controls, controls[-1])
    assert bpy.ops.pip.patch('EXEC_DEFAULT', True) == {'FINISHED'}
    return controls[0], controls[-1], bpy.context.active_object


def multi_part_pip():
    """A PIP of two smooth spheres joined into one object into two smooth icospheres joined likewise."""
    from helpers import join
    a = join([smooth_primitive("uvsphere", "A", (-1.5, 0.3, 0.0), (0.3, 0.2, 0.1)),
              smooth_primitive("uvsphere", "A2", (-1.5, 4.3, 0.0), (0.1, 0.6, 0.1))], "A")
    b = join([smooth_primitive("icosphere", "B", (1.5, 0.0, 0.5), (0.1, 0.5, 0.4)),
              smooth_primitive("icosphere", "B2", (1.5, 4.0, 0.5), (0.4, 0.1, 0.2))], "B")
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    return a, b, pip_object()


def rebuilt_pip():
    """A PIP made while A was flat, rebuilt after A was shaded smooth (with custom normals)."""
    a = add_primitive("uvsphere", "A", **PLACE_A)
    b = add_primitive("icosphere", "B", **PLACE_B)
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    pip = pip_object()
    shade(a, "custom")
    shade(b, "smooth")
    select_all([pip], pip)
    assert rebuild() == {'FINISHED'}
    return a, b, pip


def general_pip():
    """A PIP of a smooth torus (non-convex: the general method) into a turned cube."""
    bpy.ops.mesh.primitive_torus_add(major_segments=24, minor_segments=12, location=(-1.5, 0.3, 0.0),
                                     rotation=(0.3, 0.2, 0.1))
    a = bpy.context.active_object
    a.name = "A"
    shade(a, "smooth")
    b = add_primitive("cube", "B", **PLACE_B)
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    pip = pip_object()
    assert pip.pip.stat_exact is False  # a superset: the general method
    return a, b, pip


@pytest.mark.parametrize("make", [aligned_pip, bezier_pip, patch_pip, multi_part_pip, rebuilt_pip, general_pip],
                         ids=["aligned", "bezier", "patch", "multi-part", "rebuilt", "general"])
def test_every_kind_shades_like_its_first_and_last_shape(empty_scene, make):
    first, last, pip = make()
    for end, source in ((0, first), (1, last)):
        at_end(empty_scene, end)
        pip_corners, source_corners, found = matched_corners(pip, source)
        assert len(found) >= len(source_corners) * 3
        errors = [np.linalg.norm(pip_corners[f][1][c] - source_corners[p][1][k]) for f, c, p, k in found]
        assert max(errors) < CUSTOM_NORMAL_TOLERANCE, (end, max(errors))
