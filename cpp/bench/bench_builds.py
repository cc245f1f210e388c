#!/usr/bin/python3
"""Benchmark: two builds of pipcore side by side on the benchmark pairs, for a change that must not be slower.

Cases: the pairs of bench_convex_vs_qhull.py (icosphere(k) ⊕ UV sphere 64×32 turned, k = 1..--max-subdiv) and of
bench_general.py (five non-convex pairs, method="general"). For every case and build it prints the median CPU
time of Polyhedron construction (A+B) and of interpolate (the process's CPU time, which the other work on a shared
machine disturbs less than wall time: both are single-threaded), and the peak memory interpolate adds: each measurement
runs in a fresh child process, which builds A and B, reads its peak resident set (ru_maxrss), runs interpolate
once and keeps the result, then reads the peak again; the difference is what interpolate needed above what
building the operands had already touched (0 when it fits in pages freed earlier, so read small values as "below
about a page per allocation"). The builds alternate, --rounds times, and the table shows the medians.
--solid adds the CPU time of the exact solid at ½ (general_boundary(A, B, pip, 0.5) in one thread,
PIPCORE_THREADS=1, for the non-convex pairs); --case NAME (repeatable) runs only the cases named.

Run:  /usr/bin/python3 cpp/bench/bench_builds.py --build before=DIR --build after=DIR [--rounds 3] [--repeat 5]
      [--solid] [--case "torus 24×12 ⊕ cube"]
DIR is a directory holding pipcore*.so (e.g. <repo>/build/cpp). This prints figures; it asserts nothing.
"""
import argparse
import json
import os
import pathlib
import platform
import resource
import statistics
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]


def case_names(max_subdiv):
    general = ["torus 24×12 ⊕ cube", "torus 24×12 ⊕ icosphere(2)", "torus 24×12 ⊕ torus 24×12",
               "torus 48×24 ⊕ torus 50×40", "torus 100×100 ⊕ UV sphere 24×21"]
    return [f"icosphere({k}) ⊕ UV sphere 64×32" for k in range(1, max_subdiv + 1)] + general


def operands(name):
    """(A, B, method) as (vertices, faces) pairs, built exactly as the two benchmarks build them."""
    sys.path.insert(0, str(HERE))
    sys.path.insert(0, str(REPO / "tests" / "python"))
    import shapes as S
    if name.startswith("icosphere("):
        import bench_convex_vs_qhull as Q
        k = int(name[len("icosphere("):name.index(")")])
        return S.icosphere(k), S.transformed(S.uv_sphere(Q.UV_SEGMENTS, Q.UV_RINGS), Q.ROTATION), "auto"
    import bench_general as G
    for case, a, b in G.cases():
        if case == name:
            return a, b, "general"
    raise KeyError(name)


def median_time(fn, repeat):
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return statistics.median(times)


def child(directory, name, repeat, solid):
    sys.path.insert(0, directory)
    sa, sb, method = operands(name)  # imports the benchmarks, which import pipcore from $PIPCORE_PATH
    import pipcore
    assert pathlib.Path(pipcore.__file__).parent == pathlib.Path(directory).resolve(), pipcore.__file__
    a, b = pipcore.Polyhedron(sa[0], sa[1]), pipcore.Polyhedron(sb[0], sb[1])
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    pip = pipcore.interpolate(a, b, method=method)
    peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    faces = pip.num_faces
    del pip
    build = median_time(lambda: (pipcore.Polyhedron(sa[0], sa[1]), pipcore.Polyhedron(sb[0], sb[1])), repeat)
    interp = median_time(lambda: pipcore.interpolate(a, b, method=method), repeat)
    found = {"build": build, "interpolate": interp, "peak_kib": peak_kib, "faces": faces}
    if solid and method == "general":
        pip = pipcore.interpolate(a, b, method=method)
        found["solid"] = median_time(lambda: pipcore.general_boundary(a, b, pip, 0.5), repeat)
    print(json.dumps(found))


def measure(directory, name, repeat, solid):
    env = dict(os.environ, PIPCORE_PATH=str(pathlib.Path(directory).resolve()))
    if solid:
        env["PIPCORE_THREADS"] = "1"  # process time is then the solid's own work, not the threads' waits
    out = subprocess.run([sys.executable, __file__, "--child", directory, name, "--repeat", str(repeat)] +
                         (["--solid"] if solid else []), env=env, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def ms(seconds):
    return f"{seconds * 1e3:.2f} ms"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", action="append", default=[], help="LABEL=DIR holding pipcore*.so (twice or more)")
    ap.add_argument("--rounds", type=int, default=3, help="child processes per build and case, alternating")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per child (median, after a warm-up)")
    ap.add_argument("--max-subdiv", type=int, default=6)
    ap.add_argument("--solid", action="store_true", help="also general_boundary at 1/2 in one thread")
    ap.add_argument("--case", action="append", default=[], help="run only this case (repeatable)")
    ap.add_argument("--child", nargs=2, metavar=("DIR", "CASE"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        return child(args.child[0], args.child[1], args.repeat, args.solid)
    builds = [b.split("=", 1) for b in args.build]
    print(f"- {platform.node()}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}, "
          f"python {platform.python_version()}")
    print("- builds: " + ", ".join(f"{label} = {d}" for label, d in builds))
    print(f"- medians of {args.rounds} child processes per build (each the median of {args.repeat} runs)\n")
    solid_cols = [" | {label} solid"] if args.solid else []
    cols = " | ".join(f"{label} build | {label} interpolate | {label} peak" +
                      "".join(c.format(label=label) for c in solid_cols) for label, _ in builds)
    print(f"| case | faces | {cols} |")
    print("|---|---:|" + "---:|" * ((3 + len(solid_cols)) * len(builds)))
    for name in case_names(args.max_subdiv):
        if args.case and name not in args.case:
            continue
        runs = {label: [] for label, _ in builds}
        for r in range(args.rounds):
            order = builds if r % 2 == 0 else builds[::-1]
            for label, d in order:
                runs[label].append(measure(d, name, args.repeat, args.solid))
        faces = {run["faces"] for label in runs for run in runs[label]}
        cells = []
        for label, _ in builds:
            rs = runs[label]
            cells += [ms(statistics.median(x["build"] for x in rs)),
                      ms(statistics.median(x["interpolate"] for x in rs)),
                      f"{statistics.median(x['peak_kib'] for x in rs) / 1024:.1f} MiB"]
            if args.solid:
                cells.append(ms(statistics.median(x["solid"] for x in rs)) if "solid" in rs[0] else "-")
        print(f"| {name} | {'/'.join(str(f) for f in sorted(faces))} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
