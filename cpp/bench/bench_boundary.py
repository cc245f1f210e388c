#!/usr/bin/python3
"""Benchmark: the exact solid C(½) = ½·A ⊕ ½·B, pipcore against OpenSCAD minkowski() and Manifold (#12).

Prints a Markdown table; asserts nothing; nothing in it is hard-coded, so re-run it when pipcore changes. In the
same run, for each pair:
- pipcore, in a child process of its own, twice: in the kernel's default threads (the machine's cores, up to 8:
  the solid's cutting, pair tests and classification run in threads) and in one (PIPCORE_THREADS=1), the way
  OpenSCAD and Manifold's WASM build run (stopped after --timeout; a GeometryError is reported as such): the
  PIP's build (interpolate: the convex PIP, or the general method's superset for a non-convex pair) and the exact
  solid at ½: pip.boundary(0.5) for a convex PIP, pipcore.general_boundary(A, B, pip, 0.5) for a non-convex one
  (best of --repeat while a call takes under a second, else one call);
- OpenSCAD's minkowski() of the two polyhedra scaled by ½ (`openscad --export-format binstl`, CGAL's exact Nef
  polyhedra; one run, its process start-up included);
- Manifold's minkowskiSum (npm manifold-3d, WASM, float32, not exact: not a reference for correctness) of the
  two meshes scaled by ½, run with node (one run, timed inside node around minkowskiSum).
Memory is each process's peak resident set (/usr/bin/time -f %M), start-up included: Python with numpy and
pipcore, OpenSCAD, node with the WASM module. The ratios are the peer's time over pipcore's solid at ½.

Volumes: pipcore's solid's, and OpenSCAD's and Manifold's relative to it. OpenSCAD is run as a user would (and as
#12 timed it): its arithmetic is exact, but it snaps every input vertex to a grid of 2^-20 (about 1e-6 of these
unit-sized meshes) and writes float32, so its volume differs from the exact one by a few 1e-6. (The stored test
references avoid the grid by scaling the operands by 2^10 first, make_openscad_boundary_reference.py; that keeps
all 24 bits of a float32 coordinate instead of 20, and OpenSCAD then took 160-335 s per t instead of tens of
seconds on the float32 torus 24×12 ⊕ cube: the grid is part of its speed.) Manifold's volume is float32 and
approximate (#12: 1.9 % too much on two turned tori): printed, not judged.

Pairs: torus 24×12 ⊕ cube (bench_general case 1: float32 coordinates, as Blender stores them), the same with the
torus in float64 (closed in the first, welded pass; the float32 one needs the exact pass), torus 10×6 (60 quads) ⊕
the 9-face W prism (#12 measured OpenSCAD at 20 minutes on such a case; --slow-timeout), torus 100×100 ⊕ UV sphere
24×21 (bench_general case 5), and a convex pair (UV sphere 24×12 ⊕ rotated cube).

Run:  PIPCORE_PATH=build/cpp /usr/bin/python3 cpp/bench/bench_boundary.py [--timeout 120] [--slow-timeout 1500]
      [--skip-openscad]
Manifold: `npm install manifold-3d` in the repository's root (node_modules/ there) or set MANIFOLD_DIR to the
package's directory.
"""
import argparse
import json
import os
import pathlib
import re
import shutil
import signal
import struct
import subprocess
import sys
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
    """(name, A, B, slow): slow marks the row where OpenSCAD gets --slow-timeout."""
    cases = G.cases()
    uv_v, uv_f = S.uv_sphere(24, 12, radius=0.8)
    cube_v, cube_f = S.cube(1.0)
    torus64 = G.N.round_torus(24, 12)
    return [cases[0] + (False,), ("torus 24×12 in float64 ⊕ cube", (torus64.vertices, torus64.faces), cases[0][2],
                                  False),
            ("torus 10×6 ⊕ W prism", G.torus(10, 6), w_prism(), True), cases[4] + (False,),
            ("UV sphere 24×12 ⊕ cube (convex)", (uv_v, uv_f),
             (G.moved(cube_v, S.rotation_about((1.0, 2.0, 3.0), 0.4), (0.2, 0.0, 0.1)), cube_f), False)]


def triangles(faces):
    return [[f[0], f[i], f[i + 1]] for f in faces for i in range(1, len(f) - 1)]


def mesh_volume(vertices, triangles):
    """Volume enclosed by outward triangles, from the vertices' centroid."""
    p = np.asarray(vertices, dtype=np.float64)
    p = p - p.mean(axis=0)
    t = np.asarray(triangles)
    return float(np.einsum("ij,ij->i", p[t[:, 0]], np.cross(p[t[:, 1]], p[t[:, 2]])).sum() / 6.0)


