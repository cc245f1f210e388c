"""Extended PIPs: Bézier PIPs of any degree and bilinear patches (no bpy).

Σ wᵢ·Pᵢ of k shapes has one structure for all positive weights (DESIGN.md section 2), so one mesh
with k control position arrays (pipcore.Combination.controls) serves every t, or every (u, v). In Blender
(DESIGN.md section 4) control 0 is the Basis and every further control a relative shape key whose value is
that control's weight: Basis + Σₖ wₖ(keyₖ − Basis) = Σᵢ wᵢ·Pᵢ because the weights sum to 1.

The weights are WeightTerms: products of a parameter or its complement raised to a power, times an integer.
The same terms give the driver expressions (plain arithmetic that Blender's simple-expression evaluator runs
without Python) and the numbers a bake writes, so the two cannot drift apart.

Non-convex shapes take the general method (pipcore.combine method "general"): the direct form Σ wᵢ·Pᵢ, e.g.
(1-t)²A ⊕ 2t(1-t)B ⊕ t²C for degree 2, as locally supporting faces whose extra faces lie inside the solid.
"""
import math
import time
from dataclasses import dataclass

import numpy as np

from . import solids
from .interpolate import MeshArrays, build_polyhedron, invalid_operand, native, source_polygons

#: The kinds of extended PIP, as stored in PIP_PG_settings.kind (the plain PIP is "PIP").
KINDS = ("BEZIER", "PATCH")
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
    """The custom properties that drive an extended PIP of ``kind``: ("t",) or ("u", "v")."""
    return ("t",) if kind == "BEZIER" else ("u", "v")


def weight_terms(kind, k):
    """One WeightTerm per control: Bernstein C(n,i)·tⁱ(1-t)ⁿ⁻ⁱ (n = k-1), or the patch's bilinear weights."""
    if kind == "BEZIER":
        n = k - 1
        return [WeightTerm(math.comb(n, i), (("t", False, i), ("t", True, n - i))) for i in range(k)]
    return [WeightTerm(1, (("u", not cu, 1), ("v", not cv, 1))) for cu, cv in PATCH_CORNERS]


def weights(kind, k, parameters):
    """(k,) weights of the controls for ``parameters`` (dict name → value); they sum to 1."""
    return np.array([term.value(parameters) for term in weight_terms(kind, k)])


def middle(kind):
    """The parameters of the middle of the family: t = 0.5, or u = v = 0.5."""
    return {name: 0.5 for name in parameters_of(kind)}


@dataclass
class CombinationMesh:
    """An extended PIP as arrays: controls (k,M,3) float64 and polygons over them, CCW from outside.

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

    @property
    def k(self):
        """Number of control shapes."""
        return len(self.controls)

    def positions(self, parameters):
        """(M,3) vertex positions for ``parameters`` (dict name → value): Σ wᵢ·controls[i]."""
        return np.tensordot(weights(self.kind, self.k, parameters), self.controls, axes=1)


@dataclass
class CombinationResult:
    """The mesh of an extended PIP and figures of its build."""
    mesh: CombinationMesh
    mid_volume: float
    build_ms: float
    exact: bool = True  # the faces are exactly the boundary (convex shapes); else a superset


def material_shapes(face_dims):
    """(F,) the shape each face takes its material from: the first shape (control order) that contributes a
    face to it, else (an edge ⊕ edge face) the first that contributes an edge; 0 if none does."""
    has_face, has_edge = face_dims == 2, face_dims == 1
    first = np.where(has_face.any(axis=1), has_face.argmax(axis=1), has_edge.argmax(axis=1))
    return first.astype(np.int32)


def build(kind, meshes, labels=None, progress=None, method="auto"):
    """CombinationResult of the extended PIP ``kind`` ("BEZIER" or "PATCH") of ``meshes`` (MeshArrays).

    labels name the shapes in messages (default "shape 1", ...). method: "auto" (exact when every shape is
    convex, else general), "convex" or "general", as for a plain PIP. Raises ValueError (pipcore.GeometryError)
    for a missing, open or multi-part shape, or a non-convex one with method "convex"; nothing is partial.
    """
    started = time.perf_counter()
    report = progress or (lambda fraction: None)
    labels = labels or [f"shape {i + 1}" for i in range(len(meshes))]
    _check_count(kind, len(meshes))
    operands = [_operand(mesh, label, method) for mesh, label in zip(meshes, labels)]
    report(0.3)
    polys = [poly for poly, _ in operands]
    combo = native().bezier(polys, method) if kind == "BEZIER" else native().bilinear(*polys, method)
    report(0.9)
    mesh = _mesh_of(kind, combo, operands)
    mid = MeshArrays(vertices=mesh.positions(middle(kind)), face_sizes=mesh.face_sizes,
                     face_indices=mesh.face_indices)
    return CombinationResult(mesh=mesh, mid_volume=solids.volume(mid),
                             build_ms=1000.0 * (time.perf_counter() - started), exact=combo.exact)


def _check_count(kind, count):
    """Raise ValueError unless ``count`` shapes make an extended PIP of ``kind``."""
    if kind not in KINDS:
        raise ValueError(f"unknown extended PIP kind {kind!r} (expected one of {', '.join(KINDS)})")
    if kind == "BEZIER" and count < 2:
        raise ValueError(f"a Bézier PIP needs at least two control shapes ({count} given)")
    if kind == "PATCH" and count != PATCH_CONTROLS:
        raise ValueError(f"a PIP patch needs exactly four shapes ({count} given)")


def _operand(mesh, label, method):
    """(pipcore.Polyhedron, input polygon id of each of its input polygons) of one closed shape."""
    parts = solids.split_parts(mesh)
    if not parts:
        raise ValueError(f"{label} has no faces")
    if len(parts) > 1:
        raise ValueError(f"{label} has {len(parts)} loose parts: a Bézier PIP or patch needs one closed "
                         f"part per shape")
    part, ids = parts[0]
    planar, local = solids.split_nonplanar(part, native().COPLANAR_TOLERANCE)
    try:
        poly = build_polyhedron(planar)
    except ValueError as exc:
        raise invalid_operand(label, exc) from exc
    if method == "convex" and not poly.is_convex:
        raise ValueError(f"{label} is not convex: the Convex method needs convex shapes; choose Automatic or "
                         f"General for non-convex ones")
    return poly, np.asarray(ids)[local]


def _mesh_of(kind, combo, operands):
    """CombinationMesh of a pipcore.Combination, with the input polygon behind every face's features."""
    dims = np.asarray(combo.face_dims, dtype=np.int32).reshape(-1, combo.k)
    features = np.asarray(combo.face_features, dtype=np.int32).reshape(-1, combo.k)
    polygons = np.empty_like(dims)
    for i, (poly, ids) in enumerate(operands):
        local = source_polygons(poly, dims[:, i], features[:, i])
        polygons[:, i] = np.where(local >= 0, ids[np.maximum(local, 0)], -1)
    return CombinationMesh(kind=kind, controls=np.asarray(combo.controls, dtype=np.float64),
                           face_sizes=np.asarray(combo.face_sizes, dtype=np.int32),
                           face_indices=np.asarray(combo.face_indices, dtype=np.int32),
                           face_dims=dims, face_features=features, face_polygons=polygons,
                           face_shape=material_shapes(dims))
