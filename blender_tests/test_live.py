"""Live update: an edit of a source queues its PIPs, the debounced rebuild follows it, errors become status.

Background Blender runs no timers, so the tests call the timer callback (live._tick) and live.flush()
themselves; the handler, the queue and the debounce are the add-on's own.
"""
import time

import bmesh
import bpy
import numpy as np
import pytest
from scipy.spatial import ConvexHull

from helpers import addon_part, assert_end_is
from helpers import PLACE_A, PLACE_B, add_primitive, hull_of_sums, pip_object, run_pip, select_pair, world_mesh

VOLUME_RTOL = 1e-6  # float32 input to a double core (see test_geometry)


@pytest.fixture
def live(addon):
    """The add-on's live module, with an empty queue."""
    module = addon_part("live")
    module.flush()
    return module


@pytest.fixture
def made(empty_scene, live):
    """Cube A, cone B and their PIP (live update on by default)."""
    a = add_primitive("cube", "A", **PLACE_A)
    b = add_primitive("cone", "B", **PLACE_B)
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    bpy.context.view_layer.update()
    live.flush()
    return a, b, pip_object()


def drawn_volume(obj):
    """World volume of obj's mesh (no modifiers) as Blender tessellates it: its loop triangles."""
    mesh = obj.data
    if hasattr(mesh, "calc_loop_triangles"):
        mesh.calc_loop_triangles()
    p = world_mesh(obj)[0]
    t = np.array([tuple(tri.vertices) for tri in mesh.loop_triangles])
    return float(np.einsum("ij,ij->i", p[t[:, 0]], np.cross(p[t[:, 1]], p[t[:, 2]])).sum() / 6.0)


def mid_reference(a, b):
    """Volume of hull((A + B)/2) from world vertices (scipy)."""
    return hull_of_sums(world_mesh(a)[0], world_mesh(b)[0], 0.5).volume


def test_transform_edit_queues_and_rebuild_follows(made, live):
    a, b, obj = made
    a.rotation_euler.z += 0.7
    bpy.context.view_layer.update()
    assert live.pending() == {obj.name} and bpy.app.timers.is_registered(live._tick)
    assert live._tick() > 0  # called at once after the change: still waiting (debounce)
    time.sleep(live.DEBOUNCE_SECONDS)
    assert live._tick() is None and not live.pending()  # rebuilt, timer done
    assert obj.pip.stat_mid_volume == pytest.approx(mid_reference(a, b), rel=VOLUME_RTOL)


@pytest.mark.parametrize("edit", ["geometry", "corner", "modifier"])
def test_geometry_and_modifier_edits_are_followed(made, live, edit):
    a, b, obj = made
    if edit == "geometry":
        for vertex in a.data.vertices:  # stretch: stays convex with planar faces
            vertex.co.x *= 1.5
        a.data.update()
    elif edit == "corner":  # drag one corner outward: three quads stop being planar
        a.data.vertices[0].co *= 1.5
        a.data.update()
    else:
        a.modifiers.new("Bevel", 'BEVEL').width = 0.2
    bpy.context.view_layer.update()
    assert live.flush() == [obj.name], obj.pip.status
    if edit != "corner":
        assert obj.pip.stat_mid_volume == pytest.approx(mid_reference(a, b), rel=VOLUME_RTOL)
        return
    # Blender folds each bent quad along one diagonal, and on a cube some of a dragged corner's three quads
    # always fold as valleys: the solid it draws is not convex, so the PIP starts on it, not on its hull (#11)
    assert drawn_volume(a) < ConvexHull(world_mesh(a)[0]).volume - 1e-3
    assert_end_is(obj, 0, a)
    assert_end_is(obj, 1, b)


def test_many_events_one_rebuild_and_no_recursion(made, live):
    a, _, obj = made
    for step in range(5):  # a drag: five updates in a row
        a.location.x += 0.1
        bpy.context.view_layer.update()
    assert live.pending() == {obj.name}
    assert live.flush() == [obj.name]
    bpy.context.view_layer.update()  # the rebuilt PIP's own update must not queue it again
    assert not live.pending()


def test_live_update_off_ignores_edits(made, live):
    a, _, obj = made
    obj.pip.live_update = False
    a.location.x += 1
    bpy.context.view_layer.update()
    assert not live.pending()


def test_failure_becomes_status_not_exception(made, live):
    a, _, obj = made
    faces_before = len(obj.data.polygons)
    mesh = bmesh.new()
    mesh.from_mesh(a.data)
    mesh.faces.ensure_lookup_table()
    bmesh.ops.delete(mesh, geom=[mesh.faces[0]], context="FACES_ONLY")
    mesh.to_mesh(a.data)
    mesh.free()
    bpy.context.view_layer.update()
    assert live.flush() == []
    assert obj.pip.status.startswith("Live update failed: A is not a valid polyhedron")
    assert len(obj.data.polygons) == faces_before