def best_time(call, repeat):
    """(best wall time, last result) of up to ``repeat`` calls; one call when it takes a second or more."""
    best, result = np.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        result = call()
        best = min(best, time.perf_counter() - start)
        if best >= 1.0:
            break
    return best, result


def pipcore_child(index, repeat):
    """Runs in the child process: print one JSON line with pipcore's times, face counts and volume of pair
    ``index`` (or the GeometryError it raised and when)."""
    _, a, b, _ = pairs()[index]
    pa, pb = pipcore.Polyhedron(*a), pipcore.Polyhedron(*b)
    build, pip = best_time(lambda: pipcore.interpolate(pa, pb), repeat)
    row = {"build": build, "pip_faces": pip.num_faces, "exact": bool(pip.exact)}
    print(json.dumps(row), flush=True)  # so that a timeout of the solid still reports the build
    solid = (lambda: pip.boundary(0.5)) if pip.exact else (lambda: pipcore.general_boundary(pa, pb, pip, 0.5))
    start = time.perf_counter()
    try:
        row["solid"], boundary = best_time(solid, repeat)
    except pipcore.GeometryError as error:
        row["error"], row["solid"] = f"GeometryError: {error}", time.perf_counter() - start
    else:
        row["faces"] = boundary.num_faces
        row["volume"] = mesh_volume(boundary.vertices, triangles(split(boundary.face_sizes, boundary.face_indices)))
    print(json.dumps(row), flush=True)


def split(face_sizes, face_indices):
    indices = np.asarray(face_indices)
    ends = np.cumsum(face_sizes)
    return [indices[e - n:e].tolist() for n, e in zip(np.asarray(face_sizes), ends)]


def pipcore_row(index, repeat, timeout, threads=None):
    """(row dict, peak MB or None) from a child process; the row has "failed" when the solid did not finish
    (timeout or crash), with the build's numbers when the child got that far. threads: PIPCORE_THREADS for the
    child (None: the kernel's default, the machine's cores)."""
    command = [sys.executable, str(pathlib.Path(__file__).resolve()), "--child", str(index), "--repeat", str(repeat)]
    env = dict(os.environ)
    if threads is not None:
        env["PIPCORE_THREADS"] = str(threads)
    seconds, peak, out, err = timed_process(command, timeout, env)
    lines = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    row = lines[-1] if lines else {}
    if not isinstance(seconds, float):
        row["failed"] = f"> {timeout:.0f} s" if seconds.startswith("timeout") else f"{seconds}: {err[-200:]}"
    return row, peak


def timed_process(command, timeout, env=None):
    """(seconds, peak MB, stdout, stderr) of ``command`` under /usr/bin/time, or (reason, None, what it printed
    before it was stopped or failed)."""
    start = time.perf_counter()
    process = subprocess.Popen(["/usr/bin/time", "-f", "MAXRSS %M"] + command, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, start_new_session=True, env=env)
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)  # time's child too, which holds the pipes open
        out, err = process.communicate()
        return f"timeout (>{timeout:.0f} s)", None, out, err
    seconds = time.perf_counter() - start
    peak = re.search(r"MAXRSS (\d+)", err)
    if process.returncode != 0:
        return f"failed ({process.returncode})", None, out, err
    return seconds, int(peak.group(1)) / 1024 if peak else None, out, err


def read_binary_stl(path):
    """(corners (T,3,3) float64) of a binary STL's triangles."""
    data = pathlib.Path(path).read_bytes()
    count = struct.unpack_from("<I", data, 80)[0]
    records = np.frombuffer(data, dtype=np.dtype([("normal", "<f4", 3), ("corners", "<f4", (3, 3)),
                                                  ("attribute", "<u2")]), count=count, offset=84)
    return records["corners"].astype(np.float64)


def openscad(a, b, timeout):
    """(seconds or reason, peak MB, volume of its C(½)) of minkowski() { scale(0.5) A; scale(0.5) B; }."""
    with tempfile.TemporaryDirectory() as tmp:
        scad, stl = pathlib.Path(tmp) / "sum.scad", pathlib.Path(tmp) / "x.stl"
        scad.write_text(f"minkowski() {{\nscale(0.5) {G.scad_polyhedron(*a)}\nscale(0.5) {G.scad_polyhedron(*b)}\n}}\n")
        seconds, peak, _, _ = timed_process(["openscad", "--export-format", "binstl", "-o", str(stl), str(scad)],
                                            timeout)
        if not isinstance(seconds, float):
            return seconds, None, None
        corners = read_binary_stl(stl).reshape(-1, 3)
        return seconds, peak, mesh_volume(corners, np.arange(len(corners)).reshape(-1, 3))


