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

from .interpolate import native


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
