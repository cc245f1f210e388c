"""The PIP object's settings, the sidebar panel and Rebuild PIP: what a rebuild keeps and what it refuses."""
import bmesh
import bpy
import numpy as np
import pytest

from helpers import compat
from helpers import addon_part
from helpers import PLACE_A, PLACE_B, add_primitive, hull_of_sums, pip_object, rebuild, run_pip, select_pair, \
    signed_volume, world_mesh

VOLUME_RTOL = 1e-6  # float32 storage and mixing of shape keys (see test_geometry's module docstring)


@pytest.fixture
def made(empty_scene):
    """(A cube, B cone, their PIP object) made by Create PIP over frames 1..101."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 101
    a = add_primitive("cube", "A", **PLACE_A)
    b = add_primitive("cone", "B", **PLACE_B)
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    return a, b, pip_object()


def value_points(obj):
    """[(frame, value)] of the key value's keyframes."""
    fcurve = compat().find_fcurve(obj.data.shape_keys.animation_data, 'key_blocks["PIP"].value')
    return [tuple(point.co) for point in fcurve.keyframe_points]


def mid_volume_reference(a, b):
    """Volume of hull((A + B)/2) from the sources' world vertices (scipy, independent of the add-on)."""
    return hull_of_sums(world_mesh(a)[0], world_mesh(b)[0], 0.5).volume


def test_create_stores_sources_and_figures(made):
    a, b, obj = made
    settings = obj.pip
    assert settings.is_pip and settings.source_a == a and settings.source_b == b
    assert (settings.frame_start, settings.frame_end) == (1, 101)
    assert settings.stat_vertices == len(obj.data.vertices) and settings.stat_faces == len(obj.data.polygons)
    assert settings.stat_exact and settings.stat_build_ms > 0
    # mid volume of the build against scipy's hull of (A + B)/2; the core works in double: only float32 input
    assert settings.stat_mid_volume == pytest.approx(mid_volume_reference(a, b), rel=VOLUME_RTOL)


def test_panel_shows_for_pip_objects_only(made):
    a, _, obj = made
    panel = bpy.types.VIEW3D_PT_pip
    assert panel.bl_category == "PIP" and panel.bl_region_type == 'UI'
    assert panel.poll(bpy.context)
    bpy.context.view_layer.objects.active = a
    assert not panel.poll(bpy.context)


def test_every_setting_and_operator_property_has_name_and_description():
    properties = addon_part("properties")
    PIP_PG_pair, PIP_PG_settings = properties.PIP_PG_pair, properties.PIP_PG_settings
    PIP_AddonPreferences = addon_part("preferences").PIP_AddonPreferences
    groups = [PIP_PG_settings.bl_rna, PIP_PG_pair.bl_rna, PIP_AddonPreferences.bl_rna,
              bpy.ops.pip.rebuild.get_rna_type(), bpy.ops.pip.interpolate.get_rna_type()]
    for rna in groups:
        for prop in rna.properties:
            if prop.identifier not in ("rna_type", "name", "bl_idname"):
                assert prop.name and prop.description, (rna.identifier, prop.identifier)


def test_rebuild_is_in_object_menu_with_tooltip_and_undo():
    operators = addon_part("operators")
    assert operators.menu_func in bpy.types.VIEW3D_MT_object._dyn_ui_initialize()
    rna = bpy.ops.pip.rebuild.get_rna_type()
    assert rna.description == operators.PIP_OT_rebuild.__doc__ and rna.name == "Rebuild PIP"
    assert operators.PIP_OT_rebuild.bl_options == {'REGISTER', 'UNDO'}


def test_rebuild_follows_an_edited_source(made):
    a, b, obj = made
    a.scale = (2.0, 0.5, 1.0)
    assert rebuild() == {'FINISHED'}
    assert obj.pip.stat_mid_volume == pytest.approx(mid_volume_reference(a, b), rel=VOLUME_RTOL)
    bpy.context.scene.frame_set(1)
    assert signed_volume(*world_mesh(obj)) == pytest.approx(signed_volume(*world_mesh(a)), rel=VOLUME_RTOL)


def test_rebuild_keeps_moved_keyframe_materials_modifiers_name_parent_collection(made, empty_scene):
    a, b, obj = made
    fcurve = compat().find_fcurve(obj.data.shape_keys.animation_data, 'key_blocks["PIP"].value')
    fcurve.keyframe_points[1].co = (40.0, 1.0)  # the user moves the end keyframe from 101 to 40
    fcurve.keyframe_points[1].handle_left = fcurve.keyframe_points[1].handle_right = (40.0, 1.0)
    material = bpy.data.materials.new("Mine")
    obj.data.materials.append(material)
    obj.modifiers.new("Bevel", 'BEVEL')
    parent = bpy.data.objects.new("Parent", None)
    collection = bpy.data.collections.new("Mine")
    empty_scene.collection.children.link(collection)
    for linked in (parent,):
        collection.objects.link(linked)
    collection.objects.link(obj)
    empty_scene.collection.objects.unlink(obj)
    obj.parent = parent
    obj.location = (0.5, 0.0, 0.0)
    old_mesh_name = obj.data.name
    a.location.x -= 0.5
    assert rebuild() == {'FINISHED'}
    assert value_points(obj) == [(1.0, 0.0), (40.0, 1.0)]
    empty_scene.frame_set(40)
    assert obj.data.shape_keys.key_blocks["PIP"].value == pytest.approx(1.0)
    assert list(obj.data.materials) == [material]
    assert [m.type for m in obj.modifiers] == ['BEVEL']
    assert obj.name == "PIP_A_B" and obj.data.name == old_mesh_name
    assert obj.parent == parent and list(obj.users_collection) == [collection]
    assert tuple(obj.location) == (0.5, 0.0, 0.0)
    assert obj.data.users == 1 and len([m for m in bpy.data.meshes if m.name.startswith("PIP_")]) == 1


def test_rebuild_of_an_opened_source_is_reported_and_changes_nothing(made):
    a, _, obj = made
    before = len(obj.data.polygons)
    mesh = bmesh.new()
    mesh.from_mesh(a.data)
    mesh.faces.ensure_lookup_table()
    bmesh.ops.delete(mesh, geom=[mesh.faces[0]], context="FACES_ONLY")
    mesh.to_mesh(a.data)
    mesh.free()
    with pytest.raises(RuntimeError, match="Cannot rebuild 'PIP_A_B': A is not a valid polyhedron"):
        rebuild()
    assert len(obj.data.polygons) == before
    assert obj.pip.status.startswith("Rebuild failed")


def test_rebuild_poll_refuses_non_pip_and_missing_source(made):
    a, b, obj = made
    bpy.context.view_layer.objects.active = a
    with pytest.raises(RuntimeError, match="not a PIP"):
        rebuild()
    bpy.context.view_layer.objects.active = obj
    bpy.data.objects.remove(b)
    with pytest.raises(RuntimeError, match="has no source B"):
        rebuild()


def test_easing_setting_rewrites_key_value_interpolation(made, empty_scene):
    obj = made[2]
    obj.pip.easing = "EASE_IN_OUT"
    fcurve = compat().find_fcurve(obj.data.shape_keys.animation_data, 'key_blocks["PIP"].value')
    assert [p.interpolation for p in fcurve.keyframe_points][0] == 'BEZIER'
    # Flat Bézier ends: at 10 % of the range t is well below 0.1 (linear would be exactly 0.1)
    assert fcurve.evaluate(11.0) < 0.05
    obj.pip.frame_end = 51
    assert value_points(obj) == [(1.0, 0.0), (51.0, 1.0)]


class RecordingLayout:
    """Stands in for bpy.types.UILayout in VIEW3D_PT_pip.draw: checks every property it is asked to show."""

    def __init__(self, shown):
        self.shown = shown
        self.use_property_split = False

    def prop(self, data, name, **_):
        assert name in data.bl_rna.properties, name
        self.shown.append(name)

    def operator(self, idname, **_):
        module, name = idname.split(".")
        assert hasattr(getattr(bpy.ops, module), name), idname
        self.shown.append(idname)

    def template_list(self, list_type, _id, data, collection, active_data, active, **_):
        assert hasattr(bpy.types, list_type) and collection in data.bl_rna.properties
        self.shown.append(collection)

    def label(self, text="", **_):
        self.shown.append(text)

    def column(self, **_):
        return self

    row = box = column

    def separator(self):
        pass


def test_panel_draws_settings_figures_and_pairs(made, empty_scene):
    from types import SimpleNamespace
    obj = made[2]
    obj.pip.stat_parts = (2, 3)  # as after a multi-part build: the pair list is drawn too
    shown = []
    bpy.types.VIEW3D_PT_pip.draw(SimpleNamespace(layout=RecordingLayout(shown),
                                                 draw_pairs=bpy.types.VIEW3D_PT_pip.draw_pairs,
                                                 draw_figures=bpy.types.VIEW3D_PT_pip.draw_figures), bpy.context)
    for name in ("source_a", "source_b", "method", "alignment", "motion", "frame_start", "frame_end", "easing",
                 "live_update", "pip.rebuild", "pairs", "pip.auto_pairs"):
        assert name in shown
    assert f"{obj.pip.stat_vertices:,} vertices" in shown and f"{obj.pip.stat_faces:,} faces" in shown
    assert any(text.startswith("Volume at t = 0.5: ") for text in shown)


def test_changing_motion_keeps_the_users_keyframes(made):
    obj = made[2]
    fcurve = compat().find_fcurve(obj.data.shape_keys.animation_data, 'key_blocks["PIP"].value')
    fcurve.keyframe_points[1].co.x = 30.0
    obj.pip.motion = "SCREW"
    assert value_points(obj) == [(1.0, 0.0), (30.0, 1.0)]


def test_large_build_dialog_says_how_large_and_that_esc_cancels():
    # the confirmation said only "OK?" (#13): it now gives the estimate, in faces and memory, and the limit
    shown = []
    addon_part("operators").draw_estimate(RecordingLayout(shown), bpy.context, 276369)
    limit = addon_part("preferences").max_faces(bpy.context)
    assert shown[0].startswith("About 276,369 faces, 111 MB") and f"{limit:,} faces" in shown[1]
    assert "Esc cancels" in shown[2]
