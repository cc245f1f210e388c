"""A new PIP's selection (issue #13): since the add-on writes a new mesh's edges itself (mesh_io._mesh_edges)
rather than asking Blender's calc_edges, its edges come out selected like its vertices and faces. That must be
what Blender itself gives the same polygons: Blender 4.3's calc_edges selects every new edge, and 3.4's (which
selects only edge 0) gives the same once Edit Mode has flushed the vertex selection to the edges, which is all a
user sees. So the PIP's vertex, edge and face selection must equal that of a mesh of its polygons made by
calc_edges and taken through Edit Mode and back, edge by vertex pair, on either version.

Reference: Blender's own mesh.update(calc_edges=True) and its Edit Mode round trip (bpy.ops.object.mode_set) in
vertex select mode, the factory default, read element by element.
"""
import bpy
import numpy as np
import pytest

from helpers import add_primitive, addon_part


def selection(mesh):
    """(selected vertices, {(low, high) of the selected edges}, selected faces) of ``mesh``, element by element."""
    return ([v.select for v in mesh.vertices], {tuple(sorted(e.vertices)) for e in mesh.edges if e.select},
            [p.select for p in mesh.polygons])


def blenders_selection(mesh):
    """selection() of a mesh of ``mesh``'s vertices and polygons whose edges Blender made, after Edit Mode."""
    reference = bpy.data.meshes.new("calc_edges")
    reference.from_pydata([v.co[:] for v in mesh.vertices], [], [list(p.vertices) for p in mesh.polygons])
    reference.update(calc_edges=True)
    obj = bpy.data.objects.new("calc_edges", reference)
    bpy.context.scene.collection.objects.link(obj)
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.context.scene.tool_settings.mesh_select_mode = (True, False, False)
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.object.mode_set(mode='OBJECT')
    return selection(reference)


@pytest.mark.parametrize("pair", [("cube", "uvsphere"), ("cylinder", "icosphere")])
def test_a_new_pip_is_selected_as_blender_selects_its_polygons(empty_scene, pair):
    a = add_primitive(pair[0], "A", location=(-2, 0, 0), rotation=(0.3, 0.2, 0.1))
    b = add_primitive(pair[1], "B", location=(2, 0.3, 0.5), rotation=(0.0, 0.4, 0.2))
    obj = addon_part("api").create_pip(a, b)
    vertices, edges, faces = selection(obj.data)
    expected_vertices, expected_edges, expected_faces = blenders_selection(obj.data)
    assert vertices == expected_vertices and faces == expected_faces
    assert edges == expected_edges
    # and the state is one Blender keeps: an edge is selected exactly when both its vertices are
    selected = np.array(vertices)
    assert all(((low, high) in edges) == (selected[low] and selected[high])
               for low, high in (tuple(sorted(e.vertices)) for e in obj.data.edges))
