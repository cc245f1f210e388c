"""Rigid alignment of B onto A before the sum (paper section 5), as 4×4 matrices M with B' = M·B (no bpy).

A translation never changes the volume of a Minkowski sum, so the centroid alignment only shortens the
motion; the rotation is what makes the mid shape C(0.5) small. The objective of every choice here is
``mid_volume(R)``: the volume of C(0.5) with B rotated by R about its centroid and moved onto A's centroid.
"""
import itertools

import numpy as np
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

from .solids import moments

#: Alignment methods: identifier, label, description (the property's enum items use these).
METHODS = [
    ("NONE", "None", "B stays where it is"),
    ("CENTROIDS", "Centroids", "Move B's centroid (of the solid) onto A's"),
    ("PRINCIPAL", "Principal Axes", "Also rotate B's principal axes of inertia onto A's, choosing the axis order "
                                    "and signs that give the smallest volume at t = 0.5"),
    ("OPTIMISE", "Optimise", "Search rotations (Nelder-Mead, from the principal axes) for the smallest volume "
                             "at t = 0.5; convex shapes only"),
]

#: Nelder-Mead stops when the rotation vector moves less than this (radians, ~0.06°: below what one sees)...
OPTIMISE_XATOL = 1e-3
#: ...and the volume changes less than this fraction of the start volume.
OPTIMISE_FRTOL = 1e-5
#: Evaluations allowed to the optimiser: each is one PIP build, a few ms for shapes of a few hundred faces.
OPTIMISE_MAXFEV = 120


def rigid(rotation, centre_from, centre_to):
    """4×4 matrix rotating by the 3×3 ``rotation`` about ``centre_from`` and then moving it onto ``centre_to``."""
    matrix = np.eye(4)
    matrix[:3, :3] = rotation
    matrix[:3, 3] = centre_to - rotation @ centre_from
    return matrix


def proper_signed_permutations():
    """The 24 signed permutation matrices with determinant +1 (axis orders and signs of a proper frame)."""
    found = []
    for order in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            matrix = np.zeros((3, 3))
            matrix[range(3), order] = signs
            if np.linalg.det(matrix) > 0:
                found.append(matrix)
    return found


def principal_candidates(mesh_a, mesh_b):
    """The 24 rotations taking B's principal axes (of the solid's inertia) onto A's, one per axis choice."""
    axes_a = np.linalg.eigh(moments(mesh_a)[2])[1]
    axes_b = np.linalg.eigh(moments(mesh_b)[2])[1]
    axes_a *= np.sign(np.linalg.det(axes_a))  # proper frames, so every candidate is a rotation
    axes_b *= np.sign(np.linalg.det(axes_b))
    return [axes_a @ p @ axes_b.T for p in proper_signed_permutations()]


def align(method, mesh_a, mesh_b, mid_volume, convex=True):
    """(M 4×4, status text) for ``method`` (a METHODS identifier).

    mid_volume(R) → volume of C(0.5) for B rotated by R (3×3) about its centroid onto A's centroid; it may
    raise ValueError, which (like ``convex`` False: the optimiser is for convex pairs) falls back to the
    principal axes with a note saying so.
    """
    if method == "NONE":
        return np.eye(4), ""
    centre_a, centre_b = moments(mesh_a)[1], moments(mesh_b)[1]
    if method == "CENTROIDS":
        return rigid(np.eye(3), centre_b, centre_a), ""
    best = min(principal_candidates(mesh_a, mesh_b), key=mid_volume)
    if method == "PRINCIPAL":
        return rigid(best, centre_b, centre_a), ""
    if not convex:
        return rigid(best, centre_b, centre_a), "optimiser is for convex shapes; principal axes used"
    try:
        return rigid(optimised_rotation(best, mid_volume), centre_b, centre_a), ""
    except ValueError as exc:
        return rigid(best, centre_b, centre_a), f"optimiser skipped ({exc}); principal axes used"


def optimised_rotation(start, mid_volume):
    """Nelder-Mead over rotation vectors (relative to ``start``) minimising mid_volume; never worse than start."""
    def objective(vector):
        return mid_volume(Rotation.from_rotvec(vector).as_matrix() @ start)

    start_volume = mid_volume(start)
    result = minimize(objective, np.zeros(3), method="Nelder-Mead",
                      options={"xatol": OPTIMISE_XATOL, "fatol": OPTIMISE_FRTOL * abs(start_volume),
                               "maxfev": OPTIMISE_MAXFEV, "initial_simplex": _simplex(0.3)})
    if result.fun >= start_volume:
        return start
    return Rotation.from_rotvec(result.x).as_matrix() @ start


def _simplex(step):
    """A starting simplex of rotation vectors around zero, ``step`` radians along each axis."""
    return np.vstack([np.zeros(3), step * np.eye(3)])
