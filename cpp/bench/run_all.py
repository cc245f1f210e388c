#!/usr/bin/python3
"""Run every benchmark and write the performance report: docs/performance.md and its plots in docs/img/.

    /usr/bin/python3 cpp/bench/run_all.py [--quick] [--out docs]

1. bench_convex_vs_qhull.py: pipcore's convex PIP against Qhull of all pairwise sums (its table is copied in);
   bench_general.py: the general method against its exhaustive enumeration and OpenSCAD's minkowski();
   superset_size.py: how many of its faces lie on the true boundary; bench_bezier_superset.py: the same for
   Bézier PIPs of k shapes, over t; bench_boundary.py: the exact solid at ½ against OpenSCAD and Manifold
   (Manifold only where `npm install manifold-3d` was run in the repository or MANIFOLD_DIR is set).
2. bench_blender_playback.py in headless Blender: per-frame cost of playing a PIP against a plain mesh of the
   same size and against rebuilding the sum every frame; then, in a fresh Blender, memory per output vertex;
   bench_addon_vs_core.py: one rebuild by the add-on against the core alone.
3. matplotlib plots (Debian python3-matplotlib): perf_construction.png and perf_playback.png.

--quick runs smaller sizes and fewer repeats (a minute or two) to check the pipeline; the committed report comes
from a full run. pipcore is found as the tests find it ($PIPCORE_PATH, else build/cpp); Blender uses the
installed add-on unless PIP_ADDON_PATH is set (see blender_tests/run.py).
"""
import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
BLENDER = ["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python"]


def run(command, what):
    """Run ``command``, pass its stderr through, return its stdout; stop with a message if it fails."""
    print(f"[run_all] {what}: {' '.join(map(str, command))}", file=sys.stderr, flush=True)
    finished = subprocess.run(command, stdout=subprocess.PIPE, text=True, cwd=REPO)
    if finished.returncode != 0:
        sys.exit(f"[run_all] {what} failed (exit {finished.returncode})")
    return finished.stdout


def machine():
    """Lines describing the machine: CPU, cores, memory, OS, Python, Blender."""
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), "unknown CPU")
    memory_kb = int(re.search(r"MemTotal:\s+(\d+)", Path("/proc/meminfo").read_text()).group(1))
    debian = Path("/etc/debian_version").read_text().strip() if Path("/etc/debian_version").exists() else "?"
    blender = subprocess.run(["blender", "--version"], capture_output=True, text=True).stdout.splitlines()
    return [f"CPU: {cpu}, {os.cpu_count()} logical cores (shared with other jobs while this ran)",
            f"memory: {memory_kb / 2**20:.1f} GiB; OS: Debian {debian}, Linux {platform.release()}",
            f"Python {platform.python_version()} ({sys.executable}); {blender[0] if blender else 'Blender ?'}"]


def seconds(cell):
    """A time cell of bench_convex_vs_qhull.py ('12.3 ms', '1.2 s') in seconds, or None."""
    match = re.fullmatch(r"([\d.]+) (ms|s)", cell.strip())
    if not match:
        return None
    return float(match.group(1)) * (1e-3 if match.group(2) == "ms" else 1.0)


def qhull_rows(markdown):
    """(A faces, PIP faces, interpolate s, build s, Qhull s or None) per data row of the Qhull table."""
    rows = []
    for line in markdown.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 9 and cells[0].isdigit():
            rows.append((int(cells[1]), int(cells[6]), seconds(cells[4]), seconds(cells[3]), seconds(cells[8])))
    return rows


def qhull_section(markdown):
    """The Qhull benchmark's output without its title line (its bullet points and table)."""
    return "\n".join(line for line in markdown.splitlines() if not line.startswith("# ")).strip()


