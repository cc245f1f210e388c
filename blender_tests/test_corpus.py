"""A corpus of ordinary Blender meshes (#11): every solid Blender shows is accepted, and the PIP starts and ends
exactly on it; what is not a solid gets a clear error that names the object.

The reference for "exactly on it" is Blender's own tessellation (Mesh.loop_triangles) of the evaluated source,
read here element by element, with none of the add-on's code. At t = 0 a general PIP holds A's faces once per
locally supporting feature of B (face ⊕ vertex and face ⊕ face copies that coincide at t = 0, and edge ⊕ edge
faces that are segments there), so the check reads the distinct faces of non-zero area: they must bound A's
solid (its volume to 1e-6, its support in 200 directions), and every PIP vertex must start at a vertex of A.
"""
import math

import bmesh
import bpy
import numpy as np
import pytest
from mathutils import Matrix, Vector

from helpers import addon_part, assert_end_is, open_cube_object, pip_object, run_pip, select_pair

#: Object rotation for every source: float32 angles, so nothing lines up with an axis by accident.
ROTATION = (np.float32(0.3), np.float32(-0.2), np.float32(0.7))
#: Where the partner shape sits (away from the source, so that the two never overlap).
PARTNER_AT = (4.0, 1.0, 0.5)


def _active(name):
    obj = bpy.context.active_object
    obj.name = name
    obj.rotation_euler = ROTATION
    return obj


def _edit(obj, operator, **arguments):
    """Run a mesh edit operator on all of obj's mesh in Edit Mode."""
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_all(action='SELECT')
    operator(**arguments)
    bpy.ops.object.mode_set(mode='OBJECT')


def _cube(name):
    bpy.ops.mesh.primitive_cube_add(size=2.0)
    return _active(name)


def _with(obj, kind, **settings):
    modifier = obj.modifiers.new(kind.lower(), kind)
    for key, value in settings.items():
        setattr(modifier, key, value)
    return obj


def _shift_mesh(obj, offset):
    """Move obj's mesh data (not the object) by offset: the mirror plane then does not cross it."""
    mesh = bmesh.new()
    mesh.from_mesh(obj.data)
    bmesh.ops.translate(mesh, verts=mesh.verts, vec=Vector(offset))
    mesh.to_mesh(obj.data)
    mesh.free()
    return obj


def _displaced(name):
    obj = _with(_cube(name), 'SUBSURF', levels=2, render_levels=2)
    texture = bpy.data.textures.new("clouds", 'CLOUDS')
    texture.noise_scale = 0.6
    return _with(obj, 'DISPLACE', texture=texture, strength=0.3)


def _monkey(name):
    bpy.ops.mesh.primitive_monkey_add(size=2.0)
    obj = _active(name)
    _edit(obj, bpy.ops.mesh.fill_holes, sides=0)  # the eyes' sockets: Blender then reports it manifold
    return obj


def _screw(name):
    """A ring of 16 edges, 1 from the z axis in the xz plane, turned about z by the Screw modifier: a torus."""
    bpy.ops.mesh.primitive_circle_add(vertices=16, radius=0.3)
    obj = _active(name)
    mesh = bmesh.new()
    mesh.from_mesh(obj.data)
    bmesh.ops.rotate(mesh, verts=mesh.verts, matrix=Matrix.Rotation(math.pi / 2, 3, 'X'))
    bmesh.ops.translate(mesh, verts=mesh.verts, vec=Vector((1.0, 0.0, 0.0)))
    mesh.to_mesh(obj.data)
    mesh.free()
    return _with(obj, 'SCREW', angle=2 * math.pi, steps=32, render_steps=32, use_merge_vertices=True)


def _solidified_plane(name):
    bpy.ops.mesh.primitive_plane_add(size=2.0)
    return _with(_active(name), 'SOLIDIFY', thickness=0.2)


def _mesh_only(operator, **arguments):
    return lambda name: (operator(**arguments), _active(name))[1]


#: name -> (builder, None for a solid or the words the error must contain)
CORPUS = {
    "cube": (_cube, None),
    "uv_sphere": (_mesh_only(bpy.ops.mesh.primitive_uv_sphere_add, segments=32, ring_count=16), None),
    "ico_sphere": (_mesh_only(bpy.ops.mesh.primitive_ico_sphere_add, subdivisions=3), None),
    "cylinder": (_mesh_only(bpy.ops.mesh.primitive_cylinder_add, vertices=32), None),
    "cone": (_mesh_only(bpy.ops.mesh.primitive_cone_add, vertices=32), None),
    "torus": (_mesh_only(bpy.ops.mesh.primitive_torus_add), None),
    "suzanne_filled": (_monkey, None),
    "subdivision": (lambda name: _with(_cube(name), 'SUBSURF', levels=2, render_levels=2), None),
    "subdivision_displace": (_displaced, None),
    "bevel": (lambda name: _with(_cube(name), 'BEVEL', width=0.3, segments=3), None),
    "mirror_offset": (lambda name: _with(_shift_mesh(_cube(name), (2.0, 0, 0)), 'MIRROR'), None),
    "mirror_centred": (lambda name: _with(_cube(name), 'MIRROR'), "intersects itself"),
    # Merge keeps one face between each two copies: a wall inside the bar, three faces on each of its edges
    "array_merged": (lambda name: _with(_cube(name), 'ARRAY', count=3, use_merge_vertices=True), "inside the solid"),
    "array_apart": (lambda name: _with(_cube(name), 'ARRAY', count=3, relative_offset_displace=(1.5, 0, 0)), None),
    # three loose cubes face to face: Blender shows one bar, the PIP takes them as three solids whose union it is
    "array_touching": (lambda name: _with(_cube(name), 'ARRAY', count=3), None),
    "solidify": (_solidified_plane, None),
    "screw": (_screw, None),
    "remesh": (lambda name: _with(_monkey(name), 'REMESH', mode='VOXEL', voxel_size=0.15), None),
    "decimate": (lambda name: _with(_mesh_only(bpy.ops.mesh.primitive_uv_sphere_add, segments=32, ring_count=16)(name),
                                    'DECIMATE', ratio=0.3), None),
    "triangulate": (lambda name: _with(_cube(name), 'TRIANGULATE'), None),
    "plane": (_mesh_only(bpy.ops.mesh.primitive_plane_add), "not closed"),
    "grid": (_mesh_only(bpy.ops.mesh.primitive_grid_add), "not closed"),
    "circle": (_mesh_only(bpy.ops.mesh.primitive_circle_add), "no faces"),
}


