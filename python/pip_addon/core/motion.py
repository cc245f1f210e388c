"""The rigid motion that carries the PIP from A's place to B's (paper section 5), as 4×4 matrices (no bpy).

The PIP is built with B' = M·B. Its object transform goes from the identity at t = 0 to M⁻¹ at t = 1, so the
shape is A in place at the start and M⁻¹·B' = B in place at the end.
"""
import numpy as np
from scipy.spatial.transform import Rotation

#: Motion kinds: identifier, label, description.
KINDS = [
    ("NONE", "None", "The object does not move: the PIP ends as B aligned onto A"),
    ("RIGID", "Rigid", "Rotate by quaternion slerp about A's centroid while moving it linearly to B's place"),
    ("SCREW", "Screw", "Rotate about the screw axis of the motion while sliding along it (Chasles)"),
]

#: Rotations smaller than this (radians) are treated as pure translations by the screw motion, whose axis is
#: then undefined; 1e-9 rad moves a point 1 m away by 1e-9 m, far below float32 resolution.
SCREW_MIN_ANGLE = 1e-9


def motion_matrix(kind, end, pivot, t):
    """4×4 transform at parameter t of the motion from the identity (t=0) to ``end`` (t=1).

    RIGID: rotation slerp(I, R_end, t) about ``pivot`` and the pivot moved linearly to end·pivot.
    SCREW: rotation by t·θ about the screw axis and translation t·s along it. NONE: the identity.
    """
    if kind == "NONE":
        return np.eye(4)
    rotvec = Rotation.from_matrix(end[:3, :3]).as_rotvec()
    rotation = Rotation.from_rotvec(t * rotvec).as_matrix()
    if kind == "SCREW" and np.linalg.norm(rotvec) > SCREW_MIN_ANGLE:
        return _screw(end, rotvec, rotation, t)
    target = end[:3, :3] @ pivot + end[:3, 3]
    return _affine(rotation, pivot + t * (target - pivot) - rotation @ pivot)


def _screw(end, rotvec, rotation, t):
    """Screw motion: x ↦ R(t)(x - p) + p + t·s·k, with k the rotation axis, p on the axis, s the slide."""
    axis = rotvec / np.linalg.norm(rotvec)
    slide = float(axis @ end[:3, 3])
    across = end[:3, 3] - slide * axis
    point = np.linalg.lstsq(np.eye(3) - end[:3, :3], across, rcond=None)[0]
    point -= axis * (axis @ point)  # the axis point nearest the origin
    return _affine(rotation, point - rotation @ point + t * slide * axis)


def _affine(rotation, translation):
    """4×4 from a 3×3 rotation and a translation."""
    matrix = np.eye(4)
    matrix[:3, :3], matrix[:3, 3] = rotation, translation
    return matrix
