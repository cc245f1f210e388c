"""Build PIPs from plain numpy arrays (no bpy), so this module is testable outside Blender.

It imports pipcore itself: the module the add-on's import guard loaded (registered as sys.modules["pipcore"]),
or, outside Blender, the first pipcore on sys.path (the tests put the build's there).
"""
import importlib
import re
import sys
import threading
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from . import kept
from .family import CombinationMesh, material_shapes


class NativeModuleError(ImportError):
    """pipcore could not be loaded; the message is the add-on's one-line explanation."""


def native():
    """Return the pipcore module, or raise NativeModuleError saying why it is not there."""
    addon = sys.modules.get(__name__.rsplit(".", 2)[0])  # the add-on package, when the core runs inside it
    if getattr(addon, "NATIVE_ERROR", None):
        raise NativeModuleError(addon.NATIVE_ERROR)
    module = sys.modules.get("pipcore")
    if module is not None:
        return module
    try:
        return importlib.import_module("pipcore")
    except ImportError as exc:
        raise NativeModuleError(f"PIP: native module pipcore could not be imported ({exc})") from exc


kept.use_bytes_hash(lambda array: native().hash128(array))  # MurmurHash3 in C++: 5× BLAKE2b (#13)


def native_problem():
    """Why pipcore is not there (the import guard's one-line message), or None when it is."""
    try:
        native()
    except NativeModuleError as exc:
        return str(exc)
    return None


_monitor = threading.local()  # the (progress, cancel) of the builds of this thread, set by monitored()


class FaceLimit(ValueError):
    """A build made more faces than the limit of its monitored() block and was stopped (nothing is partial)."""


@contextmanager
def monitored(progress=None, cancel=None, limit=None):
    """Within the block, every pipcore build of this thread reports progress(faces made) every 4,096 faces and
    stops when the pipcore.CancelToken ``cancel`` is set (or progress returns False), raising pipcore.Cancelled
    with nothing partial; check_cancelled() lets Python steps in between stop too. With ``limit``, a build that
    makes more than ``limit`` faces (each pipcore call counted on its own) stops with FaceLimit."""
    previous = getattr(_monitor, "arguments", {})
    _monitor.arguments = {"progress": _limited(progress, limit) if limit else progress, "cancel": cancel}
    try:
        yield
    finally:
        _monitor.arguments = previous


def _limited(progress, limit):
    """progress(faces) that raises FaceLimit past ``limit`` faces, else passes the count on."""
    def report(faces):
        if faces > limit:
            raise FaceLimit(f"the build was stopped after {faces:,} faces, past its limit of {limit:,}: the "
                            f"shapes make far more faces than estimated (non-convex shapes can)")
        return progress(faces) if progress is not None else None
    return report


def build_arguments():
    """The progress and cancel keyword arguments for a pipcore build on this thread (empty outside monitored)."""
    return getattr(_monitor, "arguments", {})


def check_cancelled():
    """Raise pipcore.Cancelled when the token of the enclosing monitored() block is set."""
    token = build_arguments().get("cancel")
    if token is not None and token.cancelled:
        raise native().Cancelled("the build was cancelled")


def steps(progress):
    """progress(fraction) for a pipeline's steps (None: no report) that first checks for a cancellation."""
    def report(fraction):
        check_cancelled()
        if progress is not None:
            progress(fraction)
    return report


@dataclass(frozen=True)
class MeshArrays:
    """A polygon mesh as flat arrays: vertices (N,3) float64, face_sizes (F,) int32, face_indices int32.

    triangles (T,3) int32 and triangle_polygons (T,) int32, when given, are the tessellation the mesh is drawn
    with (Blender's loop_triangles: the triangles of each polygon, grouped by polygon, in its winding); the
    add-on splits a bent polygon into these, so the solid is the one Blender shows. None: not known.
    """
    vertices: np.ndarray
    face_sizes: np.ndarray
    face_indices: np.ndarray
    triangles: np.ndarray = None
    triangle_polygons: np.ndarray = None
    vertex_ids: np.ndarray = None  # (N,) the source mesh's number of each vertex (a loose part's); None: 0..N-1
    polygon_ids: np.ndarray = None  # (F,) the source mesh's number of each polygon (solids.in_canonical_order)

    def faces(self):
        """The polygons as lists of vertex indices (the form pipcore.Polyhedron takes)."""
        ends = np.cumsum(self.face_sizes)[:-1]
        return [f.tolist() for f in np.split(self.face_indices, ends)]


#: Polyhedra kept by reusing_polyhedra, newest last: [(vertices, face_sizes, face_indices), Polyhedron].
_kept_polyhedra = []
_reusing = [False]
#: How many polyhedra reusing_polyhedra keeps: a drag rebuilds one PIP of A and B, so A's new one and B's.
KEPT_POLYHEDRA = 3


