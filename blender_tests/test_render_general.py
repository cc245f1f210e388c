"""Exact Solid in Renders on non-convex PIPs (#12): a plain PIP renders the kernel's exact solid at each frame.

The pair is the L prism ⊕ a cube of test_apply_general.py, exact on float32 data. What a render draws is read in
a render_post handler put before the add-on's (test_render_exact.Rendered), and checked against independent
references: Blender's bmesh verdicts (every edge in two faces) and the volume of C(t) = ∪ᵢ (1-t)·Lᵢ ⊕ t·cube,
a union of two boxes whose volume inclusion–exclusion gives in closed form. After each render the PIP's mesh,
shape keys and keyframes must be what they were (test_render_exact.state), with no mesh left over.
"""
import os

import bmesh
import bpy
import numpy as np
import pytest

from helpers import add_primitive, addon_part, foreground
from test_apply_general import L_BOXES, VOLUME_RTOL, l_prism, red_and_blue
from test_render_exact import (Rendered, render_equals_applied, render_module, scene, state, t_of,  # noqa: F401
                               xray_render)


@pytest.fixture
def api():
    return addon_part("api")


@pytest.fixture
def l_to_cube(api, scene):
    """The general PIP of the L prism (A) and a cube of side 1 at the origin (B), frames 1..101."""
    a = l_prism()
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    b = bpy.context.active_object
    red_and_blue(a, b)
    obj = api.create_pip(a, b, method="general")
    assert not obj.pip.stat_exact
    return obj


def union_of_boxes_volume(t):
    """Volume of (1-t)·L ⊕ t·cube: the boxes [(1-t)·lo - t/2, (1-t)·hi + t/2], their sum minus their overlap."""
    boxes = [((1 - t) * np.array(lo) - t / 2, (1 - t) * np.array(hi) + t / 2) for lo, hi in L_BOXES]
    overlap = np.prod(np.minimum(boxes[0][1], boxes[1][1]) - np.maximum(boxes[0][0], boxes[1][0]))
    return sum(np.prod(hi - lo) for lo, hi in boxes) - overlap


class Verdicts(Rendered):
    """Rendered, plus Blender's verdicts on the mesh drawn: (every edge in two faces, boundary edges, volume in
    world space), its material indices and its UVs (by corner, in polygon order)."""

    def __call__(self, scene, depsgraph=None):
        super().__call__(scene, depsgraph)
        shell = bmesh.new()
        shell.from_mesh(self.obj.data)
        shell.transform(self.obj.matrix_world)
        mesh = self.obj.data
        self.frames[-1].update(manifold=all(len(e.link_faces) == 2 for e in shell.edges),
                               boundary=sum(e.is_boundary for e in shell.edges),
                               volume=shell.calc_volume(signed=True), looks=looks_of(mesh))
        shell.free()


def looks_of(mesh):
    """(material index of each polygon, UVs of each UV map by corner): what Apply at Frame's mesh must match."""
    materials = np.array([p.material_index for p in mesh.polygons])
    uvs = {layer.name: np.array([d.uv[:] for d in layer.data]) for layer in mesh.uv_layers}
    return materials, uvs, [m.name for m in mesh.materials]


def rendered_solids(obj, scene):
    """(Verdicts records, the PIP's state before) of an animation render of frames 26 and 76 with Exact Solid in
    Renders on; each record checked to be a closed solid standing in for the PIP's mesh."""
    obj.pip.exact_in_renders = True
    scene.frame_set(1)
    scene.frame_start, scene.frame_end, scene.frame_step = 26, 76, 50
    before = state(obj)
    with Verdicts(obj) as rendered:
        assert bpy.ops.render.render(animation=True) == {'FINISHED'}
    assert [r["frame"] for r in rendered.frames] == [26, 76]
    for record in rendered.frames:
        assert record["mesh"] != before["mesh"][0]  # the solid stood in for the PIP's mesh
        assert record["manifold"] and record["boundary"] == 0
    return rendered.frames, before