def playback_table(playback):
    """Markdown table of the per-frame costs."""
    lines = ["| icosphere k | PIP vertices | PIP faces | play the PIP | plain mesh | rebuild every frame "
             "| rebuild / play |", "|---:|---:|---:|---:|---:|---:|---:|"]
    for row in playback["playback"]:
        lines.append(f"| {row['k']} | {row['vertices']:,} | {row['faces']:,} | {row['pip_s'] * 1e3:.3f} ms "
                     f"| {row['plain_s'] * 1e3:.4f} ms | {row['rebuild_s'] * 1e3:.1f} ms "
                     f"| {row['rebuild_s'] / row['pip_s']:.0f}× |")
    return "\n".join(lines)


def memory_table(memory):
    """Markdown table of the RSS deltas per stage, per output vertex."""
    m = memory["memory"]
    lines = [f"PIP of icosphere({memory['k']}) ⊕ UV sphere 64×32: {m['vertices']:,} vertices, "
             f"{m['faces']:,} faces, {m['loops']:,} face corners.", "",
             "| what (each kept alive while the next is made) | RSS delta | bytes per output vertex |",
             "|---|---:|---:|"]
    for name, value in m["bytes"].items():
        lines.append(f"| {name} | {value / 2**20:.1f} MiB | {value / m['vertices']:.0f} |")
    return "\n".join(lines)


def plot_construction(rows, target):
    """Log-log plot: pipcore build + interpolate and Qhull time against PIP faces."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    faces = [r[1] for r in rows]
    figure, axes = plt.subplots(figsize=(5.5, 3.6), dpi=100)
    axes.loglog(faces, [r[2] for r in rows], "o-", label="pipcore.interpolate")
    axes.loglog(faces, [r[2] + r[3] for r in rows], "s--", label="Polyhedron build + interpolate")
    qhull = [(f, r[4]) for f, r in zip(faces, rows) if r[4] is not None]
    if qhull:
        axes.loglog(*zip(*qhull), "^-", label="Qhull of all pairwise sums")
    axes.set_xlabel("PIP faces (output size)")
    axes.set_ylabel("seconds")
    axes.set_title("Convex PIP: icosphere(k) ⊕ UV sphere 64×32")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(target)
    plt.close(figure)


def plot_playback(playback, target):
    """Log-log plot of the per-frame cost against vertex count for the three ways to play."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = playback["playback"]
    vertices = [r["vertices"] for r in rows]
    figure, axes = plt.subplots(figsize=(5.5, 3.6), dpi=100)
    for key, label, style in (("rebuild_s", "rebuild the sum every frame", "^-"),
                              ("pip_s", "play the PIP (shape key)", "o-"),
                              ("plain_s", "plain mesh, same size", "s--")):
        axes.loglog(vertices, [r[key] * 1e3 for r in rows], style, label=label)
    axes.axhline(1000 / 24, color="grey", linestyle=":", label="24 fps budget")
    axes.set_xlabel("vertices")
    axes.set_ylabel("ms per frame (frame_set + depsgraph)")
    axes.set_title(f"Playback in Blender {playback['blender']} (background)")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(target)
    plt.close(figure)


#: The line after which docs/performance.md holds sections measured by hand (inside Blender, by benchmarks this
#: script does not run); a new report keeps them.
KEPT_MARK = "<!-- run_all.py keeps what follows: measured by hand, not by this script -->"


def kept_by_hand(path):
    """The hand-measured sections of the report at ``path`` (from KEPT_MARK on), or "" when it has none."""
    old = path.read_text() if path.exists() else ""
    at = old.find(KEPT_MARK)
    return "" if at < 0 else "\n" + old[at:]


