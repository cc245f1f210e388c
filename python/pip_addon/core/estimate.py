"""Cheap estimate of a PIP's size before building it, to warn before a long build (no bpy).

For convex A and B the faces of C are: one per face of A, one per face of B (fewer where faces are parallel)
and one per crossing of an edge arc of A's Gauss map with an edge arc of B's. An edge's arc is as long as
its exterior dihedral angle, so the arc networks have total lengths L_A = Σ angles of A and L_B likewise. By
Poincaré's formula of integral geometry on the sphere, two arc networks of lengths L_A and L_B cross on
average L_A·L_B / (2π²) times over all relative rotations (check: two great circles, 2π each, cross twice).
So F_C ≈ F_A + F_B + L_A·L_B / (2π²): exact in expectation for a randomly rotated B, and an upper bound
for the merging cases (parallel faces and edges only remove faces). It costs one pass over the loops per
operand (in pipcore).
"""
import numpy as np

from .interpolate import FaceLimit, build_arguments, build_polyhedron, monitored, native


def gauss_arc_length(mesh):
    """Σ over edges of the exterior dihedral angle (radians): the total length of the Gauss-map arcs.

    pipcore.gauss_arc_length, one pass over the loops; edges without an opposite loop are skipped.
    """
    return float(native().gauss_arc_length(mesh.vertices, mesh.face_sizes, mesh.face_indices))


def estimated_faces(mesh_a, mesh_b):
    """Estimated face count of PIP(A, B): F_A + F_B + L_A·L_B / (2π²) (see the module docstring)."""
    crossings = gauss_arc_length(mesh_a) * gauss_arc_length(mesh_b) / (2.0 * np.pi ** 2)
    return int(round(len(mesh_a.face_sizes) + len(mesh_b.face_sizes) + crossings))


def estimated_faces_of(meshes):
    """Estimated face count of Σ wᵢ·Pᵢ of convex meshes: Σ Fᵢ + Σ_{i<j} Lᵢ·Lⱼ / (2π²).

    The Gauss map of the sum is the overlay of all k arc networks, whose crossings come in pairs of
    networks, each pair crossing L_i·L_j / (2π²) times on average (as for two operands above).
    """
    lengths = [gauss_arc_length(mesh) for mesh in meshes]
    crossings = sum(lengths[i] * lengths[j] for i in range(len(lengths)) for j in range(i))
    return int(round(sum(len(mesh.face_sizes) for mesh in meshes) + crossings / (2.0 * np.pi ** 2)))


def estimated_general_faces_of(meshes, limit=None):
    """Estimated face count of Σ wᵢ·Pᵢ by the general method, for non-convex shapes (the formula above is
    for convex ones: five 8×6 tori side by side make 66,028 faces where it says 2,889).

    A general combination completes every event with the locally supporting features of each other shape,
    so adding a shape multiplies the face count by about the same factor whatever else is there (about 7× per
    torus above, from three shapes on). From three shapes on, pipcore leaves out tuples another one covers
    (general.cpp, covered_by_a_face), so the factor is measured between three and four shapes: with
    B = P₀ + P₁ + P₂, F ≈ F(B) · Π_l F(B + P_l) / F(B) for l ≥ 3. For three or four shapes this is the build
    itself; for more it costs k − 3 builds of four shapes (about 0.2 s each for five tori, a 2 s build), each
    stopped past ``limit`` faces (then the estimate is at least the limit, and says so by exceeding it).
    Meshes that are no valid polyhedron (several loose parts, say) get the convex formula. k = 2: the convex
    formula.
    """
    if len(meshes) <= 2:
        return estimated_faces_of(meshes)
    try:
        shapes = [build_polyhedron(mesh) for mesh in meshes]
    except ValueError:
        return estimated_faces_of(meshes)
    try:
        with monitored(limit=limit):
            base = _general_faces(shapes[:3])
            factors = [_general_faces(shapes[:3] + [shape]) / base for shape in shapes[3:]]
    except FaceLimit:
        return max(int(limit) + 1, estimated_faces_of(meshes))
    return int(round(base * np.prod(factors)))


def _general_faces(shapes):
    """Face count of the general combination of the pipcore.Polyhedron ``shapes``."""
    return native().combine(shapes, "general", **build_arguments()).num_faces


#: The estimate of a general combination stops its trial builds past this many faces (a few seconds); its
#: answer is then "more than this", which is past any sensible threshold for asking.
TRIAL_LIMIT = 50_000


def estimated_combination_faces(meshes, method="auto", limit=TRIAL_LIMIT, sequence=False):
    """Estimated face count of Σ wᵢ·Pᵢ built with ``method`` as pipcore picks it: the convex formula when the
    build is convex ("convex", or "auto" and every mesh a convex polyhedron), else the general estimate; for a
    general ``sequence`` (pipcore.sequence) the sum of the neighbouring pairs' estimates."""
    try:
        convex = all(build_polyhedron(mesh).is_convex for mesh in meshes)
    except ValueError:
        convex = True  # not one polyhedron (loose parts): the build pairs parts; the formula is all there is
    if method == "convex" or (method == "auto" and convex):
        return estimated_faces_of(meshes)
    if sequence:
        return sum(estimated_general_faces_of(list(pair), limit) for pair in zip(meshes, meshes[1:]))
    return estimated_general_faces_of(meshes, limit)
