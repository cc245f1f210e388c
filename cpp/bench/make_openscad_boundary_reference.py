"""Make the OpenSCAD references of the exact solid C(t) (run once; the output is committed; issue #12: "against
OpenSCAD minkowski() results computed once and stored"): convex pairs for pip.boundary(t)
(tests/python/test_openscad_boundary.py) and non-convex pairs for pipcore.general_boundary
(tests/python/test_openscad_nonconvex.py).

    /usr/bin/python3 cpp/bench/make_openscad_boundary_reference.py [convex|nonconvex] [--only PAIR ...]

(default: both sets; --only remakes the named pairs and keeps the others from the stored files).

Needs numpy, scipy and the Debian package openscad (made with OpenSCAD 2021.01, headless). No pipcore: the
operands come from tests/python/shapes.py and nonconvex.py, so the reference is independent of the code it checks.

For each pair in PAIRS (convex) or NONCONVEX and each t in TS it writes a .scad file

    minkowski() { polyhedron((1-t)·A); polyhedron(t·B); }

with the scaled vertices (also times SCALE, see there) printed with 17 significant digits (the float64 values
themselves, so OpenSCAD and the test start from the same numbers; faces reversed, since OpenSCAD wants them
clockwise seen from outside), and
runs `openscad --export-format binstl -o out.stl file.scad`. Binary STL is the most precise mesh OpenSCAD 2021.01
writes: its ASCII STL and OFF print 6 significant digits, binary STL float32 (24 bits). The triangles' corners
are welded by their exact float32 values (OpenSCAD writes each vertex the same way wherever it appears).

Output, in tests/data, openscad_boundary.* for the convex pairs and openscad_nonconvex.* for the others:
- <name>.npz (compressed): for each pair, the operands before SCALE ("<pair>/a_vertices"
  float64 (N,3), "<pair>/a_sizes", "<pair>/a_indices", the same for b) and for each t the result
  ("<pair>/t<t>/vertices" float32 (V,3), "<pair>/t<t>/triangles" int32 (T,3), outward). For the non-convex
  pairs also each operand's convex pieces (nonconvex.Shape.pieces: "<pair>/a_pieces" float64 (K,3), the pieces'
  vertices one after another, and "<pair>/a_piece_sizes" int32), so that a test can settle a disagreement with
  the union-of-pieces oracle (nonconvex.SumOracle) on exactly these operands.
- <name>.json: what made it (OpenSCAD's version, the command, seconds per run, triangle counts).

OpenSCAD's minkowski() of non-convex operands splits each into convex parts (CGAL's convex decomposition), takes
the hull of every pair's sums and unions them with exact Nef polyhedra: minutes for a few hundred faces, which is
why the non-convex pairs are small (torus 12×8 ⊕ cube: about 80 s per t on this machine, loaded).
"""
import argparse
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
import nonconvex as N  # noqa: E402  (tests/python: non-convex shapes with their convex pieces)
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


def cube(size, rotation, translation):
    return N.convex_shape("cube", S.cube(size)).transformed(rotation, translation)


def nonconvex_pairs():
    """name → (A, B) as nonconvex.Shape: small enough for OpenSCAD to finish each t in about 2 minutes here, and
    in general position where the flat faces are (a flat face of A parallel to a face of B is the case
    general_boundary does not do yet)."""
    rng = np.random.default_rng(20)
    return {
        # Saddle vertices at the notch's reflex corners; the box turned at random.
        "u_prism_turned_box": (N.u_shape().transformed(None, (-1.5, -1.5, -0.5)),
                               cube(0.8, S.random_rotation(rng), (0.3, 0.2, 0.1))),
        # The torus ⊕ cube (bench_general case 1: the cube turned 0.3 about z, moved), smaller.
        "torus12x8_cube": (N.round_torus(12, 8),
                           cube(0.6, S.rotation_about((0.0, 0.0, 1.0), 0.3), (0.2, -0.1, 0.15))),
        # Two non-convex operands: a coarse torus and a smaller one turned at random.
        "tori6x4_turned": (N.round_torus(6, 4), N.round_torus(6, 4, 0.5, 0.2, rotation=S.random_rotation(rng))),
        # The case as Blender stores it (bench_boundary.py's first row): the 24×12 torus in float32.
        "torus24x12_f32_cube": (N.round_torus(24, 12, float32=True),
                                cube(0.6, S.rotation_about((0.0, 0.0, 1.0), 0.3), (0.2, -0.1, 0.15))),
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


def mesh_of(shape):
    """(vertices float64 (N,3), faces) of a library shape or a nonconvex.Shape."""
    vertices, faces = shape.mesh if isinstance(shape, N.Shape) else shape
    return np.asarray(vertices, dtype=np.float64), faces


def store_operands(arrays, name, a, b):
    """The operands' arrays (and the convex pieces of nonconvex.Shape operands) under "<name>/a_..", "<name>/b_.."."""
    for label, shape in (("a", a), ("b", b)):
        vertices, faces = mesh_of(shape)
        sizes, indices = flat(faces)
        arrays[f"{name}/{label}_vertices"] = vertices
        arrays[f"{name}/{label}_sizes"], arrays[f"{name}/{label}_indices"] = sizes, indices
        if isinstance(shape, N.Shape):
            arrays[f"{name}/{label}_pieces"] = np.vstack(shape.pieces).astype(np.float64)
            arrays[f"{name}/{label}_piece_sizes"] = np.array([len(p) for p in shape.pieces], dtype=np.int32)


def make(out_name, pairs, version, only=None):
    """Run OpenSCAD on every pair (or those named in ``only``, keeping the others' stored arrays and runs) at
    every t and write tests/data/<out_name>.npz and .json."""
    if only and not set(only) & set(pairs):
        return
    arrays, runs = {}, {}
    if only:
        with np.load(DATA / f"{out_name}.npz") as stored:
            arrays = {key: stored[key] for key in stored.files if key.split("/")[0] not in only}
        runs = {key: run for key, run in json.loads((DATA / f"{out_name}.json").read_text())["runs"].items()
                if key.split("/")[0] not in only}
    with tempfile.TemporaryDirectory() as tmp:
        for name, (a, b) in pairs.items():
            if only and name not in only:
                continue
            store_operands(arrays, name, a, b)
            a, b = mesh_of(a), mesh_of(b)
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
                print(f"{name} t={t}: {len(triangles)} triangles in {seconds:.2f} s", flush=True)
    DATA.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(DATA / f"{out_name}.npz", **arrays)
    info = {"generator": f"cpp/bench/{Path(__file__).name}", "openscad": version, "scale": SCALE,
            "command": "openscad --export-format binstl -o out.stl in.scad", "ts": list(TS), "runs": runs}
    (DATA / f"{out_name}.json").write_text(json.dumps(info, indent=2) + "\n")
    print(f"-> {DATA / out_name}.npz ({(DATA / f'{out_name}.npz').stat().st_size / 1024:.0f} kB)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sets", nargs="*", choices=["convex", "nonconvex"], default=["convex", "nonconvex"])
    parser.add_argument("--only", nargs="+", default=None, help="remake these pairs only")
    args = parser.parse_args()
    if shutil.which("openscad") is None:
        sys.exit("openscad not found (Debian: apt-get install openscad)")
    version = subprocess.run(["openscad", "--version"], capture_output=True, text=True)
    version = (version.stdout + version.stderr).strip()
    if "convex" in args.sets:
        make("openscad_boundary", PAIRS, version, args.only)
    if "nonconvex" in args.sets:
        make("openscad_nonconvex", nonconvex_pairs(), version, args.only)


if __name__ == "__main__":
    main()
