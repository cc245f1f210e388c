"""Test shapes for pipcore, in pure numpy.

Every builder returns ``(vertices, faces)``: ``vertices`` an (N,3) float64 array, ``faces`` a list of lists of
vertex indices, each polygon counter-clockwise seen from outside (so its Newell normal points outwards).
Polygonal faces are kept as polygons (cube quads, cylinder caps, cone base, UV-sphere quads) because merging
them is part of what pipcore must get right; ``triangulate`` splits them for the conditioning tests.

Nothing here calls pipcore: the shapes and their closed-form volumes are independent of the code under test.
"""
import math

import numpy as np


# ---------------------------------------------------------------------------------------------- helpers

def random_rotation(rng):
    """A uniformly distributed rotation matrix (QR of a Gaussian matrix, signs fixed, det +1)."""
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def rotation_about(axis, angle):
    """Rotation matrix for ``angle`` radians about ``axis`` (Rodrigues)."""
    k = np.asarray(axis, dtype=np.float64)
    k = k / np.linalg.norm(k)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * kx + (1.0 - math.cos(angle)) * (kx @ kx)


def to_float32(vertices):
    """Round coordinates to float32 and back, the way a Blender mesh stores them."""
    return np.asarray(vertices, dtype=np.float32).astype(np.float64)


def transformed(shape, rotation=None, translation=(0.0, 0.0, 0.0), float32=False):
    """``shape`` rotated (row vectors: v @ R.T) then translated, optionally rounded to float32.

    A proper rotation keeps the faces' orientation; for a reflection use ``point_reflection``.
    """
    v, f = shape
    v = np.asarray(v, dtype=np.float64)
    if rotation is not None:
        v = v @ np.asarray(rotation, dtype=np.float64).T
    v = v + np.asarray(translation, dtype=np.float64)
    if float32:
        v = to_float32(v)
    return v, [list(face) for face in f]


def point_reflection(shape, center=(0.0, 0.0, 0.0)):
    """The shape mirrored through ``center`` (x -> 2c - x); faces reversed since a reflection flips them."""
    v, f = shape
    c = np.asarray(center, dtype=np.float64)
    return 2.0 * c - np.asarray(v, dtype=np.float64), [list(reversed(face)) for face in f]


def triangulate(shape):
    """Fan-triangulate every polygon (valid for the convex polygons built here); orientation is kept."""
    v, f = shape
    tris = []
    for face in f:
        for i in range(1, len(face) - 1):
            tris.append([face[0], face[i], face[i + 1]])
    return np.array(v, dtype=np.float64), tris


def flipped(shape, which=None):
    """Reverse the orientation of the faces listed in ``which`` (all faces when None)."""
    v, f = shape
    which = set(range(len(f))) if which is None else set(which)
    return np.array(v, dtype=np.float64), [list(reversed(face)) if i in which else list(face)
                                           for i, face in enumerate(f)]


def _orient_outward(v, faces, center=None):
    """Orient each face of a shape that is star-shaped about ``center`` so its normal points away from it."""
    c = v.mean(axis=0) if center is None else np.asarray(center, dtype=np.float64)
    out = []
    for face in faces:
        p = v[face]
        n = newell_normal(p)
        out.append(list(face) if np.dot(n, p.mean(axis=0) - c) > 0 else list(reversed(face)))
    return out


def newell_normal(points):
    """Newell's (unnormalised) normal of a polygon: twice its vector area."""
    p = np.asarray(points, dtype=np.float64)
    q = np.roll(p, -1, axis=0)
    return np.array([np.sum((p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2])),
                     np.sum((p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0])),
                     np.sum((p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1]))])


# ---------------------------------------------------------------------------------------------- prisms

def regular_polygon(n, radius=1.0, phase=0.0):
    """(n,2) vertices of a regular n-gon, counter-clockwise, vertex k at angle phase + 2πk/n."""
    a = phase + 2.0 * np.pi * np.arange(n) / n
    return np.stack([radius * np.cos(a), radius * np.sin(a)], axis=1)


def prism(polygon, z0=-1.0, z1=1.0):
    """Extrusion of a simple counter-clockwise 2D polygon (any shape, convex or not) from z0 to z1.

    Vertices: bottom ring 0..n-1, top ring n..2n-1. Faces: the two caps as single polygons, then one quad
    per polygon edge.
    """
    p = np.asarray(polygon, dtype=np.float64)
    n = len(p)
    bottom = np.column_stack([p, np.full(n, float(z0))])
    top = np.column_stack([p, np.full(n, float(z1))])
    v = np.vstack([bottom, top])
    faces = [list(range(n - 1, -1, -1)), list(range(n, 2 * n))]
    for k in range(n):
        k1 = (k + 1) % n
        faces.append([k, k1, n + k1, n + k])
    return v, faces


def box(extents=(2.0, 2.0, 2.0), center=(0.0, 0.0, 0.0)):
    """Axis-aligned box with the given edge lengths, six quads."""
    ex, ey, ez = (0.5 * float(e) for e in extents)
    cx, cy, cz = (float(c) for c in center)
    rect = [(cx - ex, cy - ey), (cx + ex, cy - ey), (cx + ex, cy + ey), (cx - ex, cy + ey)]
    return prism(rect, cz - ez, cz + ez)


def box_volume(extents):
    return float(np.prod(extents))


def cube(size=2.0, center=(0.0, 0.0, 0.0)):
    """Axis-aligned cube of edge ``size`` (default [-1,1]^3), six quads."""
    return box((size, size, size), center)


def triangulated_cube(size=2.0, center=(0.0, 0.0, 0.0)):
    """The cube with each quad split into two triangles (12 faces)."""
    return triangulate(cube(size, center))


def rotated_cube(rotation, size=2.0, float32=True):
    """A cube under an arbitrary rotation, rounded to float32 by default like a Blender mesh."""
    return transformed(cube(size), rotation, float32=float32)


def cylinder(n=32, radius=1.0, height=2.0, phase=0.0):
    """Cylinder along z centred at the origin: n side quads and two n-gon caps (one polygon each)."""
    return prism(regular_polygon(n, radius, phase), -0.5 * height, 0.5 * height)


def cylinder_volume(n, radius=1.0, height=2.0):
    return 0.5 * n * radius * radius * math.sin(2.0 * math.pi / n) * height


def cone(n=16, radius=1.0, height=2.0, phase=0.0):
    """Cone along z: n-gon base at z=0 as one polygon, apex at (0, 0, height), n side triangles."""
    base = np.column_stack([regular_polygon(n, radius, phase), np.zeros(n)])
    v = np.vstack([base, [[0.0, 0.0, float(height)]]])
    faces = [list(range(n - 1, -1, -1))] + [[k, (k + 1) % n, n] for k in range(n)]
    return v, faces


def cone_volume(n, radius=1.0, height=2.0):
    return 0.5 * n * radius * radius * math.sin(2.0 * math.pi / n) * height / 3.0


def l_prism(size=2.0, height=1.0):
    """A non-convex L-shaped prism: an L of three unit squares (of side size/2) extruded along z."""
    s, h = float(size), 0.5 * float(size)
    poly = [(0.0, 0.0), (s, 0.0), (s, h), (h, h), (h, s), (0.0, s)]
    return prism(poly, 0.0, float(height))


# ---------------------------------------------------------------------------------------------- platonic

def tetrahedron(scale=1.0):
    """Regular tetrahedron inscribed in the cube [-scale, scale]^3 (alternate corners)."""
    v = scale * np.array([[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]])
    faces = _orient_outward(v, [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]], center=(0.0, 0.0, 0.0))
    return v, faces


def tetrahedron_volume(scale=1.0):
    return 8.0 / 3.0 * scale ** 3  # the cube (2s)^3 minus four corner tetrahedra of (2s)^3/6 each


def octahedron(radius=1.0):
    """Regular octahedron with vertices at ±radius on the axes."""
    r = float(radius)
    v = np.array([[r, 0, 0], [-r, 0, 0], [0, r, 0], [0, -r, 0], [0, 0, r], [0, 0, -r]], dtype=np.float64)
    faces = [[x, y, z] for x in (0, 1) for y in (2, 3) for z in (4, 5)]
    return v, _orient_outward(v, faces, center=(0.0, 0.0, 0.0))


def octahedron_volume(radius=1.0):
    return 4.0 / 3.0 * radius ** 3


# ---------------------------------------------------------------------------------------------- spheres

def uv_sphere(segments=32, rings=16, radius=1.0):
    """Blender's UV sphere: ``segments`` meridians, ``rings`` latitude bands; quads plus pole triangles.

    Vertices: south pole, (rings-1) rings of ``segments`` vertices from south to north, north pole.
    """
    polar = np.pi * np.arange(1, rings) / rings                 # from the south pole
    azim = 2.0 * np.pi * np.arange(segments) / segments
    z = -np.cos(polar)
    r = np.sin(polar)
    ring_pts = np.stack([np.outer(r, np.cos(azim)), np.outer(r, np.sin(azim)),
                         np.repeat(z[:, None], segments, axis=1)], axis=2).reshape(-1, 3)
    v = radius * np.vstack([[[0.0, 0.0, -1.0]], ring_pts, [[0.0, 0.0, 1.0]]])
    south, north = 0, len(v) - 1

    def idx(i, j):  # ring i (0 = southernmost), segment j
        return 1 + i * segments + (j % segments)

    faces = []
    for j in range(segments):
        faces.append([south, idx(0, j + 1), idx(0, j)])
        for i in range(rings - 2):
            faces.append([idx(i, j), idx(i, j + 1), idx(i + 1, j + 1), idx(i + 1, j)])
        faces.append([idx(rings - 2, j), idx(rings - 2, j + 1), north])
    return v, faces


def _icosahedron():
    """Unit icosahedron oriented like Blender's: vertices at the poles (0,0,±1), two rings of five."""
    zr, rr = 1.0 / math.sqrt(5.0), 2.0 / math.sqrt(5.0)
    up = [(rr * math.cos(a), rr * math.sin(a), zr) for a in np.radians(72.0 * np.arange(5))]
    lo = [(rr * math.cos(a), rr * math.sin(a), -zr) for a in np.radians(36.0 + 72.0 * np.arange(5))]
    v = np.array([(0.0, 0.0, 1.0)] + up + lo + [(0.0, 0.0, -1.0)])
    top, bottom = 0, 11
    U = lambda k: 1 + k % 5   # noqa: E731  upper ring, at 72k degrees
    L = lambda k: 6 + k % 5   # noqa: E731  lower ring, at 36 + 72k degrees
    faces = []
    for k in range(5):
        faces += [[top, U(k), U(k + 1)], [U(k), L(k), U(k + 1)], [L(k), L(k + 1), U(k + 1)],
                  [bottom, L(k + 1), L(k)]]
    return v, _orient_outward(v, faces, center=(0.0, 0.0, 0.0))


def icosphere(subdivisions=2, radius=1.0, float32=False):
    """Blender's icosphere: subdivisions=1 is the icosahedron; each further level splits every triangle in
    four and pushes the new edge midpoints onto the sphere (20·4^(k-1) faces)."""
    if subdivisions < 1:
        raise ValueError("subdivisions must be >= 1")
    v, faces = _icosahedron()
    verts = [tuple(p) for p in v]
    for _ in range(subdivisions - 1):
        mid = {}

        def midpoint(a, b):
            key = (a, b) if a < b else (b, a)
            if key not in mid:
                m = (np.asarray(verts[a]) + np.asarray(verts[b])) * 0.5
                verts.append(tuple(m / np.linalg.norm(m)))
                mid[key] = len(verts) - 1
            return mid[key]

        new_faces = []
        for a, b, c in faces:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            new_faces += [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
        faces = new_faces
    v = radius * np.array(verts, dtype=np.float64)
    if float32:
        v = to_float32(v)
    return v, faces


# ---------------------------------------------------------------------------------------------- mesh facts

def signed_volume(vertices, faces):
    """Signed volume of a closed polygon mesh (polygons fanned from their first vertex)."""
    v = np.asarray(vertices, dtype=np.float64)
    total = 0.0
    for face in faces:
        p0 = v[face[0]]
        a = v[face[1:-1]] - p0
        b = v[face[2:]] - p0
        total += np.dot(p0, np.cross(a, b).sum(axis=0))
    return total / 6.0
