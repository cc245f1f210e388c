"""The rigid motion that carries the PIP from A's place to B's (paper section 5), as 4×4 matrices (no bpy).

The PIP is built with B' = M·B. Its object transform goes from the identity at t = 0 to M⁻¹ at t = 1, so the
shape is A in place at the start and M⁻¹·B' = B in place at the end.
"""
import numpy as np
from scipy.spatial.transform import Rotation

#: Motion kinds: identifier, label, description.
KINDS = [
    ("NONE", "None", "The object does not move: the PIP ends as B aligned onto A"),
    ("RIGID", "Rigid", "Undo the alignment over time: rotate by quaternion slerp about A's centroid while moving "
                       "to B's place. With Alignment None nothing moves: the object stays, the shape travels"),
    ("SCREW", "Screw", "Undo the alignment over time along the screw axis of the motion (Chasles). With "
                       "Alignment None nothing moves: the object stays, the shape travels"),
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


#: Iterations of the weighted rotation mean: each is a Gauss-Newton step, and rotations a few radians apart
#: converge to 1e-12 in well under this many.
MEAN_ITERATIONS = 32


def blended_motion(kind, ends, pivot, weights):
    """4×4 transform of a family of k controls: the motion from control 0's place (``ends[0]``, the identity)
    to each control's place ``ends[i]``, blended by the controls' weights (a Bézier PIP's or patch's).

    With two controls it is motion_matrix(kind, ends[1], pivot, weights[1]), the plain PIP's motion (slerp or
    screw). With more, for RIGID and SCREW alike: the rotation is the weighted geodesic mean of the ends'
    rotations (the rotation that the weighted mean of the others' log-rotations about it is zero for; for
    rotations about one axis, the weighted mean angle), and the pivot moves to Σ wᵢ·endsᵢ(pivot), so with
    one weight 1 the transform is exactly that control's end.
    """
    if kind == "NONE":
        return np.eye(4)
    weights = np.asarray(weights, dtype=np.float64)
    if len(ends) == 2:
        return motion_matrix(kind, ends[1], pivot, weights[1])
    rotations = Rotation.from_matrix(np.array([end[:3, :3] for end in ends]))
    mean = rotations[int(np.argmax(weights))]
    for _ in range(MEAN_ITERATIONS):
        step = (weights[:, None] * (mean.inv() * rotations).as_rotvec()).sum(axis=0)
        mean = mean * Rotation.from_rotvec(step)
        if np.linalg.norm(step) < 1e-13:
            break
    rotation = mean.as_matrix()
    target = sum(w * (end[:3, :3] @ pivot + end[:3, 3]) for w, end in zip(weights, ends))
    return _affine(rotation, target - rotation @ pivot)
