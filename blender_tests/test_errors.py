"""Everything the operator must refuse, and how it says so: a report or a poll message, never a traceback."""
import importlib.machinery
import os
import shutil
import subprocess
import sys
from pathlib import Path

import bpy
import pytest

from helpers import addon_part
from helpers import PLACE_A, PLACE_B, add_primitive, open_cube_object, run_pip, select_pair


class RecordingOperator:
    """Stands in for the operator instance when its build (build_now, what execute() runs from a script) is
    called directly, to see its reports."""

    def __init__(self, method="auto"):
        self.method = method
        self.alignment, self.motion, self.easing = "NONE", "RIGID", "LINEAR"  # the operator's defaults
        self.reports = []

    def report(self, kinds, message):
        self.reports.append((set(kinds), message))


def execute_directly(method="auto"):
    """(return set, reports) of PIP_OT_interpolate.build_now in the current context."""
    PIP_OT_interpolate = addon_part("operators").PIP_OT_interpolate
    recorder = RecordingOperator(method)
    return PIP_OT_interpolate.build_now(recorder, bpy.context), recorder.reports


def open_cube(name):
    """A cube with its top face deleted, placed as A: not closed, so not a valid polyhedron."""
    return open_cube_object(name, **PLACE_A)


def l_shape(name):
    """A closed, outward-oriented but non-convex prism over an L-shaped outline."""
    outline = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
    vertices = [(x, y, z) for z in (0.0, 1.0) for x, y in outline]
    n = len(outline)
    faces = [tuple(reversed(range(n))), tuple(range(n, 2 * n))]
    faces += [(i, (i + 1) % n, n + (i + 1) % n, n + i) for i in range(n)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(vertices, [], faces)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.collection.objects.link(obj)
    return obj


def assert_nothing_changed(*sources):
    """No object was added and the sources are still visible."""
    assert sorted(obj.name for obj in bpy.data.objects) == sorted(obj.name for obj in sources)
    assert not any(obj.hide_get() or obj.hide_render for obj in sources)


@pytest.mark.parametrize("open_operand", ["A", "B"])
def test_open_mesh_is_reported_and_cancelled(open_operand):
    a, b = open_cube("Open"), add_primitive("cone", "Cone", **PLACE_B)
    if open_operand == "B":
        a, b = b, a
    select_pair(a, b)
    expected = (f"Cannot create a PIP from '{a.name}' \\(A\\) to '{b.name}' \\(B\\): "
                f"{open_operand} is not a valid polyhedron")
    with pytest.raises(RuntimeError, match=expected):
        run_pip()  # bpy.ops turns the operator's ERROR report into RuntimeError
    assert_nothing_changed(a, b)
    result, reports = execute_directly()
    assert result == {'CANCELLED'}
    # The popup (ERROR) is one short line naming the operand; the Info editor (INFO, first) has all of it: how
    # many boundary edges and how to close them in Blender (#14).
    assert [kinds for kinds, _ in reports] == [{'INFO'}, {'ERROR'}]
    assert "boundary edges" in reports[0][1] and "Fill Holes" in reports[0][1]
    assert reports[1][1] == (f"Cannot create a PIP from '{a.name}' (A) to '{b.name}' (B): {open_operand} is not a "
                             f"valid polyhedron: the polyhedron is not closed (details: Info editor)")
    assert "Select Problem" in reports[0][1]  # the hole can be selected: its numbers are the mesh's own
    assert_nothing_changed(a, b)


def test_non_convex_with_convex_method_is_reported_and_cancelled():
    a, b = l_shape("L"), add_primitive("cube", "Cube", **PLACE_B)
    select_pair(a, b)
    result, reports = execute_directly(method="convex")
    assert result == {'CANCELLED'} and len(reports) == 1
    assert reports[0][0] == {'ERROR'} and "'L'" in reports[0][1]
    assert_nothing_changed(a, b)


def test_non_convex_with_auto_method_builds():
    """The Automatic method takes the general method for a non-convex shape: no report, a new PIP."""
    a, b = l_shape("L"), add_primitive("cube", "Cube", **PLACE_B)
    select_pair(a, b)
    result, reports = execute_directly(method="auto")
    assert result == {'FINISHED'} and not [r for r in reports if 'ERROR' in r[0]]
    assert "PIP_L_Cube" in bpy.data.objects


@pytest.mark.parametrize("count", [0, 1, 3])
def test_wrong_number_of_selected_objects_fails_poll(count):
    objects = [add_primitive("cube", f"C{i}", location=(3 * i, 0, 0)) for i in range(3)]
    for i, obj in enumerate(objects):
        obj.select_set(i < count)
    assert not bpy.ops.pip.interpolate.poll()
    with pytest.raises(RuntimeError, match=f"Select exactly two mesh objects.*\\({count} selected\\)"):
        run_pip()
    assert len(bpy.data.objects) == 3


@pytest.mark.parametrize("kind", ['CAMERA', 'EMPTY'])
def test_non_mesh_in_selection_fails_poll(kind):
    cube = add_primitive("cube", "Cube")
    if kind == 'CAMERA':
        bpy.ops.object.camera_add(location=(4, 0, 0))
    else:
        bpy.ops.object.empty_add(location=(4, 0, 0))
    other = bpy.context.active_object
    select_pair(cube, other)
    with pytest.raises(RuntimeError, match=f"'{other.name}' is a {kind.lower()}, not a mesh"):
        run_pip()
    assert len(bpy.data.objects) == 2


def test_active_object_outside_selection_fails_poll():
    a, b, c = (add_primitive("cube", name, location=(3 * i, 0, 0)) for i, name in enumerate("ABC"))
    select_pair(a, b)
    bpy.context.view_layer.objects.active = c
    c.select_set(False)
    with pytest.raises(RuntimeError, match="Make one of the two selected meshes active"):
        run_pip()


def test_edit_mode_fails_poll():
    a, b = add_primitive("cube", "A", **PLACE_A), add_primitive("cone", "B", **PLACE_B)
    select_pair(a, b)
    bpy.ops.object.mode_set(mode='EDIT')
    with pytest.raises(RuntimeError, match="Switch to Object Mode"):
        run_pip()


def test_missing_native_module_is_the_poll_message(addon, monkeypatch):
    a, b = add_primitive("cube", "A", **PLACE_A), add_primitive("cone", "B", **PLACE_B)
    select_pair(a, b)
    monkeypatch.setattr(addon, "NATIVE_ERROR", "PIP: native module pipcore is missing from /nowhere")
    monkeypatch.setattr(addon, "pipcore", None)
    with pytest.raises(RuntimeError, match="native module pipcore is missing from /nowhere"):
        run_pip()
    result, reports = execute_directly()  # even past poll, a missing module is a report
    assert result == {'CANCELLED'} and "missing from /nowhere" in reports[0][1]


def test_find_native_when_missing(addon, tmp_path):
    path, message = addon.find_native(tmp_path)
    assert path is None and "missing" in message and str(tmp_path) in message


def test_find_native_built_for_another_python(addon, tmp_path):
    other = 9 if sys.version_info.minor != 9 else 10
    (tmp_path / f"pipcore.cpython-3{other}-x86_64-linux-gnu.so").write_bytes(b"")
    path, message = addon.find_native(tmp_path)
    running = f"{sys.version_info.major}.{sys.version_info.minor}"
    assert path is None and f"built for Python 3.{other}" in message
    assert f"Blender {bpy.app.version_string} runs Python {running}" in message  # the pair it has no module for


def test_find_native_prefers_package_over_environment(addon, tmp_path):
    inside = tmp_path / f"pipcore{importlib.machinery.EXTENSION_SUFFIXES[0]}"
    inside.write_bytes(b"")
    assert addon.find_native(tmp_path, env_path="/elsewhere/pipcore.so") == (inside, None)


def test_find_native_in_environment_folder(addon, tmp_path):
    (tmp_path / "package").mkdir()
    module = tmp_path / f"pipcore{importlib.machinery.EXTENSION_SUFFIXES[0]}"
    module.write_bytes(b"")
    assert addon.find_native(tmp_path / "package", env_path=str(tmp_path)) == (module, None)


GUARD_PROBE = """
import addon_utils, bpy
module = addon_utils.enable("pip_addon", default_set=True)
bpy.ops.mesh.primitive_cone_add(location=(3, 0, 0))
for obj in bpy.data.objects:
    obj.select_set(obj.type == 'MESH')
try:
    bpy.ops.pip.interpolate()
except RuntimeError as exc:
    print("POLL:", exc)
print("FROM:", module.__file__)
print("NATIVE_ERROR:", module.NATIVE_ERROR)
"""


def test_wrong_python_build_keeps_addon_importable_with_one_message(addon, tmp_path):
    """A fresh Blender enables a copy of the add-on holding a pipcore for another Python, and poll explains."""
    shutil.copytree(Path(addon.__file__).parent, tmp_path / "pip_addon",
                    ignore=shutil.ignore_patterns("pipcore*", "__pycache__"))
    (tmp_path / "pip_addon" / "pipcore.cpython-39-x86_64-linux-gnu.so").write_bytes(b"not a library")
    env = {k: v for k, v in os.environ.items() if k not in ("PIPCORE_PATH", "PIP_ADDON_PATH", "PIP_ADDON_MODULE")}
    env["PYTHONPATH"] = str(tmp_path)
    # Blender 4.2+ reads PYTHONPATH only with --python-use-system-env (3.4 has the flag too).
    command = [bpy.app.binary_path, "-b", "--factory-startup", "--python-use-system-env", "--python-exit-code", "1",
               "--python-expr", GUARD_PROBE]
    finished = subprocess.run(command, env=env, capture_output=True, text=True, timeout=120)
    assert finished.returncode == 0, finished.stderr
    assert "Traceback" not in finished.stdout + finished.stderr
    assert f"FROM: {tmp_path / 'pip_addon' / '__init__.py'}" in finished.stdout
    message = "native module pipcore.cpython-39-x86_64-linux-gnu.so was built for Python 3.9"
    assert f"NATIVE_ERROR: PIP: {message}" in finished.stdout
    assert message in finished.stdout.split("POLL:")[1]


def test_alignment_of_non_convex_shape_is_reported_and_cancelled():
    """Principal-axes alignment evaluates trial PIPs: a non-convex operand must still end in one report."""
    a, b = l_shape("L"), add_primitive("cube", "Cube", **PLACE_B)
    select_pair(a, b)
    PIP_OT_interpolate = addon_part("operators").PIP_OT_interpolate
    recorder = RecordingOperator()
    recorder.alignment = "PRINCIPAL"
    result = PIP_OT_interpolate.build_now(recorder, bpy.context)
    if result == {'CANCELLED'}:  # until the general method exists
        assert [kinds for kinds, _ in recorder.reports] == [{'ERROR'}] and "'L'" in recorder.reports[0][1]
        assert_nothing_changed(a, b)
    else:
        assert result == {'FINISHED'} and "PIP_L_Cube" in bpy.data.objects


def test_open_part_of_a_multi_part_source_is_named():
    closed = add_primitive("cube", "Closed", location=(-6, 0, 0))
    opened = open_cube("Opened")
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in (closed, opened))
    bpy.context.view_layer.objects.active = closed
    bpy.ops.object.join()
    a, b = closed, add_primitive("cone", "Cone", **PLACE_B)
    select_pair(a, b)
    with pytest.raises(RuntimeError, match=r"A \(part \d of 2\) is not a valid polyhedron"):
        run_pip()
    assert sorted(obj.name for obj in bpy.data.objects) == ["Closed", "Cone"]


@pytest.mark.parametrize("operator", ["rebuild", "auto_pairs"])
def test_pip_operators_refuse_a_non_pip_object(operator):
    add_primitive("cube", "Cube")
    with pytest.raises(RuntimeError, match="The active object is not a PIP"):
        getattr(bpy.ops.pip, operator)()


def test_rebuild_in_edit_mode_fails_poll():
    a, b = add_primitive("cube", "A", **PLACE_A), add_primitive("cone", "B", **PLACE_B)
    select_pair(a, b)
    run_pip()
    bpy.ops.object.mode_set(mode='EDIT')
    with pytest.raises(RuntimeError, match="Switch to Object Mode"):
        bpy.ops.pip.rebuild()


def test_rebuild_can_be_undone():
    a, b = add_primitive("cube", "A", **PLACE_A), add_primitive("cone", "B", **PLACE_B)
    select_pair(a, b)
    run_pip()
    faces = len(bpy.data.objects["PIP_A_B"].data.polygons)
    a.modifiers.new("Bevel", 'BEVEL').width = 0.1
    bpy.ops.ed.undo_push(message="Bevel")
    assert bpy.ops.pip.rebuild('EXEC_DEFAULT', True) == {'FINISHED'}
    assert len(bpy.data.objects["PIP_A_B"].data.polygons) > faces
    bpy.ops.ed.undo()
    assert len(bpy.data.objects["PIP_A_B"].data.polygons) == faces


