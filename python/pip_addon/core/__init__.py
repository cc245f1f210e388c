"""The add-on's geometry side, without bpy: typed numpy helpers around the native module pipcore."""
from .interpolate import MeshArrays, NativeModuleError, PipMesh, build_pip, build_polyhedron, native

__all__ = ["MeshArrays", "NativeModuleError", "PipMesh", "build_pip", "build_polyhedron", "native"]