def manifold_root():
    return pathlib.Path(os.environ.get("MANIFOLD_DIR", REPO / "node_modules" / "manifold-3d"))


def manifold(a, b, timeout):
    root = manifold_root()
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


def with_mb(value, peak):
    return fmt(value) + ("" if peak is None else f" ({peak:.0f} MB)")


def ratio(peer, ours, ours_at_least=None):
    """peer / ours; "> x" when the peer timed out, "< x" when pipcore did (ours_at_least: its timeout)."""
    if isinstance(peer, str) and peer.startswith("timeout") and isinstance(ours, float):
        return f"> {float(peer.split('>')[1].split()[0]) / ours:,.0f}×"
    if isinstance(peer, float) and ours is None and ours_at_least:
        return f"< {peer / ours_at_least:,.2g}×"
    return f"{peer / ours:,.1f}×" if isinstance(peer, float) and isinstance(ours, float) else "—"


def relative(volume, ours):
    return "—" if volume is None or ours is None else f"{(volume - ours) / ours:+.1e}"


def pipcore_cells(row):
    """(build cell, solid cell, solid seconds or None, volume or None) of a pipcore row."""
    build = f"{fmt(row['build'])} ({row['pip_faces']:,})" if "build" in row else row["failed"]
    if "failed" in row:
        return build, row["failed"], None, None
    if "error" in row:
        return build, f"{row['error'].split(':')[0]} after {fmt(row['solid'])}", None, None
    return build, f"{fmt(row['solid'])} ({row['faces']:,})", row["solid"], row["volume"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds per tool and row")
    parser.add_argument("--slow-timeout", type=float, default=None,
                        help="OpenSCAD's timeout on the W prism row (default: --timeout)")
    parser.add_argument("--skip-openscad", action="store_true")
    parser.add_argument("--child", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        return pipcore_child(args.child, args.repeat)
    cpu, cores = G.machine()
    package = manifold_root() / "package.json"
    version = json.loads(package.read_text())["version"] if package.exists() else "not found"
    print(f"{cpu}, {cores} cores, load {os.getloadavg()[0]:.1f}; {G.openscad_version() or 'OpenSCAD not found'}; "
          f"manifold-3d {version}; timeout {args.timeout:.0f} s ({args.slow_timeout or args.timeout:.0f} s for "
          f"OpenSCAD on the W prism); pipcore {pipcore.__file__}\n")
    print(f"pipcore's solid in {cores} threads (its default here: the cores), and in 1 (PIPCORE_THREADS=1); "
          "OpenSCAD and Manifold's WASM build run in one.\n")
    print("| pair | faces A, B | pipcore build (faces) | pipcore solid at ½ (faces) | same, 1 thread | pipcore peak | "
          "OpenSCAD minkowski() (peak) | Manifold minkowskiSum (peak) | OpenSCAD / pipcore | Manifold / pipcore | "
          "Manifold / pipcore 1 thread | volume (pipcore) | OpenSCAD's − pipcore's | Manifold's − pipcore's |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for index, (name, a, b, slow) in enumerate(pairs()):
        row, peak = pipcore_row(index, args.repeat, args.timeout)
        build, solid, ours, volume = pipcore_cells(row)
        one, _ = pipcore_row(index, args.repeat, args.timeout, threads=1)
        _, solid_one, ours_one, _ = pipcore_cells(one)
        scad_timeout = args.slow_timeout if slow and args.slow_timeout else args.timeout
        scad = ("skipped", None, None) if args.skip_openscad else openscad(a, b, scad_timeout)
        man = manifold(a, b, args.timeout)
        at_least = args.timeout if "failed" in row and row["failed"].startswith(">") else None
        print(f"| {name} | {len(a[1]):,}, {len(b[1]):,} | {build} | {solid} | {solid_one} | "
              f"{'—' if peak is None else f'{peak:.0f} MB'} | {with_mb(*scad[:2])} | {with_mb(*man[:2])} | "
              f"{ratio(scad[0], ours, at_least)} | {ratio(man[0], ours, at_least)} | "
              f"{ratio(man[0], ours_one, at_least if 'failed' in one else None)} | "
              f"{'—' if volume is None else f'{volume:.9g}'} | "
              f"{relative(scad[2], volume)} | {relative(man[2], volume)} |", flush=True)


if __name__ == "__main__":
    main()
