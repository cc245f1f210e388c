"""pipcore: Parameterized Interpolating Polyhedra (Kaul & Rossignac) in C++.

A PIP is the family C(t) = (1-t)·A ⊕ t·B. Its faces keep their orientation and each vertex moves on a
straight line from a vertex of A (``v0``) to a vertex of B (``v1``), so one mesh with two vertex arrays
represents the whole animation.
"""
import enum
from typing import Callable, Optional, Sequence
import numpy as np
import numpy.typing as npt

__version__: str
#: Default angular tolerance (radians) for merging neighbouring faces that are coplanar; normals of A and B
#: closer than this are also taken as parallel.
COPLANAR_TOLERANCE: float
#: Relative distance (fraction of the bounding-box diagonal) under which vertices are welded.
WELD_TOLERANCE: float

class GeometryError(ValueError):
    """The input is not a valid closed, oriented 2-manifold polyhedron; the message names the problem."""
    #: what is wrong: "not_closed", "not_manifold", "inconsistent_orientation", "inside_out", "zero_volume",
    #: "degenerate_face", "non_finite", "index_out_of_range", "empty", "not_convex", "unresolvable",
    #: "self_intersecting" ("invalid" when raised from Python)
    problem: str
    #: the vertices and the faces the message names, in the caller's input numbering (empty: the whole mesh)
    vertices: tuple[int, ...]
    faces: tuple[int, ...]

class Cancelled(Exception):
    """A build was cancelled (its CancelToken was set, or its progress callback returned False)."""

class CancelToken:
    """A flag that cancels the builds it is given (cancel=token); any thread may set it while a build runs
    (builds release the GIL), which then checks it every few thousand faces and raises Cancelled."""
    def __init__(self) -> None: ...
    def cancel(self) -> None: ...
    def reset(self) -> None: ...
    @property
    def cancelled(self) -> bool: ...

#: progress(faces): called with the GIL every 4,096 faces made (at least the output's, so far); False cancels.
Progress = Optional[Callable[[int], Optional[bool]]]

class FaceKind(enum.IntEnum):
    """Which features of A and B a PIP face comes from; value = 3·dim(feature of A) + dim(feature of B)."""
    VF = 2  # vertex of A ⊕ face of B
    EE = 4  # edge of A ⊕ edge of B (not parallel)
    EF = 5  # edge of A ⊕ face of B (edge parallel to the face)
    FV = 6  # face of A ⊕ vertex of B
    FE = 7  # face of A ⊕ edge of B
    FF = 8  # face of A ⊕ face of B (parallel faces)

class Polyhedron:
    """A closed, oriented 2-manifold polyhedron, validated and conditioned.

    vertices: (N,3) array-like of finite floats. faces: sequence of index sequences, each a polygon
    counter-clockwise seen from outside. Conditioning welds coincident vertices (WELD_TOLERANCE), merges
    neighbouring faces whose normals differ by less than ``coplanar_tolerance`` radians (faces coplanar
    up to double rounding, 1e-12 rad, are merged even at 0) and removes the vertices left in the middle
    of a straight edge. Raises GeometryError naming the problem (self-intersecting included: see
    self_intersections).
    """
    def __init__(self, vertices: npt.ArrayLike, faces: Sequence[Sequence[int]] | npt.ArrayLike,
                 coplanar_tolerance: float = ..., hull_within_rounding: bool = True) -> None: ...
    @staticmethod
    def from_arrays(vertices: npt.ArrayLike, face_sizes: npt.ArrayLike, face_indices: npt.ArrayLike,
                    coplanar_tolerance: float = ..., hull_within_rounding: bool = True) -> "Polyhedron": ...
    @property
    def vertices(self) -> np.ndarray: ...      # (N,3) float64, conditioned vertices
    @property
    def face_sizes(self) -> np.ndarray: ...    # (F,) int32
    @property
    def face_indices(self) -> np.ndarray: ...  # (sum(face_sizes),) int32, polygons concatenated
    @property
    def edges(self) -> np.ndarray: ...         # (E,2) int32, vertex pairs; index = edge id in face_sources
    @property
    def edge_faces(self) -> np.ndarray: ...    # (E,) int32: the lower-numbered of the two faces of each edge
    @property
    def vertex_map(self) -> np.ndarray: ...    # (N_in,) int32: input vertex -> conditioned vertex, -1 if removed
    @property
    def face_map(self) -> np.ndarray: ...      # (F_in,) int32: input face -> conditioned face it was merged into
    @property
    def is_convex(self) -> bool: ...
    @property
    def replaced_by_hull(self) -> bool: ...    # convex only up to float32 rounding: built from its exact hull
    @property
    def hull_dropped(self) -> int: ...         # input vertices not on that hull
    @property
    def hull_deviation(self) -> float: ...     # how far, at most, the surface lay inside that hull
    @property
    def volume(self) -> float: ...
    @property
    def num_vertices(self) -> int: ...
    @property
    def num_faces(self) -> int: ...

