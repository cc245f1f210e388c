"""A rebuild hands out again the per-source work of a source whose arrays did not change (issue #13, core.kept:
its parts, their polyhedra, the vertex each PIP corner lands on) and never a stale one: after any edit of a
source the rebuilt PIP equals a fresh Create PIP made with nothing kept.

References: a fresh Create PIP after core.kept.forget() (nothing reused), compared element by element through
plain bpy access (test_kept_mesh.state), and the count of parts and polyhedra really built.
"""
import bpy
import numpy as np
import pytest

from helpers import add_primitive, addon_part
from test_kept_mesh import assert_same_mesh, state


@pytest.fixture
def made(empty_scene):
    """(A, B, PIP) of a cube A with two material slots (all faces in the first) and a smooth UV sphere B, the
    PIP rebuilt once after Create PIP so that what is kept is the rebuild's own."""
    api = addon_part("api")
    a = add_primitive("cube", "A", location=(-2, 0, 0), rotation=(0.3, 0.2, 0.1), scale=(1.0, 0.7, 1.2))
    b = add_primitive("uvsphere", "B", location=(2, 0.3, 0.5), rotation=(0.0, 0.4, 0.2))
    for name in ("Red", "Green"):
        a.data.materials.append(bpy.data.materials.new(name))
    for polygon in b.data.polygons:
        polygon.use_smooth = True
    obj = api.create_pip(a, b)
    api.rebuild(obj)
    return a, b, obj


@pytest.fixture
def built(monkeypatch):
    """The labels of the parts (pipeline._planar_parts) and the number of polyhedra (from_arrays) each
    rebuild really makes, as a dict of lists the test clears."""
    pipeline, interpolate = addon_part("core.pipeline"), addon_part("core.interpolate")
    made = {"parts": [], "polyhedra": []}
    real_parts, pipcore = pipeline._planar_parts, interpolate.native()
    real_build = pipcore.Polyhedron.from_arrays

    def parts(mesh, label, operand):
        made["parts"].append(label)
        return real_parts(mesh, label, operand)

    def from_arrays(*arrays):
        made["polyhedra"].append(len(arrays[1]))
        return real_build(*arrays)

    monkeypatch.setattr(pipeline, "_planar_parts", parts)
    monkeypatch.setattr(pipcore.Polyhedron, "from_arrays", staticmethod(from_arrays))
    return made


def fresh(a, b):
    """Create PIP of a and b with nothing kept: the reference."""
    addon_part("core.kept").forget()
    return addon_part("api").create_pip(a, b, hide_sources=False)


def move_one_vertex(source):
    """Move one vertex of ``source`` (a cube's corner bends three quads, which split_bent splits)."""
    source.data.vertices[0].co.x -= 0.15
    source.data.vertices[0].co.z += 0.1


def change_a_uv(source):
    """Move the UVs of the first polygon of ``source``."""
    uv = source.data.uv_layers.active.data
    for loop in source.data.polygons[0].loop_indices:
        uv[loop].uv = (0.9 - 0.5 * uv[loop].uv[0], 0.3 + 0.5 * uv[loop].uv[1])


def change_a_material(source):
    """Put two polygons of ``source`` into its second material slot."""
    for polygon in list(source.data.polygons)[:2]:
        polygon.material_index = 1


EDITS = {"vertex of A": ("A", move_one_vertex), "vertex of B": ("B", move_one_vertex),
         "uv of A": ("A", change_a_uv), "material of A": ("A", change_a_material)}


@pytest.mark.parametrize("edit", sorted(EDITS))
def test_a_rebuild_after_an_edit_equals_a_fresh_build(made, built, edit):
    a, b, obj = made
    which, change = EDITS[edit]
    before = state(obj.data)
    change(a if which == "A" else b)
    (a if which == "A" else b).data.update()
    built["parts"].clear()
    addon_part("api").rebuild(obj)
    geometry = edit.startswith("vertex")
    # only the edited source's parts are made again, and only after a change of its geometry
    assert built["parts"] == ([which] if geometry else []), built["parts"]
    if geometry:  # the edited end did change (a real rebuild, not the old PIP again)
        key = "Basis" if which == "A" else "PIP"
        now, then = state(obj.data)["keys"][key], before["keys"][key]
        assert now.shape != then.shape or not np.allclose(now, then)
    assert_same_mesh(obj.data, fresh(a, b).data)


def test_an_unchanged_rebuild_builds_no_polyhedron_and_an_edit_one(made, built):
    a, b, obj = made
    api = addon_part("api")
    built["parts"].clear(), built["polyhedra"].clear()
    api.rebuild(obj)
    assert built == {"parts": [], "polyhedra": []}
    move_one_vertex(b)
    b.data.update()
    api.rebuild(obj)
    # B's polyhedron only, A's is kept
    assert built["parts"] == ["B"] and len(built["polyhedra"]) == 1, built
    assert_same_mesh(obj.data, fresh(a, b).data)


def test_two_pips_sharing_a_role_keep_both(empty_scene, built):
    """Two PIPs rebuilt in turn (each one's A in the slot "A") keep both: PER_SLOT entries per slot."""
    api = addon_part("api")
    pips = []
    for x, kind in ((0, "cube"), (8, "icosphere")):
        a = add_primitive(kind, f"A{x}", location=(x - 2, 0, 0), rotation=(0.3, 0.2, 0.1))
        b = add_primitive("uvsphere", f"B{x}", location=(x + 2, 0.3, 0.5))
        pips.append(api.create_pip(a, b))
    built["parts"].clear(), built["polyhedra"].clear()
    for obj in pips + pips:
        api.rebuild(obj)
    assert built == {"parts": [], "polyhedra": []}


def test_loading_a_file_forgets_what_was_kept(made):
    kept = addon_part("core.kept")
    assert kept.size() > 0
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    assert kept.size() == 0