@contextmanager
def reusing_polyhedra():
    """Within the block, build_polyhedron hands out again a Polyhedron it built earlier (in this block or an
    earlier one) from the same arrays, compared element by element, so it can never be another mesh's. Live
    rebuilds use it (issue #13): while the user drags a vertex of A, B's Polyhedron is built once."""
    previous, _reusing[0] = _reusing[0], True
    try:
        yield
    finally:
        _reusing[0] = previous


def forget_polyhedra():
    """Drop the polyhedra reusing_polyhedra kept and every value core.kept keeps (another file was loaded)."""
    _kept_polyhedra.clear()
    kept.forget()


def build_polyhedron(mesh, slot=None):
    """Validate and condition a MeshArrays as pipcore.Polyhedron; raises pipcore.GeometryError/ValueError.

    slot: the role of this mesh in a build (("A", part) for a plain PIP's operand): the Polyhedron is then kept
    (core.kept, by a digest of the three arrays) and handed out again while the arrays are the same, so a
    rebuild builds only the polyhedra of the sources that changed (#13)."""
    arrays = (np.ascontiguousarray(mesh.vertices, dtype=np.float64),
              np.ascontiguousarray(mesh.face_sizes, dtype=np.int32),
              np.ascontiguousarray(mesh.face_indices, dtype=np.int32))
    if slot is not None:
        return kept.kept(("polyhedron", *slot), kept.digest(*arrays),
                         lambda: native().Polyhedron.from_arrays(*arrays))
    if not _reusing[0]:
        return native().Polyhedron.from_arrays(*arrays)
    for i, (earlier, polyhedron) in enumerate(_kept_polyhedra):
        if all(mine.shape == theirs.shape and np.array_equal(mine.view(np.uint8), theirs.view(np.uint8))
               for mine, theirs in zip(arrays, earlier)):
            _kept_polyhedra.append(_kept_polyhedra.pop(i))  # the newest last
            return polyhedron
    polyhedron = native().Polyhedron.from_arrays(*arrays)
    _kept_polyhedra.append((tuple(a.copy() for a in arrays), polyhedron))
    del _kept_polyhedra[:-KEPT_POLYHEDRA]
    return polyhedron


def build_pip(mesh_a, mesh_b, method="auto"):
    """PIP(A, B) of two MeshArrays as a family.CombinationMesh of kind "PIP" (controls: A's end, B's end).

    method: "auto", "convex" or "general" (see pipcore.interpolate). Raises pipcore.GeometryError for invalid
    input (the message starts with "A" or "B"), NativeModuleError without pipcore.
    """
    a, b = (_operand(mesh, label) for mesh, label in ((mesh_a, "A"), (mesh_b, "B")))
    return pip_of_polyhedra(a, b, method)