class PIP:
    """The result of interpolate(): polygons over vertex pairs, constant face normals."""
    @property
    def v0(self) -> np.ndarray: ...            # (M,3) float64 positions at t=0 (the A vertex of each pair)
    @property
    def v1(self) -> np.ndarray: ...            # (M,3) float64 positions at t=1 (the B vertex of each pair)
    @property
    def sources(self) -> np.ndarray: ...       # (M,2) int32: (A vertex, B vertex), indices into Polyhedron.vertices
    @property
    def face_sizes(self) -> np.ndarray: ...    # (F,) int32
    @property
    def face_indices(self) -> np.ndarray: ...  # (sum(face_sizes),) int32, indices into v0/v1, CCW from outside
    @property
    def face_normals(self) -> np.ndarray: ...  # (F,3) float64 unit outward normals, constant in t
    @property
    def face_kinds(self) -> np.ndarray: ...    # (F,) int8, FaceKind values
    @property
    def face_sources(self) -> np.ndarray: ...  # (F,2) int32: feature of A, feature of B (vertex/edge/face id by kind)
    @property
    def exact(self) -> bool: ...               # True when the faces are exactly the boundary of C(t), 0<t<1
    @property
    def method(self) -> str: ...               # "convex" or "general"
    @property
    def num_vertices(self) -> int: ...
    @property
    def num_faces(self) -> int: ...
    def positions(self, t: float) -> np.ndarray: ...  # (M,3) float64, (1-t)·v0 + t·v1; ValueError unless 0 <= t <= 1
    def boundary(self, t: float) -> Boundary: ...  # the exact solid C(t); ValueError on a superset (not exact)

def interpolate(a: Polyhedron, b: Polyhedron, method: str = "auto", progress: Progress = None,
                cancel: Optional[CancelToken] = None) -> PIP:
    """PIP(A, B). method: "auto" (convex when both are convex), "convex", or "general".

    "convex" is exact (pip.exact True) and raises GeometryError if an input is not convex; "general" (and
    "auto" on non-convex input) gives the locally supporting tentative faces: they lie in C(t) and cover
    its boundary for every t (pip.exact False). Releases the GIL while building. progress and cancel: see
    Progress and CancelToken; a cancelled build raises Cancelled (or what progress raised), returning nothing.
    combine, bezier and bilinear take them too.
    """

def self_intersections(vertices: npt.ArrayLike, face_sizes: npt.ArrayLike, face_indices: npt.ArrayLike,
                       limit: int = 100) -> np.ndarray:
    """(P, 2) int32: pairs of faces (i < j, sorted) that meet other than along a shared vertex or edge.

    Crossing, touching and coplanar overlap all count; exact, no tolerance, on the faces Polyhedron tests
    (welded within WELD_TOLERANCE, bent faces split as it does): the faces that make it raise GeometryError
    "the polyhedron intersects itself". The mesh need not be closed. At most ``limit`` pairs, smallest first.
    """

