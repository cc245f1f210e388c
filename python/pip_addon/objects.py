"""What every kind of PIP object shares: a new object, a build with progress, the mesh and its attributes,
material slots per face, and the figures of the last build (one path for a plain PIP, a Bézier PIP and a
patch: each is a core.family.CombinationMesh of k controls)."""
import bpy

from . import looks, materials, mesh_io
from .core.family import middle
from .guard import quiet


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
    """build(progress) with the window manager's progress bar around it (none when window_manager is None)."""
    if window_manager is None:
        return build(None)
    window_manager.progress_begin(0.0, 1.0)
    try:
        return build(window_manager.progress_update)
    finally:
        window_manager.progress_end()


def apply_mesh(obj, result, key_names, polygon_materials, offsets, edge_faces=None, new_materials=(),
               source_looks=None):
    """Put the BuildResult ``result`` into obj: new mesh data with its shape keys, face attributes, the
    material slot of every face (materials.indices) and, given the sources' looks.SourceLooks, their normals,
    UVs and attributes (looks.pip_looks). Returns the new mesh."""
    family = result.mesh
    mesh = mesh_io.replace_family_mesh(obj, family, key_names, new_materials)
    if source_looks:
        mesh_io.write_looks(mesh, looks.pip_looks(family, source_looks, looks.alignments(result)),
                            family.positions(middle(family.kind)))
    mesh_io.set_face_ints(mesh, "pip_shape", family.face_shape)
    for i in range(family.k):
        mesh_io.set_face_ints(mesh, f"pip_dim_{i}", family.face_dims[:, i])
        mesh_io.set_face_ints(mesh, f"pip_source_{i}", family.face_features[:, i])
    mesh_io.set_material_indices(mesh, materials.indices(family, polygon_materials, offsets, len(mesh.materials),
                                                         edge_faces))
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


def show_result(context, obj, sources):
    """Hide the sources (viewport and render), select only ``obj`` and make it active."""
    for source in sources:
        source.hide_set(True)
        source.hide_render = True
    for selected in context.selected_objects:
        selected.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj
