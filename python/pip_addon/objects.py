"""What every kind of PIP object shares: a new object, a build with progress, the mesh and its attributes,
material slots per face, and the figures of the last build (one path for a plain PIP, a Bézier PIP and a
patch: each is a core.family.CombinationMesh of k controls)."""
import dataclasses
import json
import threading
from contextlib import contextmanager

import bpy
import numpy as np

from . import looks, materials, mesh_io
from .core import solids
from .core.interpolate import check_cancelled, monitored, native
from .guard import quiet

_runner = None  # set by builds_run_by(): what with_progress hands the build to instead of running it


def source_problem(pip, label, source):
    """Why ``source`` cannot be the ``label`` ("source A", "control P1") of the PIP object ``pip``, or None.

    A source deleted with Object > Delete stays in bpy.data (the PIP's pointer still holds it) but is in no
    scene any more: building from it would bring back a shape the user removed.
    """
    if source is None:
        return f"{label} is empty: choose a shape in the PIP panel"
    if source == pip:
        return f"{label} is '{pip.name}' itself: a PIP cannot be built from itself"
    if not source.users_scene:
        return f"{label} '{source.name}' was deleted from the scene: choose another shape in the PIP panel"
    if source.type != 'MESH':
        return f"{label} ('{source.name}') is a {source.type.lower()}, not a mesh"
    return None


def check_sources(pip, labelled):
    """Raise ValueError for the first (label, source) of ``labelled`` that source_problem refuses."""
    for label, source in labelled:
        problem = source_problem(pip, label, source)
        if problem:
            raise ValueError(problem)


def new_object(context, name):
    """A new, empty mesh object ``name`` in the active collection."""
    obj = bpy.data.objects.new(name, bpy.data.meshes.new(name))
    (context.collection or context.scene.collection).objects.link(obj)
    return obj


def with_progress(window_manager, build):
    """build(progress) with the window manager's progress bar around it (none when window_manager is None);
    inside builds_run_by(runner), runner.run(build) instead."""
    if _runner is not None:
        return _runner.run(build)
    if window_manager is None:
        return build(None)
    window_manager.progress_begin(0.0, 1.0)
    try:
        return build(window_manager.progress_update)
    finally:
        window_manager.progress_end()


@contextmanager
def builds_run_by(runner):
    """Within the block, with_progress gives every build to ``runner`` (a Capture or a Replay)."""
    global _runner
    previous, _runner = _runner, runner
    try:
        yield runner
    finally:
        _runner = previous


class Deferred(BaseException):
    """Raised by Capture: the build was taken to run on a worker thread; nothing was written to the file. A
    BaseException, so that the operators' `except Exception` (report and cancel) lets it through."""


class Capture:
    """A runner that keeps the build instead of running it and stops the caller with Deferred. Every kind reads
    its sources before it builds and writes only after, so the file is as it was."""

    def __init__(self):
        self.build = None

    def run(self, build):
        self.build = build
        raise Deferred()


class Replay:
    """A runner that returns what the worker thread built from the same sources: its result, or its error
    raised again (so the operator reports it as it would have without the thread)."""

    def __init__(self, result, error=None):
        self.result, self.error = result, error

    def run(self, build):
        if self.error is not None:
            raise self.error
        return self.result


class BuildThread:
    """build(progress) of a Capture on a worker thread (no bpy there), cancellable through ``token`` and
    stopped past ``limit`` faces (core.interpolate.FaceLimit; None: no limit).

    fraction (the pipeline's steps) and units (faces the kernel made) are for the UI to show; after the thread
    ends, result or error (pipcore.Cancelled when cancelled) is set.
    """

    def __init__(self, build, limit=None):
        self.token = native().CancelToken()
        self.fraction, self.units, self.result, self.error = 0.0, 0, None, None
        self._thread = threading.Thread(target=self._work, args=(build, limit), name="PIP build", daemon=True)
        self._thread.start()

    @property
    def done(self):
        return not self._thread.is_alive()

    def _work(self, build, limit):
        try:
            with monitored(progress=self._count, cancel=self.token, limit=limit):
                self.result = build(self._step)
        except BaseException as exc:  # noqa: BLE001 — handed to the main thread, which reports it
            self.error = exc

    def _step(self, fraction):
        self.fraction = fraction
        check_cancelled()

    def _count(self, units):
        self.units = units


