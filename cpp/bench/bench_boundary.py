#!/usr/bin/python3
"""Benchmark: the exact solid C(½) = ½·A ⊕ ½·B, pipcore against OpenSCAD minkowski() and Manifold (#12).

Prints a Markdown table; asserts nothing. In the same run, for each pair: pipcore's build (the general method's
superset for non-convex pairs, the convex PIP for convex ones) and pip.boundary(0.5) where pipcore has it (convex
families; the non-convex boundary is step 3 of #12, not made yet: "—"); OpenSCAD's minkowski() of the two
polyhedra under scale(0.5) (`openscad -o x.stl`, CGAL's exact Nef polyhedra); Manifold's minkowskiSum (npm
manifold-3d, WASM, float32, not exact: not a reference for correctness) of the two meshes scaled by ½, run with
node. Time is wall time of the one call (pipcore: best of --repeat; OpenSCAD and Manifold: one run, their process
start-up included for OpenSCAD, not for Manifold, which times minkowskiSum inside node); memory is the peak
resident set of the process (/usr/bin/time -f %M; pipcore: this Python process's peak, pipcore included).

Pairs: torus 24×12 ⊕ cube (bench_general case 1), torus 10×6 (60 quads) ⊕ the 9-face W prism (the case where
OpenSCAD needs minutes, #12), torus 100×100 ⊕ UV sphere 24×21 (bench_general case 5), and a convex pair (UV sphere
24×12 ⊕ rotated cube) where pipcore's boundary exists.

Run:  PIPCORE_PATH=build/cpp /usr/bin/python3 cpp/bench/bench_boundary.py [--timeout 120] [--skip-openscad]
Manifold: `npm install manifold-3d` in the repository's root (node_modules/ there) or set MANIFOLD_DIR.
"""
import argparse
import json
import os
import pathlib
import re
import resource
import shutil
import signal
import subprocess
import tempfile
import time

import numpy as np

import bench_general as G

pipcore, S = G.pipcore, G.S
REPO = pathlib.Path(__file__).resolve().parents[2]

NODE_SCRIPT = r"""
import {readFileSync} from 'fs';
import {pathToFileURL} from 'url';
const Module = (await import(pathToFileURL(process.argv[2]).href)).default;
const data = JSON.parse(readFileSync(process.argv[3], 'utf8'));
const wasm = await Module();
wasm.setup();
const solid = (s) => new wasm.Manifold(new wasm.Mesh({numProp: 3, vertProperties: new Float32Array(s.v),
                                                       triVerts: new Uint32Array(s.f)}));
const a = solid(data.a), b = solid(data.b);
const start = process.hrtime.bigint();
const sum = a.minkowskiSum(b);
const volume = sum.volume();
const ms = Number(process.hrtime.bigint() - start) / 1e6;
console.log(JSON.stringify({ms, volume, triangles: sum.numTri()}));
"""


def w_prism():
    """A 9-face W prism: a W-shaped heptagon (three reflex corners... two at the top, one in the middle of the
    bottom) extruded to 0.2 high, 0.6 wide."""
    w = [[-0.3, 0.15], [-0.15, -0.15], [0.0, 0.02], [0.15, -0.15], [0.3, 0.15], [0.1, 0.12], [-0.1, 0.12]]
    return S.prism(w, -0.1, 0.1)


def pairs():
    cases = G.cases()
    uv_v, uv_f = S.uv_sphere(24, 12, radius=0.8)
    cube_v, cube_f = S.cube(1.0)
    return [cases[0], ("torus 10×6 ⊕ W prism", G.torus(10, 6), w_prism()), cases[4],
            ("UV sphere 24×12 ⊕ cube (convex)", (uv_v, uv_f),
             (G.moved(cube_v, S.rotation_about((1.0, 2.0, 3.0), 0.4), (0.2, 0.0, 0.1)), cube_f))]


def triangles(faces):
    return [[f[0], f[i], f[i + 1]] for f in faces for i in range(1, len(f) - 1)]