class Combination:
    """The structure of Σ wᵢ·Pᵢ of k polyhedra, the same for all positive weights.

    Vertex v sits at Σ wᵢ·controls[i, v]; controls[i, v] is vertex sources[v, i] of shape i. exact: the faces
    are the boundary (convex shapes, method "convex"); else the locally supporting tentative faces, a superset
    whose extra faces lie inside.
    """
    @property
    def k(self) -> int: ...
    @property
    def exact(self) -> bool: ...
    @property
    def controls(self) -> np.ndarray: ...      # (k, M, 3) float64
    @property
    def sources(self) -> np.ndarray: ...       # (M, k) int32, indices into each Polyhedron.vertices
    @property
    def face_sizes(self) -> np.ndarray: ...    # (F,) int32
    @property
    def face_indices(self) -> np.ndarray: ...  # (sum(face_sizes),) int32, CCW seen from outside
    @property
    def face_normals(self) -> np.ndarray: ...  # (F, 3) float64 unit outward normals
    @property
    def face_dims(self) -> np.ndarray: ...     # (F, k) int8: 0 vertex, 1 edge, 2 face of shape i
    @property
    def face_features(self) -> np.ndarray: ... # (F, k) int32: that feature's id in shape i
    @property
    def num_vertices(self) -> int: ...
    @property
    def num_faces(self) -> int: ...
    def positions(self, weights: Sequence[float]) -> np.ndarray: ...  # (M, 3): Σ weights[i]·controls[i]; weights finite, >= 0
    def boundary(self, weights: Sequence[float]) -> Boundary: ...  # the exact solid Σ wᵢ·Pᵢ (exact families only)

class BezierPIP(Combination):
    """Bézier PIP of degree n = k - 1: C(t) = Σ C(n,i)·tⁱ(1-t)ⁿ⁻ⁱ·Pᵢ."""
    @property
    def degree(self) -> int: ...
    def positions(self, t: float) -> np.ndarray: ...  # type: ignore[override]
    def boundary(self, t: float) -> Boundary: ...  # type: ignore[override]

class BilinearPatch(Combination):
    """S(u, v) of four shapes: S(0,0)=a, S(0,1)=b, S(1,0)=c, S(1,1)=d."""
    def positions(self, u: float, v: float) -> np.ndarray: ...  # type: ignore[override]
    def boundary(self, u: float, v: float) -> Boundary: ...  # type: ignore[override]

class Boundary:
    """The exact solid of a convex family at given parameters: a closed, oriented 2-manifold. Faces that
    collapse there are dropped, vertices that coincide there are merged by the shape vertices they come from."""
    vertices: np.ndarray        # (V, 3) float64
    face_sizes: np.ndarray      # (F,) int32
    face_indices: np.ndarray    # (sum(face_sizes),) int32, counter-clockwise seen from outside
    face_normals: np.ndarray    # (F, 3) float64, the family faces' (zeros from combination_boundary)
    face_origins: np.ndarray    # (F,) int32: the family face each face is
    corner_origins: np.ndarray  # (sum(face_sizes),) int32: the family corner behind each corner
    vertex_origins: np.ndarray  # (V,) int32: a family vertex at each vertex
    num_vertices: int
    num_faces: int

def combination_boundary(controls: npt.ArrayLike, sources: npt.ArrayLike, face_sizes: npt.ArrayLike,
                         face_indices: npt.ArrayLike, face_dims: npt.ArrayLike,
                         weights: Sequence[float]) -> Boundary: ...  # Combination.boundary of arrays

def general_boundary(a: Polyhedron, b: Polyhedron, pip: PIP, t: float, progress: Progress = None,
                     cancel: Optional[CancelToken] = None) -> Boundary:
    """The solid of (1-t)·a ⊕ t·b for any closed shapes, 0 < t < 1, from their PIP: its faces at t cut where they
    meet and the pieces with the outside in front kept, every decision exact; points closer than 1e-11 of the
    size are welded at the end (faces bent by rounding leave 1e-16 cracks). Faces are the kept parts of PIP
    faces (face_origins), merged per PIP face where they make one polygon without a hole (may be non-convex);
    vertex_origins is -1 at cut points. ValueError for t outside (0, 1);
    GeometryError if the pieces do not close. Releases the GIL and works in threads (the machine's cores up to 8;
    PIPCORE_THREADS=N sets how many, 1 for none but the caller's; the solid is the same with any number);
    progress(units) on the calling thread every 4,096 units (pieces cut or classified; False cancels), cancel a
    CancelToken: Cancelled. Seconds on a few hundred faces (README)."""

