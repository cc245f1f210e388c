"""The exact solid of a convex family at one frame, from the arrays its Blender mesh holds (no bpy).

A PIP's mesh keeps the whole family: the Basis and one relative key per further control (the controls), the
polygons, and per face the dimension of each control's feature (the pip_dim_i attributes) and the part pair
it belongs to (pip_pair, a plain PIP of several loose parts). pipcore.combination_boundary drops the faces that
have no area at the frame's weights and merges the vertices that meet there; it merges vertices that come from
the same vertex of every control with a weight, and a vertex of a control is known here by its position: the
controls of a valid polyhedron have distinct positions (pipcore welds closer ones), and two parts' vertices
are kept apart by their part pair, so parts that touch at a vertex stay separate solids.
"""
from dataclasses import dataclass

import numpy as np

from .interpolate import native
from .solids import next_loop


@dataclass
class FamilyArrays:
    """A family as its mesh holds it: controls (k,M,3) float64, face_sizes (F,), face_indices (sum,), face_dims
    (F,k) and face_pairs (F,) (all 0 for one part)."""
    controls: np.ndarray
    face_sizes: np.ndarray
    face_indices: np.ndarray
    face_dims: np.ndarray
    face_pairs: np.ndarray


def vertex_ids(family):
    """(M,k) int32: the id of each vertex's vertex in each control, equal where the part pair and the position in
    that control are (see the module docstring)."""
    m = family.controls.shape[1]
    pair_of_vertex = np.zeros(m, dtype=np.float64)
    pair_of_vertex[family.face_indices] = np.repeat(family.face_pairs, family.face_sizes)
    ids = [np.unique(np.column_stack([pair_of_vertex, control]), axis=0, return_inverse=True)[1].ravel()
           for control in family.controls]
    return np.ascontiguousarray(np.stack(ids, axis=1), dtype=np.int32)


def exact_solid(family, weights):
    """pipcore.Boundary of ``family`` (FamilyArrays of an exact family) at ``weights`` (k,): the closed solid.
    Raises ValueError (pipcore.GeometryError among them) when the arrays are not an exact family's."""
    return native().combination_boundary(family.controls, vertex_ids(family), family.face_sizes,
                                         family.face_indices, family.face_dims, [float(w) for w in weights])


def edge_corners(boundary, family_face_sizes):
    """(L,) for each corner of ``boundary``, the family corner (flat index into the family's face_indices) from
    which the family face's edge runs to the boundary face's next corner: the last of the corners that merged
    into it (corner_origins names the first)."""
    sizes = np.asarray(boundary.face_sizes, dtype=np.int64)
    first = np.asarray(boundary.corner_origins, dtype=np.int64)
    following = first[next_loop(sizes)]  # the first corner of the next one
    family_sizes = np.asarray(family_face_sizes, dtype=np.int64)
    family_starts = np.cumsum(family_sizes) - family_sizes
    origin = np.repeat(np.asarray(boundary.face_origins, dtype=np.int64), sizes)
    start, size = family_starts[origin], family_sizes[origin]
    return start + (following - start - 1) % size