def report(machine_lines, qhull_markdown, general_markdown, superset_markdown, playback, memory, quick,
           rebuild_markdown="", bezier_markdown="", boundary_markdown=""):
    """The text of docs/performance.md."""
    return f"""# Performance

Made by `/usr/bin/python3 cpp/bench/run_all.py{' --quick' if quick else ''}`, which runs every benchmark
below and rewrites this file and its plots. Machine:

{chr(10).join('- ' + line for line in machine_lines)}

Timings on a shared machine move by ±20 % from run to run; the ratios and the growth with size are what
these tables show.

## Building a PIP: pipcore against Qhull

From `cpp/bench/bench_convex_vs_qhull.py`. Qhull of the |A|·|B| pairwise sums is the brute-force way to
get the same convex shape at one t (and only its triangles, without the pairs that make it a PIP).

{qhull_section(qhull_markdown)}

![Construction time against output size](img/perf_construction.png)

## Building a general (non-convex) PIP: pipcore against its exhaustive enumeration and OpenSCAD

From `cpp/bench/bench_general.py`: the general method (candidates from its index on the sphere of
directions, or all of them for small inputs), the same faces by testing every candidate pair
(`pipcore._testing.interpolate_brute_force`, the test oracle), and OpenSCAD's `minkowski()` of the same two
meshes (one sum, at one t; stopped after the time-out).

{general_markdown}

## The exact solid at ½: pipcore against OpenSCAD and Manifold

From `cpp/bench/bench_boundary.py`: pipcore's solid at ½ (`pip.boundary(0.5)` for a convex PIP,
`pipcore.general_boundary` for a non-convex one; each pair in a child process, stopped after the time-out),
OpenSCAD's `minkowski()` (exact) and Manifold's `minkowskiSum` (float32, not exact) of the same two meshes scaled
by ½, in the same run; volumes relative to pipcore's (OpenSCAD's differ by a few 1e-6: it snaps its input to a 2^-20
grid).

{boundary_markdown}

## How large is the general PIP's superset

From `cpp/bench/superset_size.py`: the same cases at t = ½, each output face classified by sampling it
against an independent inside test (the union of the convex piece sums' hulls, as in the tests): on the true
boundary ∂C(½), inside C(½), or outside (which would be a bug). "Boundary planes" counts the distinct planes of
the boundary faces: a lower bound on the true boundary's face count, equal to it where no two boundary faces
are coplanar.

{superset_markdown}

## How much of a Bézier PIP's superset carries boundary (k shapes)

From `cpp/bench/bench_bezier_superset.py`: Bézier PIPs of k 48-face tori (side by side, and each turned its own
way), every face sampled at 33 values of t against the same oracle; a face that is on ∂C(t) at some t must stay
in any animated mesh, so "never on ∂C" bounds what any pruning of interior faces could remove.

{bezier_markdown}

## Playing a PIP in Blender

From `cpp/bench/bench_blender_playback.py`: median wall time of `scene.frame_set()` (frame-change handlers,
animation, depsgraph evaluation) over {playback['frames']} consecutive frames ({playback['rebuild_frames']}
for the rebuild), Blender in background mode. Same operands as above; *plain mesh* is a static mesh with
the PIP's vertices and polygons (the frame change has nothing to evaluate for it: the floor); *rebuild every
frame* runs `pipcore.interpolate` on the two prebuilt polyhedra and rewrites the whole mesh in a
`frame_change_pre` handler, which is what a PIP would cost if it did not store its structure. Playing the PIP
is Blender's own relative shape-key mix (one key at weight t), with no add-on code at playback.

{playback_table(playback)}

![Per-frame cost against vertex count](img/perf_playback.png)

## Memory per output vertex

From `bench_blender_playback.py --memory`, in a fresh Blender: growth of the resident set size (after
`malloc_trim`) as each stage is made and kept. RSS moves in pages and glibc keeps some freed memory, so the
figures are good to about ±10 %. What the Blender PIP mesh has over a plain mesh of the same size: its two
shape keys (Basis and PIP, 12 bytes per vertex each) and the four integer face attributes the add-on writes
(`pip_kind`, `pip_source_a`, `pip_source_b`, `pip_pair`: 16 bytes per face). The evaluated copy at t = 0.5 is
what playing adds on top; it is near the resolution of this method and varies most between runs. "numpy arrays" is the add-on's own `CombinationMesh` of the same sum (its own
`pipcore.interpolate` call, kept with its arrays).

{memory_table(memory)}

## Rebuilding a PIP in the add-on

From `cpp/bench/bench_addon_vs_core.py`, in Blender: *core* is `Polyhedron.from_arrays` of A and of B plus
`pipcore.interpolate`, on the arrays the add-on reads; *add-on rebuild* is Rebuild PIP's work on an existing
PIP (read both sources, loose parts, pairing, build, write the mesh with its key, attributes and materials,
figures), with the depsgraph evaluated before the clock starts. Minimum of three runs each.

{rebuild_markdown}
"""


