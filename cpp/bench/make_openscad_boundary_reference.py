"""Make the OpenSCAD references of boundary(t) for tests/python/test_openscad_boundary.py (run once; the output is
committed; issue #12: "against OpenSCAD minkowski() results computed once and stored").

    /usr/bin/python3 cpp/bench/make_openscad_boundary_reference.py

Needs numpy, scipy and the Debian package openscad (made with OpenSCAD 2021.01, headless). No pipcore: the
operands come from tests/python/shapes.py, so the reference is independent of the code it checks.

For each convex pair in PAIRS and each t in TS it writes a .scad file

    minkowski() { polyhedron((1-t)·A); polyhedron(t·B); }

with the scaled vertices (also times SCALE, see there) printed with 17 significant digits (the float64 values
themselves, so OpenSCAD and the test start from the same numbers; faces reversed, since OpenSCAD wants them
clockwise seen from outside), and
runs `openscad --export-format binstl -o out.stl file.scad`. Binary STL is the most precise mesh OpenSCAD 2021.01
writes: its ASCII STL and OFF print 6 significant digits, binary STL float32 (24 bits). The triangles' corners
are welded by their exact float32 values (OpenSCAD writes each vertex the same way wherever it appears).

Output, both in tests/data:
- openscad_boundary.npz (compressed): for each pair, the operands before SCALE ("<pair>/a_vertices"
  float64 (N,3), "<pair>/a_sizes", "<pair>/a_indices", the same for b) and for each t the result
  ("<pair>/t<t>/vertices" float32 (V,3), "<pair>/t<t>/triangles" int32 (T,3), outward).
- openscad_boundary.json: what made it (OpenSCAD's version, the command, seconds per run, triangle counts).
"""
import json
import shutil
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "python"))
import reference as ref  # noqa: E402  (tests/python: the test shapes, in plain numpy)
import shapes as S  # noqa: E402
sys.path.insert(0, str(REPO / "cpp" / "bench"))
from scad import scad_polyhedron  # noqa: E402

DATA = REPO / "tests" / "data"
#: OpenSCAD 2021.01 snaps every vertex to a grid of 2^-20 (about 1e-6; its GRID_FINE), which alone moves a unit
#: solid's volume by about 3e-6 relative (measured against Qhull), more than the tolerance. So it is given the
#: operands times 2^10 and its result is divided by 2^10: both exact in binary floating point, and the grid is
#: then 1e-9 of the size, below the float32 rounding of its output (6e-8).
SCALE = 2.0 ** 10
NAME = "openscad_boundary"
TS = (0.25, 0.5, 0.8)


def irregular_hull(seed, count, axes):
    """The convex hull of ``count`` random points in an ellipsoid with half-axes ``axes``, turned at random:
    faces in general position (no two parallel), unlike the library shapes."""
    rng = np.random.default_rng(seed)
    directions = ref.random_directions(rng, count)
    points = directions * rng.uniform(0.6, 1.0, (count, 1)) * np.asarray(axes)
    return ref.convex_hull_shape(points @ S.random_rotation(rng).T)


#: name → (A, B): convex pairs, placed apart and turned so that no face of A is parallel to one of B by accident.
PAIRS = {
    "cube_icosphere2": (S.transformed(S.cube(), S.rotation_about((1, 2, 3), 0.4), (0.3, -0.2, 0.1)),
                        S.transformed(S.icosphere(2, radius=0.8), None, (2.0, 0.0, 0.5))),
    "uvsphere16x8_cone": (S.uv_sphere(16, 8),
                          S.transformed(S.cone(32), S.rotation_about((1, 0, 0), 0.3), (2.0, 0.0, -0.5))),
    "irregular_hulls": (irregular_hull(12, 30, (1.5, 1.0, 0.7)),
                        S.transformed(irregular_hull(13, 24, (0.6, 1.2, 0.9)), None, (1.0, 2.0, 0.0))),
}


def read_binary_stl(path):
    """(vertices (V,3) float32 welded by exact value, triangles (T,3) int32) of a binary STL."""
    data = Path(path).read_bytes()
    count = struct.unpack_from("<I", data, 80)[0]
    records = np.frombuffer(data, dtype=np.dtype([("normal", "<f4", 3), ("corners", "<f4", (3, 3)),
                                                  ("attribute", "<u2")]), count=count, offset=84)
    corners = records["corners"].reshape(-1, 3)
    vertices, inverse = np.unique(corners, axis=0, return_inverse=True)
    return vertices.astype(np.float32), inverse.reshape(-1, 3).astype(np.int32)


def run_openscad(scad, out):
    """Run OpenSCAD on the text ``scad``, writing a binary STL to ``out``; returns the wall time in seconds."""
    source = out.with_suffix(".scad")
    source.write_text(scad)
    start = time.perf_counter()
    run = subprocess.run(["openscad", "--export-format", "binstl", "-o", str(out), str(source)],
                         capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if run.returncode != 0 or not out.exists():
        sys.exit(f"openscad failed ({run.returncode}):\n{run.stderr}")
    return seconds


def flat(faces):
    return (np.array([len(f) for f in faces], dtype=np.int32),
            np.array([i for f in faces for i in f], dtype=np.int32))


def main():
    if shutil.which("openscad") is None:
        sys.exit("openscad not found (Debian: apt-get install openscad)")
    version = subprocess.run(["openscad", "--version"], capture_output=True, text=True)
    version = (version.stdout + version.stderr).strip()
    arrays, runs = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, (a, b) in PAIRS.items():
            for label, (vertices, faces) in (("a", a), ("b", b)):
                sizes, indices = flat(faces)
                arrays[f"{name}/{label}_vertices"] = np.asarray(vertices, dtype=np.float64)
                arrays[f"{name}/{label}_sizes"], arrays[f"{name}/{label}_indices"] = sizes, indices
            for t in TS:
                scad = (f"// C({t}) = {1 - t}·A ⊕ {t}·B, pair {name} (cpp/bench/{Path(__file__).name})\n"
                        f"// Operands times {SCALE:g} (see SCALE).\n"
                        f"minkowski() {{\n{scad_polyhedron((1 - t) * a[0] * SCALE, a[1])}\n"
                        f"{scad_polyhedron(t * b[0] * SCALE, b[1])}\n}}\n")
                out = Path(tmp) / f"{name}_{t}.stl"
                seconds = run_openscad(scad, out)
                vertices, triangles = read_binary_stl(out)
                vertices = (vertices.astype(np.float64) / SCALE).astype(np.float32)  # exact: a power of 2
                arrays[f"{name}/t{t}/vertices"], arrays[f"{name}/t{t}/triangles"] = vertices, triangles
                runs[f"{name}/t{t}"] = {"seconds": round(seconds, 2), "vertices": len(vertices),
                                        "triangles": len(triangles)}
                print(f"{name} t={t}: {len(triangles)} triangles in {seconds:.2f} s")
    DATA.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(DATA / f"{NAME}.npz", **arrays)
    info = {"generator": f"cpp/bench/{Path(__file__).name}", "openscad": version, "scale": SCALE,
            "command": "openscad --export-format binstl -o out.stl in.scad", "ts": list(TS), "runs": runs}
    (DATA / f"{NAME}.json").write_text(json.dumps(info, indent=2) + "\n")
    print(f"-> {DATA / NAME}.npz ({(DATA / f'{NAME}.npz').stat().st_size / 1024:.0f} kB)")


if __name__ == "__main__":
    main()