def in_mesh_order(obj, result):
    """The BuildResult ``result`` with its family's vertices and polygons numbered as in obj's mesh when it is
    that mesh up to their numbering (core.solids.renumbering), else ``result`` itself. A PIP built before session
    14 followed its sources' polygon order, a rebuild now reads them in one order (solids.in_canonical_order) and
    gives the same PIP numbered otherwise; numbered as the mesh, apply_mesh keeps the mesh and what the user
    added to it. Costs nothing when the polygons are already the mesh's (every drag step that keeps them)."""
    family, mesh = result.mesh, obj.data
    if (mesh is None or mesh.is_editmode or len(mesh.polygons) != len(family.face_sizes)
            or len(mesh.vertices) != family.controls.shape[1]):
        return result
    sizes, indices = mesh_io.polygon_loops(mesh)
    if np.array_equal(sizes, family.face_sizes) and np.array_equal(indices, family.face_indices):
        return result
    stored = mesh_io.read_family(mesh)
    if stored is None or stored.controls.shape != family.controls.shape:
        return result
    as_stored = family.controls.astype(np.float32).astype(np.float64)  # the mesh holds float32 positions
    found = solids.renumbering((_vertex_rows(as_stored), family.face_sizes, family.face_indices),
                               (_vertex_rows(stored.controls), sizes, indices))
    if found is None:
        return result
    vertex, polygon = found
    controls = np.empty_like(family.controls)
    controls[:, vertex] = family.controls
    renumbered = dataclasses.replace(
        family, controls=controls, face_sizes=sizes.astype(np.int32), face_indices=indices.astype(np.int32),
        **{name: getattr(family, name)[polygon] for name in ("face_dims", "face_features", "face_polygons",
                                                              "face_shape")})
    pairs = None if result.face_pairs is None else result.face_pairs[polygon]
    return dataclasses.replace(result, mesh=renumbered, face_pairs=pairs)


def _vertex_rows(controls):
    """(M, 3k) each vertex's positions in all k controls, one row per vertex."""
    return np.ascontiguousarray(np.transpose(controls, (1, 0, 2)).reshape(controls.shape[1], -1))


def apply_mesh(obj, result, key_names, polygon_materials, offsets, edge_faces=None, new_materials=(),
               source_looks=None):
    """Put the BuildResult ``result`` into obj: its mesh with the shape keys, face attributes, the material
    slot of every face (materials.indices) and, given the sources' looks.SourceLooks, their normals, UVs and
    attributes (looks.pip_looks), and their vertex groups (mesh_io.write_vertex_groups, which keeps the user's
    own). Returns the mesh.

    When obj's mesh already has the result's polygons (mesh_io.keeps_topology: every live drag step that keeps
    the PIP's structure, a rebuild of unchanged sources), that mesh is kept and only its positions and the
    looks that changed are written (#13); it keeps its edges, its own attributes and everything else. Otherwise
    obj gets a new mesh (mesh_io.replace_family_mesh)."""
    family = result.mesh
    pip_looks = looks.pip_looks(family, source_looks, looks.alignments(result)) if source_looks else None
    mesh = obj.data
    kept = not new_materials and mesh_io.keeps_topology(mesh, family, key_names, pip_looks)
    # a new mesh takes the group names with it: the user's own come back with their weights
    groups = mesh_io.vertex_group_state(obj, read_weights=not kept, users_only=pip_looks is not None)
    if kept:
        mesh_io.write_family_positions(mesh, family)
    else:
        mesh = mesh_io.replace_family_mesh(obj, family, key_names, new_materials)
    if pip_looks is not None:
        mesh_io.write_looks(mesh, pip_looks, family.interior_positions(), fresh=not kept)  # and mesh.update()
    else:
        mesh.update()
    mesh_io.write_vertex_groups(obj, pip_looks.groups if pip_looks else None, groups, fresh=not kept,
                                active=pip_looks.active_group if pip_looks else "")
    mesh_io.set_face_ints(mesh, "pip_shape", family.face_shape)
    for i in range(family.k):
        mesh_io.set_face_ints(mesh, f"pip_dim_{i}", family.face_dims[:, i])
        mesh_io.set_face_ints(mesh, f"pip_source_{i}", family.face_features[:, i])
    mesh_io.set_material_indices(mesh, materials.indices(family, polygon_materials, offsets, len(mesh.materials),
                                                         edge_faces), kept)
    return mesh