def main():
    """Run the benchmarks, write the plots and the report."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="small sizes, few repeats (checks the pipeline)")
    parser.add_argument("--out", default=str(REPO / "docs"), help="folder of performance.md (plots in img/)")
    args = parser.parse_args()
    out = Path(args.out)
    (out / "img").mkdir(parents=True, exist_ok=True)
    qhull_args = ["--max-subdiv", "3", "--repeat", "1"] if args.quick else \
        ["--max-subdiv", "6", "--repeat", "3", "--max-points", "6e6"]
    playback_args = ["--ks", "2,3,4", "--frames", "10", "--rebuild-frames", "3"] if args.quick else \
        ["--ks", "3,4,5,6,7", "--frames", "60", "--rebuild-frames", "10"]
    memory_k = "5" if args.quick else "7"
    qhull_markdown = run([sys.executable, HERE / "bench_convex_vs_qhull.py", *qhull_args], "Qhull benchmark")
    general_args = ["--skip-openscad", "--repeat", "1"] if args.quick else ["--repeat", "3", "--timeout", "120"]
    general_markdown = run([sys.executable, HERE / "bench_general.py", *general_args], "general benchmark")
    superset_args = ["--cases", "1,2"] if args.quick else ["--check"]
    superset_markdown = run([sys.executable, HERE / "superset_size.py", *superset_args], "superset size")
    bezier_args = ["--ks", "2,3", "--flat-ks", "", "--steps", "5"] if args.quick else ["--check"]
    bezier_markdown = run([sys.executable, HERE / "bench_bezier_superset.py", *bezier_args], "Bézier superset")
    boundary_args = ["--skip-openscad", "--repeat", "1", "--timeout", "60"] if args.quick else \
        ["--timeout", "300", "--slow-timeout", "1500"]
    boundary_markdown = run([sys.executable, HERE / "bench_boundary.py", *boundary_args], "exact solid")
    with tempfile.TemporaryDirectory() as folder:
        playback_json, memory_json = Path(folder) / "playback.json", Path(folder) / "memory.json"
        script = HERE / "bench_blender_playback.py"
        run([*BLENDER, script, "--", playback_json, *playback_args], "Blender playback benchmark")
        run([*BLENDER, script, "--", memory_json, "--memory", memory_k], "Blender memory benchmark")
        playback, memory = json.loads(playback_json.read_text()), json.loads(memory_json.read_text())
        rebuild_md = Path(folder) / "rebuild.md"
        run([*BLENDER, HERE / "bench_addon_vs_core.py", "--", "--rows", "0,2" if args.quick else "0,1,2,3",
             "--out", rebuild_md], "add-on rebuild benchmark")
        rebuild_markdown = rebuild_md.read_text()
    plot_construction(qhull_rows(qhull_markdown), out / "img" / "perf_construction.png")
    plot_playback(playback, out / "img" / "perf_playback.png")
    target = out / "performance.md"
    text = report(machine(), qhull_markdown, general_markdown, superset_markdown, playback, memory, args.quick,
                  rebuild_markdown, bezier_markdown, boundary_markdown)
    target.write_text(text + kept_by_hand(target))
    print(f"[run_all] wrote {out / 'performance.md'} and its plots in {out / 'img'}", file=sys.stderr)


if __name__ == "__main__":
    main()