def test_an_animation_renders_each_frames_exact_solid_and_puts_everything_back(api, l_to_cube, scene):
    frames, before = rendered_solids(l_to_cube, scene)
    for record in frames:
        assert record["volume"] == pytest.approx(union_of_boxes_volume(t_of(record["frame"])), rel=VOLUME_RTOL)
    assert max(r["meshes"] for r in frames) == len(before["meshes"]) + 1  # one solid at a time
    assert state(l_to_cube) == before


@pytest.mark.parametrize("frame, vertices, volume", [(1, 12, 3.0), (101, 8, 1.0)])
def test_at_the_ends_the_render_is_the_source_itself(l_to_cube, scene, frame, vertices, volume):
    """t = 0 and 1: the L prism (12 corners, volume 3) and the cube (8 corners, volume 1), not the superset."""
    obj = l_to_cube
    obj.pip.exact_in_renders = True
    scene.frame_set(frame)
    before = state(obj)
    with Verdicts(obj) as rendered:
        bpy.ops.render.render(write_still=True)
    record = rendered.frames[0]
    assert record["mesh"] != before["mesh"][0] and record["manifold"] and record["boundary"] == 0
    assert len(record["vertices"]) == vertices < len(before["vertices"])
    assert record["volume"] == pytest.approx(volume, rel=VOLUME_RTOL)
    assert state(obj) == before


def octahedron(name="Octahedron", r=0.5):
    """The L1 ball of radius ``r`` (float32 holds it exactly): faces parallel to none of the L prism's, so the PIP
    has faces from both shapes (both materials) and edge ⊕ edge faces."""
    vertices = [(r, 0, 0), (-r, 0, 0), (0, r, 0), (0, -r, 0), (0, 0, r), (0, 0, -r)]
    faces = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(vertices, [], faces)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def test_the_render_has_apply_at_frames_materials_and_uvs(api, scene):
    """L prism ⊕ octahedron, each with a material and a UV map: the rendered solid is closed and has, polygon by
    polygon and corner by corner, the materials and UVs of Apply PIP at Frame's mesh at that frame."""
    a, b = l_prism(), octahedron()
    for source, colour in ((a, (1, 0, 0, 1)), (b, (0, 0, 1, 1))):
        source.data.uv_layers.new(name="UVMap")
        material = bpy.data.materials.new(f"{source.name}_material")
        material.diffuse_color = colour
        source.data.materials.append(material)
    obj = api.create_pip(a, b, method="general")
    assert not obj.pip.stat_exact
    obj.pip.exact_in_renders = True
    scene.frame_set(40)
    before = state(obj)
    with Verdicts(obj) as rendered:
        bpy.ops.render.render(write_still=True)
    assert state(obj) == before
    record = rendered.frames[0]
    assert record["mesh"] != before["mesh"][0] and record["manifold"] and record["boundary"] == 0
    applied = api.apply_at_frame(obj, 40)
    materials, uvs, names = looks_of(applied.data)
    assert names == record["looks"][2] == [m.name for m in obj.data.materials]
    assert set(materials) == {0, 1}  # faces from both shapes, each with its own material
    np.testing.assert_array_equal(record["looks"][0], materials)
    assert list(record["looks"][1]) == list(uvs) == ["UVMap"]
    np.testing.assert_array_equal(record["looks"][1]["UVMap"], uvs["UVMap"])


def test_seen_through_the_render_is_apply_at_frames_solid_not_the_superset(api, l_to_cube, scene, tmp_path):
    """X-ray shows inner faces: with the option the render equals Apply at Frame's mesh rendered alone, and it
    differs from the render with the option off (the superset's inner faces) inside the PIP's outline only."""
    obj = l_to_cube
    scene.frame_set(51)
    superset = xray_render(scene, tmp_path / "off.png")
    exact = render_equals_applied(api, obj, scene, 51, tmp_path)
    differ = np.abs(exact - superset).max(axis=2) > 3 / 255
    inside = foreground(exact) | foreground(superset)
    assert differ.mean() > 0.01  # the superset's inner faces, seen through
    assert not (differ & ~inside).any()  # only where the PIP is: both fill the outline of C(t)
    assert (foreground(exact) != foreground(superset)).sum() <= 0.05 * inside.sum()  # anti-aliased edges


def test_a_frame_whose_solid_cannot_be_made_renders_as_it_is_and_says_so_once(l_to_cube, scene, render_module,
                                                                               monkeypatch, capfd):
    """The kernel's GeometryError at t = 0.25 only: frame 26 renders the PIP's own mesh with one report naming
    the PIP, the frame and the kernel's reason; frame 76 still gets its solid; the render finishes."""
    exact_solid = addon_part("core.exact_solid")
    general_solid = exact_solid.general_solid

    def fails_at_a_quarter(family, t, *args, **kwargs):
        if t == pytest.approx(0.25):
            raise addon_part("core.interpolate").native().GeometryError("the pieces do not close (mocked)")
        return general_solid(family, t, *args, **kwargs)

    monkeypatch.setattr(exact_solid, "general_solid", fails_at_a_quarter)
    obj = l_to_cube
    obj.pip.exact_in_renders = True
    scene.frame_start, scene.frame_end, scene.frame_step = 26, 76, 50
    before = state(obj)
    count = len(render_module.reports())
    with Verdicts(obj) as rendered:
        assert bpy.ops.render.render(animation=True) == {'FINISHED'}
    assert [(r["frame"], r["mesh"] == before["mesh"][0]) for r in rendered.frames] == [(26, True), (76, False)]
    assert rendered.frames[1]["manifold"]
    new = render_module.reports()[count:]
    assert len(new) == 1, new
    assert all(s in new[0] for s in (f"'{obj.name}' is rendered as it is", "frame 26", "(mocked)"))
    assert f"PIP: {new[0]}" in capfd.readouterr().out  # where a command-line render shows it
    assert os.path.exists(scene.render.frame_path(frame=26)) and state(obj) == before


def test_a_still_whose_solid_fails_reports_once_per_render(l_to_cube, scene, render_module, monkeypatch):
    """Motion blur or a second evaluation of the same frame asks again: still one report."""
    def fails(*args, **kwargs):
        raise addon_part("core.interpolate").native().GeometryError("the pieces do not close (mocked)")

    monkeypatch.setattr(addon_part("core.exact_solid"), "general_solid", fails)
    obj = l_to_cube
    obj.pip.exact_in_renders = True
    scene.frame_set(40)
    before = state(obj)
    count = len(render_module.reports())
    for _ in range(2):
        assert bpy.ops.render.render(write_still=True) == {'FINISHED'}
    new = render_module.reports()[count:]
    assert len(new) == 2 and new[0] == new[1] and "frame 40" in new[0]  # once per render
    assert state(obj) == before and render_module.swapped() == []


@pytest.fixture
def bezier_torus_to_cube(api, scene):
    bpy.ops.mesh.primitive_torus_add(major_segments=12, minor_segments=6)
    a = bpy.context.active_object
    b = add_primitive("cube", "Cube", location=(3, 0, 0))
    obj = api.create_bezier_pip([a, b])
    assert not obj.pip.stat_exact and obj.pip.kind == "BEZIER"
    return obj


def test_a_non_convex_bezier_pip_renders_its_exact_solid(bezier_torus_to_cube, scene, render_module):
    """A Bézier torus → cube renders its exact solid at each frame (it used to render as it is and name its kind):
    closed by bmesh, no report (test_apply_kshape.py checks the volumes of k-shape solids)."""
    obj = bezier_torus_to_cube
    count = len(render_module.reports())
    _, before = rendered_solids(obj, scene)
    assert render_module.reports()[count:] == []
    assert state(obj) == before