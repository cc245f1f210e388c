"""Build PIPs from plain numpy arrays (no bpy), so this module is testable outside Blender."""
from dataclasses import dataclass

import numpy as np


class NativeModuleError(ImportError):
    """pipcore could not be loaded; the message is the add-on's one-line explanation."""


def native():
    """Return the pipcore module, or raise NativeModuleError with the import guard's message."""
    from .. import NATIVE_ERROR, pipcore
    if pipcore is None:
        raise NativeModuleError(NATIVE_ERROR)
    return pipcore


@dataclass(frozen=True)
class MeshArrays:
    """A polygon mesh as flat arrays: vertices (N,3) float64, face_sizes (F,) int32, face_indices int32."""
    vertices: np.ndarray
    face_sizes: np.ndarray
    face_indices: np.ndarray

    def faces(self):
        """The polygons as lists of vertex indices (the form pipcore.Polyhedron takes)."""
        ends = np.cumsum(self.face_sizes)[:-1]
        return [f.tolist() for f in np.split(self.face_indices, ends)]


@dataclass(frozen=True)
class PipMesh:
    """A PIP as arrays: v0 (t=0) and v1 (t=1), (M,3) float64, and polygons over them, CCW from outside."""
    v0: np.ndarray
    v1: np.ndarray
    face_sizes: np.ndarray
    face_indices: np.ndarray
    method: str
    exact: bool

    def positions(self, t):
        """(M,3) vertex positions at parameter t: (1-t)·v0 + t·v1."""
        return (1.0 - t) * self.v0 + t * self.v1


def build_polyhedron(mesh):
    """Validate and condition a MeshArrays as pipcore.Polyhedron; raises pipcore.GeometryError/ValueError."""
    return native().Polyhedron(np.ascontiguousarray(mesh.vertices, dtype=np.float64), mesh.faces())


def build_pip(mesh_a, mesh_b, method="auto"):
    """PIP(A, B) of two MeshArrays as a PipMesh.

    method: "auto", "convex" or "general" (see pipcore.interpolate). Raises pipcore.GeometryError for invalid
    input (the message starts with "A" or "B"), NotImplementedError for a method that does not exist yet,
    NativeModuleError without pipcore.
    """
    a, b = (_operand(mesh, label) for mesh, label in ((mesh_a, "A"), (mesh_b, "B")))
    result = native().interpolate(a, b, method=method)
    return PipMesh(v0=np.asarray(result.v0, dtype=np.float64), v1=np.asarray(result.v1, dtype=np.float64),
                   face_sizes=np.asarray(result.face_sizes, dtype=np.int32),
                   face_indices=np.asarray(result.face_indices, dtype=np.int32),
                   method=result.method, exact=bool(result.exact))


def _operand(mesh, label):
    """build_polyhedron(mesh), its error messages prefixed with which operand (label "A" or "B") failed."""
    try:
        return build_polyhedron(mesh)
    except ValueError as exc:
        raise type(exc)(f"{label} is not a valid polyhedron: {exc}") from exc