def general_family_boundary(a: Polyhedron, b: Polyhedron, controls: npt.ArrayLike, sources: npt.ArrayLike,
                            face_sizes: npt.ArrayLike, face_indices: npt.ArrayLike, face_dims: npt.ArrayLike,
                            t: float, progress: Progress = None, cancel: Optional[CancelToken] = None) -> Boundary:
    """general_boundary of a PIP given as arrays (controls (2, M, 3), sources (M, 2), face_dims (F, 2): as
    combination_boundary reads them); a and b are the shapes whose general PIP the faces are. Zero face_normals."""

def match_family_faces(vertices: npt.ArrayLike, face_sizes: npt.ArrayLike, face_indices: npt.ArrayLike,
                       family_vertices: npt.ArrayLike, family_face_sizes: npt.ArrayLike,
                       family_face_indices: npt.ArrayLike, face_dims: npt.ArrayLike, match_tolerance: float = 1e-6,
                       on_edge_tolerance: float = 1e-9) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """(face_origins (F,), corner_origins (L,), vertex_origins (V,) int32, fallbacks): the family face, corner and
    vertex (or -1) of each face, corner and vertex of a solid made from a family at some weights (family_vertices
    (M, 3) its vertices there, its faces, face_dims (G, k)): a face takes the parallel family face (normals within match_tolerance) whose
    plane and polygon hold its interior point best; fallbacks counts the faces that found none (the rule:
    pip/face_match.hpp). ValueError for a bad shape, dtype, size or index. GIL released, in threads."""

def combine(shapes: Sequence[Polyhedron], method: str = "auto", progress: Progress = None,
            cancel: Optional[CancelToken] = None) -> Combination:
    """Σ wᵢ·Pᵢ. method: "auto" (convex when every shape is convex), "convex" (exact; GeometryError if a shape
    is not convex) or "general" (the direct sum's locally supporting tentative faces, any closed shapes: they
    lie in Σ wᵢ·Pᵢ and cover its boundary for all positive weights). Releases the GIL."""

def sequence(shapes: Sequence[Polyhedron], method: str = "auto", progress: Progress = None,
             cancel: Optional[CancelToken] = None) -> Combination:
    """Σ wᵢ·Pᵢ for neighbour weights only (at most wᵢ and wᵢ₊₁ non-zero: a PIP sequence's hat weights); method as
    for combine. Convex: combine's exact result. General: each neighbouring pair's superset, completed with one
    supporting feature of every other shape (size the sum of the pairs', not their product); it lies in the sum
    and covers its boundary for neighbour weights only. Releases the GIL."""

def bezier(shapes: Sequence[Polyhedron], method: str = "auto", progress: Progress = None,
           cancel: Optional[CancelToken] = None) -> BezierPIP:
    """The Bézier PIP through control shapes P₀..Pₙ, n = len(shapes) - 1 >= 1; method as for combine."""

def bilinear(a: Polyhedron, b: Polyhedron, c: Polyhedron, d: Polyhedron, method: str = "auto",
             progress: Progress = None, cancel: Optional[CancelToken] = None) -> BilinearPatch:
    """The bilinear patch of four shapes; method as for combine."""

# Measures of raw loop meshes (not conditioned), one pass each, GIL released; ValueError for bad shapes or indices.
def mesh_moments(vertices: npt.ArrayLike, face_sizes: npt.ArrayLike,
                 face_indices: npt.ArrayLike) -> tuple[float, np.ndarray, np.ndarray]:
    """(volume, centroid (3,), covariance (3,3)) of the solid a closed outward mesh bounds (fan tetrahedra
    from the vertex mean); volume 0: the vertex mean and a zero covariance."""

def mesh_parts(vertices: npt.ArrayLike, face_sizes: npt.ArrayLike,
               face_indices: npt.ArrayLike) -> tuple[int, np.ndarray, np.ndarray]:
    """(count, face_part (F,) int32, vertex_part (N,) int32, -1 where unused): loose parts by shared vertices,
    numbered in order of their lowest vertex."""

def opposite_faces(vertices: npt.ArrayLike, face_sizes: npt.ArrayLike, face_indices: npt.ArrayLike) -> np.ndarray:
    """(F,) bool: polygons that cancel in pairs (same vertices, opposite cyclic order), each with the
    lowest-numbered opposite polygon not paired yet."""