def store_figures(settings, result):
    """Vertices, faces, exactness, build time, mid volume, parts and status of ``result`` (no callbacks)."""
    family = result.mesh
    with quiet():
        settings.stat_vertices, settings.stat_faces = family.controls.shape[1], len(family.face_sizes)
        settings.stat_exact, settings.stat_build_ms = result.exact, result.build_ms
        settings.stat_mid_volume = result.mid_volume
        settings.stat_parts = (result.parts[0], result.parts[-1])  # of the first and the last shape
        settings.status = f"Built {len(family.face_sizes)} faces in {result.build_ms:.0f} ms" + (
            f"; {result.note}" if result.note else "")


#: The collection hidden sources move into, so that they do not fill the Outliner (#14); marked by the custom
#: property SOURCES_MARK, so a renamed one is still found.
SOURCES_COLLECTION = "PIP Sources"
SOURCES_MARK = "pip_sources"
#: Custom property of a moved source: the names of the scene's collections it was in (JSON), for show_sources.
HOME_PROPERTY = "pip_collections"


def scene_collections(scene):
    """Every collection of ``scene``'s hierarchy, its own master collection first."""
    found, pending = [], [scene.collection]
    while pending:
        collection = pending.pop(0)
        if collection not in found:
            found.append(collection)
            pending.extend(collection.children)
    return found


def sources_collection(scene, create=False):
    """The scene's PIP Sources collection (excluded from renders), made and linked when ``create``; or None."""
    found = next((c for c in scene.collection.children if c.get(SOURCES_MARK)), None)
    if found is None and create:
        found = bpy.data.collections.new(SOURCES_COLLECTION)
        found[SOURCES_MARK] = True
        found.hide_render = True
        scene.collection.children.link(found)
    return found


def hide_sources(scene, view_layer, sources):
    """Hide the sources (viewport, render) and move them from the scene's collections into its PIP Sources
    collection, remembering where they were (HOME_PROPERTY) unless an earlier PIP moved them already."""
    home = sources_collection(scene, create=True)
    ours = scene_collections(scene)
    for source in sources:
        mine = [c for c in source.users_collection if c in ours and c != home]
        if HOME_PROPERTY not in source:
            source[HOME_PROPERTY] = json.dumps([c.name for c in mine])
        if home not in source.users_collection:
            home.objects.link(source)
        for collection in mine:
            collection.objects.unlink(source)
        if source.name in view_layer.objects:
            source.hide_set(True)
        source.hide_render = True


def show_sources(scene, view_layer, sources):
    """Undo hide_sources: put each source back into the collections it was in (the scene's own collection when
    none of them is left), visible and rendered; drop the PIP Sources collection once it is empty."""
    home = sources_collection(scene)
    ours = {c.name: c for c in scene_collections(scene)}
    for source in sources:
        names = json.loads(source.get(HOME_PROPERTY, "[]"))
        targets = [ours[name] for name in names if name in ours] or [scene.collection]
        for collection in targets:
            if collection.objects.get(source.name) is None:
                collection.objects.link(source)
        if home is not None and home.objects.get(source.name) is not None:
            home.objects.unlink(source)
        if HOME_PROPERTY in source:
            del source[HOME_PROPERTY]
        if source.name in view_layer.objects:
            source.hide_set(False)
        source.hide_render = False
    if home is not None and not home.objects and not home.children:
        bpy.data.collections.remove(home)


def show_result(context, obj, sources):
    """Select only ``obj`` and make it active (the API has hidden the sources)."""
    for selected in context.selected_objects:
        selected.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj
