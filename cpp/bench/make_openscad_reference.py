"""Make the OpenSCAD reference for blender_tests/test_openscad_silhouette.py (run once; the output is committed).

    blender -b --factory-startup --python-exit-code 1 --python cpp/bench/make_openscad_reference.py

Needs the Debian package openscad (tested with OpenSCAD 2021.01, which runs headless: no display needed).

What it does:

1. Builds, in Blender, exactly the two operands the test builds (parameters in SCENE below):
   A = bpy.ops.mesh.primitive_torus_add(major_segments=24, minor_segments=12, major_radius=1.0,
       minor_radius=0.35) at the origin, unrotated;
   B = bpy.ops.mesh.primitive_cube_add(size=0.6) at location (0.2, -0.1, 0.15), rotation (0, 0, 0.3) rad.
   The cube is smaller than the brief's example (size 1) on purpose: with size 1 the hole of the torus closes in
   C(0.5) (0.5·inner radius 0.65 = 0.325 < 0.5·half-diagonal 0.707 = 0.354), so the top view would not test the
   hole at all; with size 0.6 the hole stays open (radius ≈ 0.11 to 0.17). The cube is off the origin because
   minkowski() is translation-sensitive: C(0.5) is then shifted by half the cube's offset, which the PIP must
   reproduce. The rotation about z keeps the cube's top and bottom parallel to the torus's mid-plane (a
   degenerate position, as in real scenes) while its sides are in general position.
2. Writes their world-space vertices (float32, as Blender stores them, printed with 9 significant digits: exact)
   as two polyhedron() calls into blender_tests/data/openscad_torus_cube.scad, each under scale(0.5), inside
   minkowski(): C(0.5) = 0.5·A ⊕ 0.5·B. OpenSCAD wants faces clockwise seen from outside, so Blender's
   counter-clockwise polygons are reversed.
3. Runs `openscad -o out.stl openscad_torus_cube.scad` and stores the result.

Storage decision: the STL itself, not masks. OpenSCAD 2021.01 writes an ASCII STL (3,012 triangles here, 38 s
on a shared 2-core EPYC); it is converted to a binary STL (84 + 50 bytes per triangle, 150 kB; float32, which
holds OpenSCAD's 6 printed digits exactly enough) and gzip-compressed: blender_tests/data/openscad_torus_cube.stl.gz,
55 kB, well under the 1 MB budget. Storing the mesh keeps the test independent of render settings (any view,
resolution or camera can be compared later) at the cost of a few hundred kB; masks would be smaller but frozen
to one camera. The parameters used are written next to it, in openscad_torus_cube.json, which the test reads to
build the same scene, so test and reference cannot drift apart.
"""
import gzip
import json
import shutil
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import bpy

sys.path.insert(0, str(Path(__file__).resolve().parent))
from scad import scad_polyhedron  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "blender_tests" / "data"
NAME = "openscad_torus_cube"

#: The scene. Everything the test builds comes from here (via the JSON written next to the STL).
SCENE = {
    "torus": {"operator": "primitive_torus_add",
              "arguments": {"major_segments": 24, "minor_segments": 12, "major_radius": 1.0,
                            "minor_radius": 0.35},
              "location": [0.0, 0.0, 0.0], "rotation": [0.0, 0.0, 0.0]},
    "cube": {"operator": "primitive_cube_add", "arguments": {"size": 0.6},
             "location": [0.2, -0.1, 0.15], "rotation": [0.0, 0.0, 0.3]},
    "t": 0.5,
}


def add(spec, name):
    """Add the primitive described by ``spec`` (a SCENE entry) as an object called ``name``."""
    getattr(bpy.ops.mesh, spec["operator"])(location=spec["location"], rotation=spec["rotation"],
                                            **spec["arguments"])
    obj = bpy.context.active_object
    obj.name = name
    return obj


def world_polyhedron(obj):
    """(world vertices as float32-exact Python floats, polygons as tuples) of obj."""
    matrix = obj.matrix_world
    vertices = [tuple(matrix @ v.co) for v in obj.data.vertices]
    return vertices, [tuple(p.vertices) for p in obj.data.polygons]


def ascii_stl_triangles(text):
    """Triangles (list of 3 vertex tuples) and normals of an ASCII STL."""
    triangles, normals, current = [], [], []
    for line in text.splitlines():
        words = line.split()
        if not words:
            continue
        if words[0] == "facet":
            normals.append(tuple(float(x) for x in words[2:5]))
        elif words[0] == "vertex":
            current.append(tuple(float(x) for x in words[1:4]))
        elif words[0] == "endloop":
            triangles.append(current)
            current = []
    return triangles, normals


def binary_stl(triangles, normals, header):
    """Bytes of a binary STL."""
    out = [header.encode()[:80].ljust(80, b" "), struct.pack("<I", len(triangles))]
    for tri, normal in zip(triangles, normals):
        out.append(struct.pack("<12fH", *normal, *tri[0], *tri[1], *tri[2], 0))
    return b"".join(out)


def main():
    if shutil.which("openscad") is None:
        sys.exit("openscad not found (Debian: apt-get install openscad)")
    version = subprocess.run(["openscad", "--version"], capture_output=True, text=True)
    version = (version.stdout + version.stderr).strip()
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    a, b = add(SCENE["torus"], "A"), add(SCENE["cube"], "B")
    t = SCENE["t"]
    body = "\n".join(f"scale({w}) {scad_polyhedron(*world_polyhedron(obj))}" for w, obj in ((1 - t, a), (t, b)))
    scad = (f"// Made by cpp/bench/make_openscad_reference.py: C({t}) = {1 - t}·A ⊕ {t}·B, A = Blender torus, "
            f"B = Blender cube (world coordinates; parameters in {NAME}.json).\nminkowski() {{\n{body}\n}}\n")
    DATA.mkdir(parents=True, exist_ok=True)
    (DATA / f"{NAME}.scad").write_text(scad)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out.stl"
        start = time.perf_counter()
        run = subprocess.run(["openscad", "-o", str(out), str(DATA / f"{NAME}.scad")], capture_output=True,
                             text=True)
        seconds = time.perf_counter() - start
        print(run.stderr)
        if run.returncode != 0 or not out.exists():
            sys.exit(f"openscad failed ({run.returncode})")
        triangles, normals = ascii_stl_triangles(out.read_text())
    header = f"OpenSCAD minkowski C({t}) torus+cube, {version}"
    (DATA / f"{NAME}.stl.gz").write_bytes(gzip.compress(binary_stl(triangles, normals, header), 9, mtime=0))
    info = dict(SCENE, openscad=version, blender=bpy.app.version_string, triangles=len(triangles),
                openscad_seconds=round(seconds, 2), scad=f"{NAME}.scad", stl=f"{NAME}.stl.gz",
                generator="cpp/bench/make_openscad_reference.py")
    (DATA / f"{NAME}.json").write_text(json.dumps(info, indent=2) + "\n")
    print(f"{len(triangles)} triangles in {seconds:.1f} s -> {DATA / NAME}.stl.gz "
          f"({(DATA / f'{NAME}.stl.gz').stat().st_size / 1024:.0f} kB)")


main()