def split_bent(vertices: npt.ArrayLike, face_sizes: npt.ArrayLike, face_indices: npt.ArrayLike,
               triangles: npt.ArrayLike, triangle_polygons: npt.ArrayLike, angle: float
               ) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(bent, face_sizes (F',), face_indices, owners (F',), triangle_polygons (T,)), int32: polygons bent beyond
    ``angle`` replaced by their triangles (T, 3) of the given tessellation; owners: the input polygon of each
    output one; triangle_polygons: the output polygon of each triangle of a whole polygon, -1 for a split one.
    bent = 0: nothing split (the arrays are empty)."""

def convex_pieces(vertices: npt.ArrayLike, face_sizes: npt.ArrayLike, face_indices: npt.ArrayLike,
                  angle: float = 1e-5) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """(split, face_sizes (F',), corners (L',), owners (F',)), int32: polygons with a straight corner (within
    ``angle`` radians, or float32 rounding) cut into convex pieces without one, so that Blender's tessellation
    has no zero-area triangle; corners index face_indices, owners the input polygon of each output one. split =
    0: nothing cut (the arrays are empty)."""

def hash128(data: npt.ArrayLike, seed: int = 0) -> bytes:
    """16 bytes: MurmurHash3_x64_128 of the raw bytes of a C-contiguous buffer (not cryptographic)."""

def mesh_edges(face_sizes: npt.ArrayLike, face_indices: npt.ArrayLike, vertex_count: int
               ) -> Optional[tuple[np.ndarray, np.ndarray]]:
    """(edges (E, 2), loop_edges (L,)) int32: the polygons' edges as (lower, higher) vertex in increasing order and
    each corner's edge to its polygon's next corner (Blender's calc_edges edges); None for a zero-length edge."""

def gauss_arc_length(vertices: npt.ArrayLike, face_sizes: npt.ArrayLike, face_indices: npt.ArrayLike) -> float:
    """Σ over edges shared by two polygons of the angle between their Newell normals (radians)."""

def corner_looks(face_sizes: npt.ArrayLike, face_indices: npt.ArrayLike, face_shape: npt.ArrayLike,
                 face_dims: npt.ArrayLike, face_polygons: npt.ArrayLike, middle: npt.ArrayLike,
                 ends: Sequence[npt.ArrayLike], sources: Sequence[object]
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(loops (C,) int32, normals (C, 3), smooth (F,) bool, sharp (S, 2), seam (S, 2), face_normals (F, 3)): the
    source loop every corner of a family takes its looks from, with its normal and edge flags (the rules of the
    add-on's looks.py). ends: k arrays (M,), the source vertex of each family vertex; sources: k objects with
    looks.SourceLooks' array attributes. One pass in C++, GIL released; ValueError for a bad shape or index."""

def exact_vertices(positions: npt.ArrayLike, loop_vertex: npt.ArrayLike, points: npt.ArrayLike) -> np.ndarray:
    """(P,) int32: the vertex some loop uses at exactly each point's position (bit for bit), else -1; all -1
    when two used vertices share a position (a k-d tree must then pick the nearest)."""

# pipcore._testing is a submodule at run time (`import pipcore._testing` works); this stub is one file, so it is
# written as a namespace here.
class _testing:
    """Test oracles of pipcore's general method; not part of the API."""
    @staticmethod
    def interpolate_indexed(a: Polyhedron, b: Polyhedron) -> PIP:
        """The general method through its index on the sphere of directions, whatever the size."""
    @staticmethod
    def interpolate_brute_force(a: Polyhedron, b: Polyhedron) -> PIP:
        """The general method's faces by testing every candidate pair (the test oracle of method="general")."""
    @staticmethod
    def combine_indexed(shapes: Sequence[Polyhedron]) -> Combination:
        """The general method through its index on the sphere of directions, whatever the size."""
    @staticmethod
    def combine_brute_force(shapes: Sequence[Polyhedron]) -> Combination:
        """The general method testing every candidate feature (the test oracle of combine_indexed)."""
    @staticmethod
    def combine_all_tuples(shapes: Sequence[Polyhedron]) -> Combination:
        """The general method keeping the tuples another one covers for all weights (the reference of that rule)."""