def made_pip():
    """(A, B, PIP) made by Create PIP from a cube and a cone."""
    a = add_primitive("cube", "A", **PLACE_A)
    b = add_primitive("cone", "B", **PLACE_B)
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    return a, b, bpy.context.active_object


def test_source_deleted_with_object_delete_is_refused_and_nothing_changes():
    """Object > Delete on a hidden source leaves it in bpy.data (the PIP's pointer holds it) but in no scene:
    Rebuild must say so, not bring the deleted shape back."""
    a, _, pip = made_pip()
    faces = len(pip.data.polygons)
    for obj in bpy.context.view_layer.objects:
        obj.select_set(False)
    a.hide_set(False)
    a.select_set(True)
    assert bpy.ops.object.delete() == {'FINISHED'}
    assert bpy.data.objects.get("A") is not None and not bpy.data.objects["A"].users_scene
    bpy.context.view_layer.objects.active = pip
    pip.select_set(True)
    with pytest.raises(RuntimeError, match="source A 'A' was deleted from the scene"):
        bpy.ops.pip.rebuild('EXEC_DEFAULT', True)
    with pytest.raises(ValueError, match="source A 'A' was deleted from the scene"):
        addon_part("kinds").rebuild(pip, bpy.context.evaluated_depsgraph_get())
    assert len(pip.data.polygons) == faces


def test_a_pip_cannot_be_its_own_source():
    _, _, pip = made_pip()
    faces = len(pip.data.polygons)
    pip.pip.live_update = False
    pip.pip.source_b = pip  # Python bypasses the panel's poll, which hides the PIP from its own source list
    with pytest.raises(RuntimeError, match="source B is 'PIP_A_B' itself: a PIP cannot be built from itself"):
        bpy.ops.pip.rebuild('EXEC_DEFAULT', True)
    assert len(pip.data.polygons) == faces