def _partner(name):
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2, radius=0.8, location=PARTNER_AT)
    return _active(name)


def build(a, b):
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    return pip_object()


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_source_as_a(name):
    builder, refusal = CORPUS[name]
    source, partner = builder("Source"), _partner("Partner")
    if refusal:
        with pytest.raises(addon_part("api").PipError) as info:  # the whole message, as the Info editor has it
            addon_part("api").create_pip(source, partner)
        assert refusal in str(info.value) and "'Source'" in str(info.value) and "To fix" in str(info.value)
        with pytest.raises(RuntimeError, match="'Source'"):  # and the popup line still names the object
            build(source, partner)
        assert [obj.name for obj in bpy.data.objects if obj.name.startswith("PIP_")] == []
        return
    pip = build(source, partner)
    assert_end_is(pip, 0, source)
    assert_end_is(pip, 1, partner)


@pytest.mark.parametrize("name", sorted(name for name, (_, refusal) in CORPUS.items() if refusal is None))
def test_source_as_b(name):
    builder, _ = CORPUS[name]
    partner, source = _partner("Partner"), builder("Source")
    pip = build(partner, source)
    assert_end_is(pip, 0, partner)
    assert_end_is(pip, 1, source)


@pytest.mark.parametrize("pair", [("torus", "suzanne_filled"), ("subdivision_displace", "torus"),
                                  ("screw", "remesh")])
def test_non_convex_pairs(pair):
    a = CORPUS[pair[0]][0]("A")
    b = CORPUS[pair[1]][0]("B")
    b.location = PARTNER_AT
    pip = build(a, b)
    assert_end_is(pip, 0, a)
    assert_end_is(pip, 1, b)


def test_animated_sources_are_read_at_the_first_and_last_frame():
    # A moves from x = 0 at frame 1 to x = 5 at frame 100 and B spins; the PIP is made at frame 60 (and rebuilt
    # at frame 80): it must start on A as it is at frame 1 and end on B as it is at frame 100
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 100
    a, b = _cube("A"), _partner("B")
    for frame, x, angle in ((1, 0.0, 0.0), (100, 5.0, 1.2)):
        a.location = (x, 0.0, 0.0)
        a.keyframe_insert("location", frame=frame)
        b.rotation_euler = (0.0, angle, angle)
        b.keyframe_insert("rotation_euler", frame=frame)
    scene.frame_set(60)
    pip = build(a, b)
    assert scene.frame_current == 60  # the frame the user was on is kept
    for frame in (60, 80):
        if frame == 80:
            scene.frame_set(frame)
            bpy.context.view_layer.objects.active = pip
            assert bpy.ops.pip.rebuild('EXEC_DEFAULT', True) == {'FINISHED'}
            assert scene.frame_current == 80
        scene.frame_set(1)
        assert_end_is(pip, 0, a)
        scene.frame_set(100)
        assert_end_is(pip, 1, b)


def test_select_problem_selects_the_hole_in_the_sources_own_numbers():
    # the open cube is the second loose part of B, after a whole cube: the message and the selection must use
    # B's own vertex numbers, which are past the first cube's
    a = _partner("A")
    whole, open_cube = _cube("B"), open_cube_object("Open")
    open_cube.location = (0.0, 0.0, 5.0)
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in (whole, open_cube))
    bpy.context.view_layer.objects.active = whole
    bpy.ops.object.join()  # B: the whole cube's vertices 0..7, then the open cube's 8..15
    b = bpy.context.active_object
    assert not bpy.ops.pip.select_problem.poll()
    select_pair(a, b)
    with pytest.raises(RuntimeError) as info:
        run_pip()
    assert "'B'" in str(info.value) and "not closed" in str(info.value)
    assert bpy.ops.pip.select_problem('EXEC_DEFAULT', True) == {'FINISHED'}
    assert bpy.context.mode == 'EDIT_MESH' and bpy.context.active_object == b
    bpy.ops.object.mode_set(mode='OBJECT')
    chosen = [v.index for v in b.data.vertices if v.select]
    # the hole's rim: the edges that only one polygon uses (counted here from the polygons themselves)
    uses = {}
    for polygon in b.data.polygons:
        for key in polygon.edge_keys:
            uses[tuple(sorted(key))] = uses.get(tuple(sorted(key)), 0) + 1
    rim = {key for key, count in uses.items() if count == 1}
    assert len(rim) == 4 and all(min(key) >= 8 for key in rim)
    selected_edges = {tuple(sorted(e.vertices)) for e in b.data.edges if e.select}
    assert selected_edges == rim and set(chosen) == {i for key in rim for i in key}  # the whole hole, no more
    assert addon_part("problems").last()[0] == "B"
    select_pair(a, _cube("C"))
    assert run_pip() == {'FINISHED'} and addon_part("problems").last() is None  # forgotten once a build works
