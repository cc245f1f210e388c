"""A family of shapes as arrays (no bpy): k control position arrays over one set of polygons, and weights.

Σ wᵢ·Pᵢ of k shapes has one structure for all positive weights (docs/design.md, "One structure for all
weights"), so one mesh with k control position arrays (pipcore.Combination.controls) serves every t, or every
(u, v). A plain PIP is the family of k = 2 with weights (1 - t, t), a Bézier PIP of degree k - 1 the
Bernstein weights, a patch the bilinear ones, a sequence (PIP Sequence) the hat functions of s ∈ [0, k-1].
In Blender control 0 is the Basis and every further control a relative shape key whose value is that
control's weight: Basis + Σₖ wₖ(keyₖ − Basis) = Σᵢ wᵢ·Pᵢ because the weights sum to 1.

The weights are WeightTerms: products of a parameter or its complement raised to a power, times an integer.
The same terms give the driver expressions (plain arithmetic that Blender's simple-expression evaluator runs
without Python) and the numbers a bake writes, so the two cannot drift apart.
"""
import math
from dataclasses import dataclass, field

import numpy as np

#: The kinds of family, as stored in PIP_PG_settings.kind: a plain PIP, a Bézier PIP, a patch, a sequence.
KINDS = ("PIP", "BEZIER", "PATCH", "SEQUENCE")
#: The kinds built from an ordered list of control shapes (a plain PIP has sources A and B).
EXTENDED_KINDS = ("BEZIER", "PATCH", "SEQUENCE")
#: Number of control shapes of a patch: S(0,0), S(0,1), S(1,0), S(1,1).
PATCH_CONTROLS = 4
#: The patch's corners in control order, as (u, v), the paper's S(0,0)=A, S(0,1)=B, S(1,0)=C, S(1,1)=D.
PATCH_CORNERS = ((0, 0), (0, 1), (1, 0), (1, 1))


@dataclass(frozen=True)
class WeightTerm:
    """coefficient · Π factor, each factor (parameter, complement, exponent): x^e, or (1-x)^e if complement."""
    coefficient: int
    factors: tuple

    def expression(self):
        """The term as an expression Blender evaluates without Python (pow, *, - only; no ** operator)."""
        parts = [] if self.coefficient == 1 else [str(self.coefficient)]
        for name, complement, exponent in self.factors:
            inner = f"1-{name}" if complement else name
            if exponent == 1:
                parts.append(f"({inner})" if complement else inner)
            elif exponent > 1:
                parts.append(f"pow({inner},{exponent})")
        return "*".join(parts) or "1"

    def value(self, parameters):
        """The term's value for ``parameters`` (a dict name → float)."""
        result = float(self.coefficient)
        for name, complement, exponent in self.factors:
            x = parameters[name]
            result *= (1.0 - x if complement else x) ** exponent
        return result


def parameters_of(kind):
    """The parameters of a family of ``kind``: ("t",) for a PIP or Bézier PIP, ("u", "v") for a patch, ("s",)
    for a sequence (s = i at shape Pᵢ; a sequence keys its weights directly, s only names a point of it)."""
    return {"PATCH": ("u", "v"), "SEQUENCE": ("s",)}.get(kind, ("t",))


def weight_terms(kind, k):
    """One WeightTerm per control: Bernstein C(n,i)·tⁱ(1-t)ⁿ⁻ⁱ (n = k-1; a PIP is n = 1: 1-t and t), or the
    patch's bilinear weights."""
    if kind != "PATCH":
        n = k - 1
        return [WeightTerm(math.comb(n, i), (("t", False, i), ("t", True, n - i))) for i in range(k)]
    return [WeightTerm(1, (("u", not cu, 1), ("v", not cv, 1))) for cu, cv in PATCH_CORNERS]


def weights(kind, k, parameters):
    """(k,) weights of the controls for ``parameters`` (dict name → value); they sum to 1."""
    if kind == "SEQUENCE":
        return hat_weights(k, parameters["s"])
    return np.array([term.value(parameters) for term in weight_terms(kind, k)])


def hat_weights(k, s):
    """(k,) the hat functions max(0, 1 - |s - i|) of a sequence of k shapes at s ∈ [0, k-1] (clamped): between
    shapes i and i+1 only those two are non-zero, 1 - (s - i) and s - i, so the segment is PIP(Pᵢ, Pᵢ₊₁)."""
    s = min(max(float(s), 0.0), k - 1.0)
    return np.maximum(0.0, 1.0 - np.abs(s - np.arange(k)))


def middle(kind):
    """The parameters of the middle of the family: t = 0.5, or u = v = 0.5; a sequence: halfway P0 → P1."""
    return {name: 0.5 for name in parameters_of(kind)}


def interior_weights(kind, k):
    """(k,) weights at which every control counts (no face of the family collapses): the middle's, or equal
    weights for a sequence, whose middle has only two non-zero weights."""
    return np.full(k, 1.0 / k) if kind == "SEQUENCE" else weights(kind, k, middle(kind))


@dataclass
class CombinationMesh:
    """A family as arrays: controls (k,M,3) float64 and polygons over them, CCW from outside.

    Per face (F,k): face_dims (0 vertex, 1 edge, 2 face of shape i), face_features (that feature's id in
    the conditioned shape i), face_polygons (the input polygon of shape i behind it: the face itself, a
    polygon next to the edge, -1 for a vertex). face_shape (F,): the shape whose material the face takes
    (see material_shapes).
    """
    kind: str
    controls: np.ndarray
    face_sizes: np.ndarray
    face_indices: np.ndarray
    face_dims: np.ndarray
    face_features: np.ndarray
    face_polygons: np.ndarray
    face_shape: np.ndarray
    exact: bool = True  # the faces are exactly the boundary (convex shapes); else a superset
    method: str = ""    # which construction made it: pipcore's "convex" or "general" ("+"-joined for parts)

    @property
    def k(self):
        """Number of control shapes."""
        return len(self.controls)

    def positions(self, parameters):
        """(M,3) vertex positions for ``parameters`` (dict name → value): Σ wᵢ·controls[i]."""
        return np.tensordot(weights(self.kind, self.k, parameters), self.controls, axes=1)

    def interior_positions(self):
        """(M,3) vertex positions at interior_weights, where no face is degenerate (for normals and looks)."""
        return np.tensordot(interior_weights(self.kind, self.k), self.controls, axes=1)


def material_shapes(face_dims):
    """(F,) the shape each face takes its material from: the first shape (control order) that contributes a
    face to it, else (an edge ⊕ edge face) the first that contributes an edge; 0 if none does."""
    has_face, has_edge = face_dims == 2, face_dims == 1
    first = np.where(has_face.any(axis=1), has_face.argmax(axis=1), has_edge.argmax(axis=1))
    return first.astype(np.int32)


@dataclass
class BuildResult:
    """A built family and the figures of its build, for every kind.

    A plain PIP also has: face_pairs (F,) the part pair of each face, pairs used, parts (of A, of B), the
    alignment M (B' = M·B) and pivot (A's solid centroid, the centre of the motion's rotation), a note, and
    the size estimate.
    """
    mesh: CombinationMesh
    mid_volume: float
    build_ms: float
    note: str = ""
    face_pairs: np.ndarray = None
    pairs: list = field(default_factory=list)
    parts: tuple = (1, 1)
    alignment: np.ndarray = field(default_factory=lambda: np.eye(4))
    pivot: np.ndarray = field(default_factory=lambda: np.zeros(3))
    estimate: int = 0

    @property
    def exact(self):
        """The faces are exactly the boundary (convex shapes); else a superset with inner faces."""
        return self.mesh.exact
