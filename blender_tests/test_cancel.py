"""A cancelled build leaves the file as it was (issue #13): objects, meshes, shape keys, keyframes and the PIP's
figures are the same before and after, whether the build is cancelled through the API (core.interpolate's
monitored block) or through the operators' worker thread (objects.Capture, BuildThread, Replay), which is
what Esc does in the UI."""
import bpy
import numpy as np
import pytest

from helpers import addon_part, pip_object, run_pip, select_pair

VALUE_PATH = 'key_blocks["PIP"].value'


def big_pair():
    """A = icosphere(4), B = UV sphere 40 × 50 (a PIP of about 6,000 faces: the kernel reports at least once)."""
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4)
    a = bpy.context.active_object
    bpy.ops.mesh.primitive_uv_sphere_add(segments=40, ring_count=50, location=(3.0, 0.5, 0.2),
                                         rotation=(0.3, -0.5, 0.8))
    return a, bpy.context.active_object


@pytest.fixture
def pip():
    """(A, B, the PIP object Create PIP made from them)."""
    a, b = big_pair()
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    obj = pip_object()
    fcurve = addon_part("compat").find_fcurve(obj.data.shape_keys.animation_data, VALUE_PATH)
    fcurve.keyframe_points[1].co = (70.0, 1.0)  # a user's edit, which a rebuild would keep and a bug might not
    return a, b, obj


def state():
    """Everything a build could change: datablock names, every mesh's geometry and keys, keyframes, figures."""
    compat = addon_part("compat")
    meshes = {}
    for mesh in bpy.data.meshes:
        co = np.empty(3 * len(mesh.vertices))
        mesh.vertices.foreach_get("co", co)
        keys = [(k.name, k.value) for k in mesh.shape_keys.key_blocks] if mesh.shape_keys else []
        fcurve = compat.find_fcurve(mesh.shape_keys.animation_data, VALUE_PATH) if mesh.shape_keys else None
        frames = [tuple(p.co) for p in fcurve.keyframe_points] if fcurve else []
        meshes[mesh.name] = (co.tobytes(), len(mesh.polygons), keys, frames, [m.name for m in mesh.materials])
    objects = {o.name: (o.data.name if o.data else None, tuple(map(tuple, o.matrix_world)), o.hide_get(),
                        o.pip.stat_faces, o.pip.stat_build_ms, o.pip.status) for o in bpy.data.objects}
    return objects, meshes, sorted(bpy.data.shape_keys.keys()), sorted(bpy.data.actions.keys())


def test_rebuild_cancelled_by_the_progress_callback_changes_nothing(pip):
    interpolate, kinds = addon_part("core.interpolate"), addon_part("kinds")
    before, calls = state(), []
    with interpolate.monitored(progress=lambda units: calls.append(units) or False):
        with pytest.raises(interpolate.native().Cancelled):
            kinds.rebuild(pip[2], bpy.context.evaluated_depsgraph_get())
    assert calls, "the kernel reported no progress: the cancellation was not tested"
    assert state() == before


def test_rebuild_cancelled_by_a_token_changes_nothing(pip):
    interpolate, kinds = addon_part("core.interpolate"), addon_part("kinds")
    token = interpolate.native().CancelToken()
    token.cancel()
    before = state()
    with interpolate.monitored(cancel=token):
        with pytest.raises(interpolate.native().Cancelled):
            kinds.rebuild(pip[2], bpy.context.evaluated_depsgraph_get())
    assert state() == before


def test_create_cancelled_adds_nothing():
    interpolate, plain = addon_part("core.interpolate"), addon_part("kinds.plain")
    a, b = big_pair()
    before = state()
    with interpolate.monitored(progress=lambda units: False):
        with pytest.raises(interpolate.native().Cancelled):
            plain.create(bpy.context, (a, b))
    assert state() == before


def test_worker_thread_cancelled_changes_nothing(pip):
    """The operators' modal path without the event loop: capture the build, run it on the worker thread,
    cancel it there (as Esc does), and find the file unchanged."""
    objects, kinds = addon_part("objects"), addon_part("kinds")
    before = state()
    capture = objects.Capture()
    with objects.builds_run_by(capture), pytest.raises(objects.Deferred):
        kinds.rebuild(pip[2], bpy.context.evaluated_depsgraph_get())
    assert state() == before  # reading the sources changed nothing
    job = objects.BuildThread(capture.build)
    job.token.cancel()
    job._thread.join()
    assert isinstance(job.error, addon_part("core.interpolate").native().Cancelled)
    assert state() == before


def test_worker_thread_result_replayed_is_the_rebuild(pip):
    objects, kinds = addon_part("objects"), addon_part("kinds")
    obj = pip[2]
    capture = objects.Capture()
    with objects.builds_run_by(capture), pytest.raises(objects.Deferred):
        kinds.rebuild(obj, bpy.context.evaluated_depsgraph_get())
    job = objects.BuildThread(capture.build)
    job._thread.join()
    assert job.error is None and job.units > 0
    with objects.builds_run_by(objects.Replay(job.result)):
        kinds.rebuild(obj, bpy.context.evaluated_depsgraph_get())
    threaded = state()
    kinds.rebuild(obj, bpy.context.evaluated_depsgraph_get())  # at once, on this thread
    direct = state()
    for name in ("objects", "meshes"):
        ours, theirs = threaded[0 if name == "objects" else 1], direct[0 if name == "objects" else 1]
        assert ours.keys() == theirs.keys()
    for name, values in threaded[1].items():
        assert values == direct[1][name], f"mesh {name} differs between the threaded and the direct rebuild"
    assert obj.pip.stat_faces == len(obj.data.polygons) > 5000


def test_operator_from_a_script_builds_at_once(pip):
    # EXEC_DEFAULT (scripts, background mode) never goes modal: the rebuild is done when the call returns
    bpy.context.view_layer.objects.active = pip[2]
    assert bpy.ops.pip.rebuild('EXEC_DEFAULT') == {'FINISHED'}
    assert not pip[2].pip.status.startswith("Rebuild failed")


def test_worker_thread_past_its_face_limit_changes_nothing(pip):
    objects, kinds = addon_part("objects"), addon_part("kinds")
    before = state()
    capture = objects.Capture()
    with objects.builds_run_by(capture), pytest.raises(objects.Deferred):
        kinds.rebuild(pip[2], bpy.context.evaluated_depsgraph_get())
    job = objects.BuildThread(capture.build, limit=1000)  # the PIP has about 6,000 faces
    job._thread.join()
    assert isinstance(job.error, addon_part("core.interpolate").FaceLimit)
    assert state() == before


def test_invoke_sets_a_face_limit_from_the_estimate_and_the_threshold(addon):
    """invoke() of Create PIP on a stand-in (background Blender has no window): no modal build, and a
    face limit of FACE_LIMIT_FACTOR × the larger of the estimate and the preferences' threshold."""
    from types import SimpleNamespace
    operators, plain = addon_part("operators"), addon_part("kinds.plain")
    a, b = big_pair()
    select_pair(a, b)
    stand_in = SimpleNamespace(estimate=0, execute=lambda context: {'FINISHED'})
    assert operators.PIP_OT_interpolate.invoke(stand_in, bpy.context, None) == {'FINISHED'}
    guess = plain.estimate_objects((a, b), bpy.context.evaluated_depsgraph_get())
    threshold = addon_part("preferences").max_faces(bpy.context)
    assert stand_in.use_modal is False  # background mode
    assert stand_in.face_limit == operators.FACE_LIMIT_FACTOR * max(guess, threshold)