def pipcore_times(a, b, repeat):
    pa, pb = pipcore.Polyhedron(*a), pipcore.Polyhedron(*b)
    best_build, best_boundary, pip = np.inf, np.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        pip = pipcore.interpolate(pa, pb)
        best_build = min(best_build, time.perf_counter() - start)
        if pip.exact:
            start = time.perf_counter()
            boundary = pip.boundary(0.5)
            best_boundary = min(best_boundary, time.perf_counter() - start)
    faces = boundary.num_faces if pip.exact else None
    return pip, best_build, best_boundary if pip.exact else None, faces


def timed_process(command, timeout):
    """(seconds, peak MB, stdout, stderr) of ``command`` under /usr/bin/time, or (reason, None, '', '')."""
    start = time.perf_counter()
    process = subprocess.Popen(["/usr/bin/time", "-f", "MAXRSS %M"] + command, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)  # time's child too, which holds the pipes open
        process.communicate()
        return f"timeout (>{timeout:.0f} s)", None, "", ""
    seconds = time.perf_counter() - start
    peak = re.search(r"MAXRSS (\d+)", err)
    if process.returncode != 0:
        return f"failed ({process.returncode})", None, out, err
    return seconds, int(peak.group(1)) / 1024 if peak else None, out, err


def openscad(a, b, timeout):
    with tempfile.TemporaryDirectory() as tmp:
        scad = pathlib.Path(tmp) / "sum.scad"
        scad.write_text(f"minkowski() {{\nscale(0.5) {G.scad_polyhedron(*a)}\n"
                        f"scale(0.5) {G.scad_polyhedron(*b)}\n}}\n")
        seconds, peak, _, _ = timed_process(["openscad", "-o", str(pathlib.Path(tmp) / "x.stl"), str(scad)], timeout)
        return seconds, peak


def manifold(a, b, timeout):
    root = pathlib.Path(os.environ.get("MANIFOLD_DIR", REPO / "node_modules" / "manifold-3d"))
    if shutil.which("node") is None or not (root / "manifold.js").exists():
        return "not installed", None, None
    with tempfile.TemporaryDirectory() as tmp:
        data = pathlib.Path(tmp) / "pair.json"
        data.write_text(json.dumps({name: {"v": (0.5 * np.asarray(v, dtype=np.float64)).ravel().tolist(),
                                           "f": np.ravel(triangles(f)).tolist()}
                                    for name, (v, f) in (("a", a), ("b", b))}))
        script = pathlib.Path(tmp) / "sum.mjs"
        script.write_text(NODE_SCRIPT)
        seconds, peak, out, err = timed_process(["node", str(script), str(root / "manifold.js"), str(data)], timeout)
        if not isinstance(seconds, float):
            return seconds, None, None
        result = json.loads(out.strip().splitlines()[-1])
        return result["ms"] / 1e3, peak, result["volume"]


def fmt(value):
    if value is None:
        return "—"
    if isinstance(value, str):
        return value
    return f"{value * 1e3:.1f} ms" if value < 1 else f"{value:.1f} s"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("--skip-openscad", action="store_true")
    args = parser.parse_args()
    cpu, cores = G.machine()
    print(f"{cpu}, {cores} cores; OpenSCAD {G.openscad_version() or 'not found'}; timeout {args.timeout:.0f} s\n")
    print("| pair | pipcore build (faces) | boundary(0.5) (faces) | pipcore peak MB | OpenSCAD (MB) | "
          "Manifold minkowskiSum (MB) |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, a, b in pairs():
        pip, build, boundary, faces = pipcore_times(a, b, args.repeat)
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        scad = ("skipped", None) if args.skip_openscad else openscad(a, b, args.timeout)
        seconds, manifold_peak, _ = manifold(a, b, args.timeout)
        mb = lambda m: "" if m is None else f" ({m:.0f})"  # noqa: E731
        print(f"| {name} | {fmt(build)} ({pip.num_faces:,}) | {fmt(boundary)}"
              f"{'' if faces is None else f' ({faces:,})'} | {peak:.0f} | {fmt(scad[0])}{mb(scad[1])} | "
              f"{fmt(seconds)}{mb(manifold_peak)} |", flush=True)


if __name__ == "__main__":
    main()