def test_fast_pip_rebuilds_at_once_slow_one_waits_its_build_time(made, live, monkeypatch):
    a, b, obj = made
    assert live.debounce(obj.name) == live.DEBOUNCE_SECONDS  # no live rebuild yet: the default wait
    a.location.x += 0.1
    bpy.context.view_layer.update()
    assert live.flush() == [obj.name]
    took = live.last_build_seconds(obj.name)
    assert took > 0
    # Fast or slow is a matter of the machine's load: set the threshold on either side of the time it took
    monkeypatch.setattr(live, "FAST_SECONDS", took * 2)
    for step in range(3):  # a drag, event by event: each one is rebuilt by the next timer call, no waiting
        a.location.x += 0.1
        bpy.context.view_layer.update()
        monkeypatch.setattr(live, "FAST_SECONDS", 2 * live.last_build_seconds(obj.name))
        assert live._tick() is None and not live.pending(), step
        assert obj.pip.stat_mid_volume == pytest.approx(mid_reference(a, b), rel=VOLUME_RTOL)
    monkeypatch.setattr(live, "FAST_SECONDS", live.last_build_seconds(obj.name) / 2)  # now it counts as slow
    a.location.x += 0.1
    bpy.context.view_layer.update()
    wait = live._tick()
    assert wait is not None and 0 < wait <= live.last_build_seconds(obj.name) and live.pending() == {obj.name}
    time.sleep(wait)
    assert live._tick() is None and not live.pending()


def test_slow_pip_waits_at_most_the_longest_debounce(made, live, monkeypatch):
    _, _, obj = made
    monkeypatch.setitem(live._build_seconds, obj.name, 30.0)  # as if its last rebuild had taken 30 s
    assert live.debounce(obj.name) == live.MAX_DEBOUNCE_SECONDS


def edit_mode_on(obj, vertex):
    """Enter Edit Mode on ``obj`` alone with only ``vertex`` selected, as an undo step of its own."""
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    obj.hide_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.object.mode_set('EXEC_DEFAULT', True, mode='EDIT') == {'FINISHED'}
    edit = bmesh.from_edit_mesh(obj.data)
    for element in (*edit.verts, *edit.edges, *edit.faces):
        element.select = False
    edit.verts.ensure_lookup_table()
    edit.verts[vertex].select = True
    edit.select_flush(True)
    bmesh.update_edit_mesh(obj.data)
    bpy.ops.ed.undo_push(message="Select")


def edit_mesh_world(obj):
    """World positions of obj's edit mesh, read from its BMesh (not from the evaluated mesh the add-on reads)."""
    matrix = obj.matrix_world
    return np.array([tuple(matrix @ v.co) for v in bmesh.from_edit_mesh(obj.data).verts])


def test_drag_in_edit_mode_is_followed_and_undo_brings_the_pip_back(made, live):
    """Move one vertex of A in Edit Mode with the Move operator, as G does, then Ctrl+Z, still in Edit Mode."""
    a, b, obj = made
    faces = len(obj.data.polygons)
    edit_mode_on(a, 0)
    before = edit_mesh_world(a)
    step = np.array([-0.8, -0.3, 0.4])  # outward from the cube's corner 0 (-1, -1, -1 before A's transform)
    assert bpy.ops.transform.translate('EXEC_DEFAULT', True, value=tuple(step)) == {'FINISHED'}
    bpy.context.view_layer.update()
    assert a.mode == 'EDIT' and live.pending() == {obj.name}
    dragged = edit_mesh_world(a)
    np.testing.assert_allclose(dragged[0], before[0] + step, atol=1e-5)  # Move's value is in world space
    assert live.flush() == [obj.name], obj.pip.status
    assert_end_is(obj, 0, a)  # the dragged edit mesh, as Blender tessellates it
    assert_end_is(obj, 1, b)
    direction = step / np.linalg.norm(step)
    assert pip_support(obj, direction) == pytest.approx((dragged @ direction).max(), abs=1e-5)
    assert bpy.ops.ed.undo() == {'FINISHED'}
    bpy.context.view_layer.update()
    assert a.mode == 'EDIT' and live.pending() == {obj.name}
    np.testing.assert_allclose(edit_mesh_world(a), before, atol=1e-6)
    assert live.flush() == [obj.name], obj.pip.status
    assert len(obj.data.polygons) == faces
    assert pip_support(obj, direction) == pytest.approx((before @ direction).max(), abs=1e-5)
    assert_end_is(obj, 0, a)


def pip_support(obj, direction):
    """max over the PIP's t = 0 positions (its Basis, world space) of direction · p."""
    matrix = obj.matrix_world
    return max(direction @ np.array(tuple(matrix @ point.co)) for point in obj.data.shape_keys.key_blocks[0].data)


