"""Discoverability items of #14: where the documentation is (no project URL exists, so no links to nowhere) and
the F3 order (the entries that can run first).

References: the files on disk, Blender's own operator registry and polls, and the order Blender 3.4's F3 search
gave under Xvfb (equal scores, shortest label first).
"""
import ast
from pathlib import Path
from types import SimpleNamespace

import bpy
import numpy as np
import pytest

from helpers import add_primitive, addon_part, run_pip, select_pair
from test_extended import GridLayout


def test_preferences_open_the_readme_and_the_metadata_has_no_links_to_nowhere(addon):
    preferences = addon_part("preferences")
    shown, opened = [], []

    class Layout(GridLayout):
        def operator(self, idname, **kwargs):
            super().operator(idname, **kwargs)
            target = SimpleNamespace()
            opened.append(target)
            return target

    preferences.draw_documentation(Layout(shown))
    assert "wm.path_open" in shown
    readme = Path(opened[0].filepath)
    assert readme.name == "README.md" and "## Reporting a problem" in readme.read_text()
    assert any("Reporting a problem" in text for text in shown if isinstance(text, str))
    # No project URL exists (README, "Reporting a problem"). Read the metadata from the installed files: Blender
    # 4.2+ does not keep bl_info on an extension's module, and the manifest is what it reads instead.
    package = Path(addon.__file__).parent
    tree = ast.parse((package / "__init__.py").read_text())
    info = next(ast.literal_eval(node.value) for node in tree.body if isinstance(node, ast.Assign)
                and any(getattr(target, "id", None) == "bl_info" for target in node.targets))
    assert info["name"] and not {"doc_url", "tracker_url", "wiki_url"} & set(info)
    manifest = package / "blender_manifest.toml"
    assert manifest.exists() or not hasattr(bpy.utils, "extension_path_user")  # extensions need one
    if manifest.exists():
        keys = {line.split("=")[0].strip() for line in manifest.read_text().splitlines() if "=" in line}
        assert "id" in keys and "website" not in keys


def menu_labels(context):
    """(idname, label, enabled) of each PIP entry the Object menu draws in ``context``, enabled by the poll."""
    operators, drawn = addon_part("operators"), []
    layout = SimpleNamespace(separator=lambda: None,
                             operator=lambda idname, text="", **_: drawn.append((idname, text)))
    operators.menu_func(SimpleNamespace(layout=layout), context)
    polls = {cls.bl_idname: cls for cls in operators.CLASSES}
    return [(idname, text, polls[idname].poll(context)) for idname, text in drawn]


@pytest.mark.parametrize("selection", ["pair", "four", "pip", "none"])
def test_f3_lists_the_entries_that_can_run_first(selection):
    """F3 menu search orders results of equal score by label length, shortest first (Blender 3.4, seen under
    Xvfb: "PIP Patch" came before "Create PIP"); every entry that can run must be shorter than every one that
    cannot, in every selection."""
    shapes = [add_primitive(kind, name, location=(3 * i, 0, 0))
              for i, (kind, name) in enumerate([("cube", "A"), ("cone", "B"), ("icosphere", "C"), ("cube", "D")])]
    if selection == "pip":
        select_pair(shapes[0], shapes[1])
        assert run_pip() == {'FINISHED'}
    else:
        chosen = {"pair": shapes[:2], "four": shapes, "none": []}[selection]
        for obj in bpy.context.view_layer.objects:
            obj.select_set(obj in chosen)
        bpy.context.view_layer.objects.active = chosen[-1] if chosen else None
    entries = menu_labels(bpy.context)
    assert len(entries) == 6
    enabled = [len(text.encode()) for _, text, ok in entries if ok]  # Blender compares lengths in bytes
    disabled = [len(text.encode()) for _, text, ok in entries if not ok]
    assert enabled or selection == "none"
    assert not enabled or not disabled or max(enabled) < min(disabled), entries
    for idname, text, ok in entries:
        assert ok == ("(" not in text), (idname, text)  # what a greyed entry needs, after its name


#: Four shapes whose names disagree with their places: (name, location); seen from the front (X right, Z up).
UPRIGHT = [("D", (-2, 0, -2)), ("C", (-2, 0, 2)), ("B", (2, 0, -2)), ("A", (2, 0, 2))]


def patch_of(placed, active):
    """pip.patch of cubes at ``placed`` (name, location), ``active`` active; returns the patch's controls in
    S(0,0), S(0,1), S(1,0), S(1,1) order, by name."""
    shapes = [add_primitive("cube", name, location=location, scale=(0.5, 0.5, 0.5)) for name, location in placed]
    for obj in bpy.context.view_layer.objects:
        obj.select_set(True)
    bpy.context.view_layer.objects.active = bpy.data.objects[active]
    assert bpy.ops.pip.patch('EXEC_DEFAULT', True) == {'FINISHED'}
    return [c.shape.name for c in bpy.context.active_object.pip.controls], shapes


def test_patch_corners_follow_positions_not_names():
    names, _ = patch_of(UPRIGHT, "A")
    assert names == ["D", "C", "B", "A"]  # u: left → right, v: bottom → top (world X and Z without a view)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    on_ground = [("D", (-2, -2, 0)), ("C", (-2, 2, 0)), ("B", (2, -2, 0)), ("A", (2, 2, 0))]
    names, _ = patch_of(on_ground, "D")  # the active one is no longer last: only positions count
    assert names == ["D", "C", "B", "A"]  # laid on the ground: seen from above, Y is up


def test_patch_corners_follow_the_3d_view():
    extended = addon_part("kinds.extended")
    shapes = [add_primitive("cube", name, location=location) for name, location in UPRIGHT]
    turned = np.array([[-1, 0, 0], [0, 0, 1], [0, -1, 0]], dtype=float)  # the back view: world -X is right
    corners = extended.corners_by_position(shapes, turned)
    assert [[o.name for o in column] for column in corners] == [["B", "A"], ["D", "C"]]


def test_panel_grid_reads_like_the_view():
    names, _ = patch_of(UPRIGHT, "A")
    panel, shown = bpy.types.VIEW3D_PT_pip, []

    class Grid(GridLayout):
        def prop(self, data, name, **kwargs):
            super().prop(data, name, **kwargs)
            if name == "shape":
                shown.append(data.shape.name)

    panel.draw_patch_grid(Grid(shown), bpy.context.active_object.pip)
    cells = [s for s in shown if s in "ABCD" and len(s) == 1]
    assert cells == ["C", "A", "D", "B"]  # top row v = 1: left C, right A; bottom row v = 0: D, B
    assert shown.index("v = 1") < shown.index("v = 0")