def pip_of_polyhedra(a, b, method="auto"):
    """PIP(A, B) of two pipcore.Polyhedron as a CombinationMesh (with the input polygons each face comes from)."""
    result = native().interpolate(a, b, method=method, **build_arguments())
    kinds = np.asarray(result.face_kinds, dtype=np.int32)
    dims = np.stack([kinds // 3, kinds % 3], axis=1)
    sources = np.asarray(result.face_sources, dtype=np.int32).reshape(-1, 2)
    polygons = np.stack([source_polygons(a, dims[:, 0], sources[:, 0]),
                         source_polygons(b, dims[:, 1], sources[:, 1])], axis=1)
    controls = np.stack([np.asarray(result.v0, dtype=np.float64), np.asarray(result.v1, dtype=np.float64)])
    return CombinationMesh(kind="PIP", controls=controls, face_sizes=np.asarray(result.face_sizes, dtype=np.int32),
                           face_indices=np.asarray(result.face_indices, dtype=np.int32), face_dims=dims,
                           face_features=sources, face_polygons=polygons, face_shape=material_shapes(dims),
                           exact=bool(result.exact), method=result.method)


def source_polygons(poly, dims, features):
    """Input polygon (F,) behind each feature of ``poly`` of dimension dims (2 face, 1 edge, 0 vertex → -1)."""
    first_input = np.full(poly.num_faces, -1, dtype=np.int32)
    face_map = np.asarray(poly.face_map)
    first_input[face_map[::-1]] = np.arange(len(face_map), dtype=np.int32)[::-1]  # the lowest input wins
    faces = np.where(dims == 2, features, -1)
    edge_rows = dims == 1
    faces[edge_rows] = edge_faces(poly)[features[edge_rows]]
    return np.where(faces >= 0, first_input[np.maximum(faces, 0)], -1).astype(np.int32)


def edge_faces(poly):
    """(E,) one conditioned face next to each edge of ``poly``: the lower-numbered of its two faces."""
    return np.asarray(poly.edge_faces, dtype=np.int32)


#: What to do in Blender about each kind of invalid mesh, keyed by a phrase of pipcore's message.
FIX_HINTS = (
    ("not closed", "in Edit Mode, Select > Select All by Trait > Non Manifold shows the holes; "
                   "Mesh > Clean Up > Fill Holes closes them"),
    ("2-manifold", "Mesh > Clean Up > Merge by Distance joins duplicate vertices; parts that touch along an "
                   "edge or at a vertex must be separated (P > By Loose Parts) or joined by a face; a face inside "
                   "the solid (an Array modifier with Merge leaves one between copies) must be deleted "
                   "(select it, X > Faces)"),
    ("inconsistently oriented", "Mesh > Normals > Recalculate Outside"),
    ("inside-out", "Mesh > Normals > Recalculate Outside (or Flip)"),
    ("zero volume", "a PIP needs a solid: give the mesh thickness (Solidify modifier, applied)"),
    ("intersects itself", "move the parts apart (P > By Loose Parts separates them), or unite them with "
                          "Face > Intersect (Boolean) > Union or a Remesh modifier; a Mirror modifier needs "
                          "Clipping, or its mesh off the mirror plane"),
    ("has no faces", "a PIP needs a closed solid: fill the outline (Edit Mode, Face > Fill or F), or give it "
                     "thickness with a Solidify modifier"),
)

#: "vertex 3", "vertices 4 and 72", "from vertex 3 to 7", "faces 3 and 17": the numbers pipcore names.
_NUMBERED = re.compile(r"\b(vertex|vertices|faces?)\s+(\d+(?:\s*(?:,|and|to)\s*\d+)*)")


def invalid_operand(where, exc, part=None, polygon_ids=None, operand=None):
    """The exception for an invalid operand: pipcore's message, prefixed with which operand, and a hint on
    how to fix the mesh in Blender when there is one.

    part: the MeshArrays pipcore was given, and polygon_ids the source polygon of each of its faces: the
    vertex and face numbers in the message are then the source mesh's own (what Blender shows in Edit Mode
    with Indices on), not the numbers inside one loose part. The exception carries them as ``elements``
    (problem_elements) and the operand's position (0 = A, 1 = B, i = control i) as ``operand``, so the
    add-on can select them for the user.
    """
    text = str(exc)
    if part is not None:
        text = in_source_numbers(text, part.vertex_ids, polygon_ids)
    message = f"{where} is not a valid polyhedron: {text}"
    hint = next((h for phrase, h in FIX_HINTS if phrase in text), None)
    error = type(exc)(f"{message}. To fix: {hint}" if hint else message)
    error.elements = problem_elements(text) if part is not None else None
    error.operand = operand
    return error


def problem_elements(text):
    """{"vertices": [...], "edges": [(u, v), ...], "faces": [...]} that a pipcore message names: "between
    vertices 4 and 72" and "from vertex 3 to 7" are edges (and their vertices), "vertex 9" a vertex,
    "face 5" and "faces 3 and 17" faces."""
    found = {"vertices": [], "edges": [], "faces": []}
    for match in _NUMBERED.finditer(text):
        numbers = [int(n) for n in re.findall(r"\d+", match.group(2))]
        if match.group(1).startswith("face"):
            found["faces"] += numbers
            continue
        found["vertices"] += numbers
        if len(numbers) == 2 and re.search(r"\b(and|to)\b", match.group(2)):
            found["edges"].append(tuple(numbers))
    return found


def in_source_numbers(text, vertex_ids, polygon_ids):
    """``text`` with every vertex and face number pipcore wrote replaced by the source's (None: unchanged)."""
    def renumber(match):
        ids = vertex_ids if match.group(1).startswith("vert") else polygon_ids
        if ids is None:
            return match.group(0)
        numbers = re.sub(r"\d+", lambda n: str(int(ids[int(n.group(0))])) if int(n.group(0)) < len(ids)
                         else n.group(0), match.group(2))
        return f"{match.group(1)} {numbers}"
    return _NUMBERED.sub(renumber, text)


def no_faces(label):
    """The error for an operand with no faces (vertices and edges only, or nothing)."""
    hint = dict(FIX_HINTS)["has no faces"]
    return ValueError(f"{label} has no faces. To fix: {hint}")


def _operand(mesh, label):
    """build_polyhedron(mesh), its error messages prefixed with which operand (label "A" or "B") failed."""
    try:
        return build_polyhedron(mesh)
    except ValueError as exc:
        raise invalid_operand(label, exc, mesh, np.arange(len(mesh.face_sizes)), "AB".find(label[:1])) from exc