def test_latency_for_a_2000_face_pair(empty_scene, live):
    """Source edit → updated PIP, for icosphere(4) (1,280 faces) → UV sphere 40×50 (2,000 faces)."""
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4, location=(-1.5, 0, 0))
    a = bpy.context.active_object
    bpy.ops.mesh.primitive_uv_sphere_add(segments=40, ring_count=50, location=(1.5, 0, 0), rotation=(0.3, 0.2, 0))
    b = bpy.context.active_object
    assert (len(a.data.polygons), len(b.data.polygons)) == (1280, 2000)
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    obj = pip_object()
    bpy.context.view_layer.update()
    live.flush()
    started = time.perf_counter()
    a.location.z += 0.3
    bpy.context.view_layer.update()
    while live._tick() is not None:  # what the timer does, polled every 10 ms instead of Blender's loop
        time.sleep(0.01)
    latency = time.perf_counter() - started
    print(f"\nlive update latency: {latency * 1000:.0f} ms (debounce {live.DEBOUNCE_SECONDS * 1000:.0f} ms, "
          f"build {obj.pip.stat_build_ms:.0f} ms, {obj.pip.stat_faces} faces)")
    assert obj.pip.stat_mid_volume == pytest.approx(mid_reference(a, b), rel=1e-5)  # many faces: more rounding
    assert latency < 5.0  # interactive enough to follow an edit; the measured value is printed above


class Counted:
    """Counts mesh_io.with_evaluated_mesh reads per object and Polyhedron.from_arrays builds (through the
    native module core.interpolate hands out), for the tests of what a live rebuild reads again."""

    def __init__(self, monkeypatch):
        self.reads, self.polyhedra = {}, 0
        mesh_io, interpolate = addon_part("mesh_io"), addon_part("core.interpolate")
        real_read, real_native = mesh_io.with_evaluated_mesh, interpolate.native

        def read(obj, depsgraph, reader):
            self.reads[obj.name] = self.reads.get(obj.name, 0) + 1
            return real_read(obj, depsgraph, reader)

        counter = self

        class Native:
            def __getattr__(self, name):
                return getattr(real_native(), name)

            class Polyhedron:
                @staticmethod
                def from_arrays(*arrays):
                    counter.polyhedra += 1
                    return real_native().Polyhedron.from_arrays(*arrays)

        monkeypatch.setattr(mesh_io, "with_evaluated_mesh", read)
        monkeypatch.setattr(interpolate, "native", Native)

    def clear(self):
        self.reads, self.polyhedra = {}, 0


def test_drag_reads_the_unchanged_source_once_and_follows_its_edits(made, live, monkeypatch):
    """While A is edited step by step, B's arrays, looks and Polyhedron are reused (#13); once B is edited, or
    moved, the next rebuild reads it again and ends on its new shape: the reuse is never stale."""
    a, b, obj = made
    counted = Counted(monkeypatch)
    for step in range(3):  # three steps of an edit of A (a stretch: A stays convex, for the hull reference)
        for vertex in a.data.vertices:
            vertex.co.x *= 1.1
        a.data.update()
        bpy.context.view_layer.update()
        counted.clear()
        assert live.flush() == [obj.name], obj.pip.status
        assert counted.reads.get(a.name) == 1  # the solid and the looks from one evaluated mesh
        if step:  # B was kept by the first step's rebuild
            assert b.name not in counted.reads and counted.polyhedra == 1, (counted.reads, counted.polyhedra)
        assert_end_is(obj, 0, a)
        assert_end_is(obj, 1, b)
    for edit in ("geometry", "transform"):
        if edit == "geometry":
            for vertex in b.data.vertices:
                vertex.co.z *= 1.7
            b.data.update()
        else:
            b.location.x += 0.4
        bpy.context.view_layer.update()
        counted.clear()
        assert live.flush() == [obj.name], obj.pip.status
        assert counted.reads.get(b.name) == 1 and counted.polyhedra == 1  # B read and built again, A reused
        assert_end_is(obj, 1, b)
        assert_end_is(obj, 0, a)
        assert obj.pip.stat_mid_volume == pytest.approx(mid_reference(a, b), rel=VOLUME_RTOL)


def test_a_rebuild_outside_live_update_reads_every_source(made, live, monkeypatch):
    """kinds.rebuild from an operator or the API reads every source again, even right after a live rebuild
    kept B's read; only what depends on arrays that are the same to the byte is kept (core.kept, #13)."""
    a, b, obj = made
    a.data.vertices[0].co *= 1.1
    a.data.update()
    bpy.context.view_layer.update()
    assert live.flush() == [obj.name]
    counted = Counted(monkeypatch)
    addon_part("kinds").rebuild(obj, bpy.context.evaluated_depsgraph_get())
    assert counted.reads == {a.name: 1, b.name: 1} and counted.polyhedra == 0
