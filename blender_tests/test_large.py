"""Large builds: the size estimate, the preference threshold, and scripts that never ask."""
import bpy
import numpy as np
import pytest

from helpers import addon_module_name, addon_part
from helpers import PLACE_A, PLACE_B, add_primitive, pip_object, run_pip, select_pair

PAIRS = [("cube", "cone"), ("cylinder", "icosphere"), ("uvsphere", "cube"), ("cone", "uvsphere"),
         ("icosphere", "uvsphere")]


@pytest.mark.parametrize("pair", PAIRS, ids=lambda p: f"{p[0]}-{p[1]}")
def test_estimate_is_close_to_the_real_face_count(empty_scene, pair):
    mesh_io = addon_part("mesh_io")
    estimated_faces = addon_part("core.estimate").estimated_faces
    a = add_primitive(pair[0], "A", **PLACE_A)
    b = add_primitive(pair[1], "B", **PLACE_B)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    guess = estimated_faces(mesh_io.read_world_mesh(a, depsgraph), mesh_io.read_world_mesh(b, depsgraph))
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    actual = len(pip_object().data.polygons)
    print(f"\n{pair}: estimated {guess}, built {actual}")
    assert 0.75 * actual < guess < 1.33 * actual  # integral-geometry mean; measured within 3 % here


def test_threshold_comes_from_preferences(addon):
    preferences = addon_part("preferences")
    prefs = bpy.context.preferences.addons[addon_module_name()].preferences
    prefs.max_faces_without_asking = 123
    assert preferences.max_faces(bpy.context) == 123


def test_execute_from_a_script_never_asks(addon, empty_scene):
    bpy.context.preferences.addons[addon_module_name()].preferences.max_faces_without_asking = 10
    a = add_primitive("cube", "A", **PLACE_A)
    b = add_primitive("cone", "B", **PLACE_B)
    select_pair(a, b)
    assert run_pip() == {'FINISHED'} and len(pip_object().data.polygons) > 10


def test_invoke_past_threshold_asks_instead_of_building(addon, empty_scene, monkeypatch):
    """invoke() over the threshold hands over to the confirmation popup (recorded here), under it builds.

    Background Blender has no window to pop up in, so invoke() is called on a stand-in operator.
    """
    from types import SimpleNamespace
    operators = addon_part("operators")
    asked, built = [], []
    monkeypatch.setattr(operators, "ask_size", lambda operator, context, event: asked.append(operator) or {'CANCELLED'})
    stand_in = SimpleNamespace(estimate=0, execute=lambda context: built.append(True) or {'FINISHED'})
    a = add_primitive("cube", "A", **PLACE_A)
    b = add_primitive("cone", "B", **PLACE_B)
    select_pair(a, b)
    prefs = bpy.context.preferences.addons[addon_module_name()].preferences
    prefs.max_faces_without_asking = 10
    assert operators.PIP_OT_interpolate.invoke(stand_in, bpy.context, None) == {'CANCELLED'}
    assert asked == [stand_in] and stand_in.estimate > 10 and not built
    prefs.max_faces_without_asking = 100000
    assert operators.PIP_OT_interpolate.invoke(stand_in, bpy.context, None) == {'FINISHED'}
    assert len(asked) == 1 and built == [True]
