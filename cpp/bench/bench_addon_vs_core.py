"""Benchmark inside Blender: one rebuild of an existing PIP by the add-on against the core alone (issue #13).

    blender -b --factory-startup --python-exit-code 1 --python cpp/bench/bench_addon_vs_core.py -- \
        [--rows 0,1,2,3] [--repeat 3] [--clock wall|cpu] [--new-mesh] [--out TABLE.md]
        [--profile ROW [--sort tottime]] [--interleave N] [--floor N] [--groups N]

For each pair of the table (Blender's own primitives, A at the origin, B moved and turned so the two are in
general position) it prints, in one run:

- core:   Polyhedron.from_arrays of A and of B plus pipcore.interpolate, on the arrays the add-on reads
          (mesh_io.read_world_mesh), min of --repeat;
- rebuild, mesh kept: kinds.rebuild of the PIP object Create PIP made, sources unchanged (read the sources, parts,
          pairing, build, write), min of --repeat. Its PIP has the polygons its mesh has, so the mesh is kept and
          only positions and the looks that changed are written (mesh_io.keeps_topology, #13); the depsgraph it
          is given is evaluated before the clock starts (that evaluates the previous run's PIP, which is
          Blender's cost of showing it, not the rebuild's);
- rebuild, new mesh: the same with keeps_topology made to say no, so a new mesh is written with its edges, keys,
          looks and attributes, as when the topology changed (--new-mesh does this for every column);
- ratio:  add-on / core;
- of it interpolate: pipcore.interpolate alone on the two polyhedra built beforehand: a rebuild of unchanged
          sources keeps their polyhedra (core.kept, #13), so this is the core's share of that rebuild;
- drag step of A / of B: one step of a drag of that source as Live Update follows it (its vertices stretched by
          1e-3 along its local x, live.flush), which reuses what it read and built of the other source at the
          step before; min of --repeat, its ratio to the core (which builds both polyhedra every time), and
          whether the step kept the mesh: a stretch turns faces, which changes the structure of a convex pair
          in general position (its normal fan), so mostly it cannot;
- move of A: the same with all of A's vertices moved by a small vector (Edit Mode's grab of the whole mesh),
          which keeps the structure: the mesh is kept.

--out also writes the table (Markdown) to a file, for run_all.py. --profile ROW prints the cProfile of five add-on
rebuilds of that row after a first one (top 30 by cumulative time, or --sort tottime; on the CPU clock with
--clock cpu) instead, and the share of
their time spent in the core, in the other pipcore calls, in Blender's calls and in the add-on (SHARE_RULES).
--interleave N prints, per row, only the core and the two rebuilds measured in turn (core, new mesh, kept mesh)
N times in one process, min of each: on this shared machine a load change then reaches all three alike, which
makes the ratios steadier than --repeat's blocks (#13).
--floor N prints, per row, Blender's own floor for the new mesh of that row's PIP: a bare script makes a mesh with
the PIP mesh's vertices, edges, loops, polygons, UV maps, Basis and key and nine face attributes with the fewest
Blender calls (no add-on code, arrays prepared beforehand in the dtypes Blender copies at once) and removes the
old one, N times; the minimum of each step and of the whole. What a kept mesh writes instead (the three
position arrays and the nine attributes' values) is timed the same way, so new − kept is the least a new mesh
can cost over a kept one.
--groups N prints, per row, the cost of vertex groups (#12): rebuilds of the row's PIP with the mesh kept and with
a new mesh, measured in turn N times (minimum), first with sources without groups, then with two groups on each
source (WEIGHTED, named after it, so the PIP has four: a ramp over every vertex, one weight per ring or row, and
random weights on half of them, one Blender call per vertex, the writer's worst case), unchanged, and kept with
one weight of A edited before each rebuild (only that vertex is written again); the differences are what the
groups cost. Without groups the add-on reads and writes none, so the first two columns match the branch before
(PIP_ADDON_PATH at its python/).
Row 3 (a 500k-face UV sphere) takes about a minute per repeat; leave it out with --rows 0,1,2.
"""
import argparse
import cProfile
import pstats
import sys
import time
from contextlib import contextmanager, nullcontext
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import common  # noqa: E402  examples/common.py: enables the add-on as a legacy add-on or an extension

#: (label, A's primitive and arguments, B's primitive and arguments).
ROWS = (
    ("icosphere(4) ⊕ UV sphere 40×50", ("ico_sphere", {"subdivisions": 4}),
     ("uv_sphere", {"segments": 40, "ring_count": 50})),
    ("icosphere(6) ⊕ UV sphere 128×64", ("ico_sphere", {"subdivisions": 6}),
     ("uv_sphere", {"segments": 128, "ring_count": 64})),
    ("torus 48×24 ⊕ cube", ("torus", {"major_segments": 48, "minor_segments": 24}), ("cube", {})),
    # Blender's own 1000 × 500 UV sphere is not closed once welded (16 boundary edges): the test suite's is
    ("UV sphere 1000×500 ⊕ cone", ("arrays", {"segments": 1000, "rings": 500}), ("cone", {"vertices": 32})),
)
PLACE_B = {"location": (3.0, 0.5, 0.2), "rotation": (0.3, -0.5, 0.8)}


def arguments():
    """Parsed arguments after '--'."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--rows", default="0,1,2,3", help="rows of the table, comma separated")
    parser.add_argument("--repeat", type=int, default=3, help="timed runs of each, the minimum is printed")
    parser.add_argument("--out", default=None, help="also write the table to this Markdown file")
    parser.add_argument("--profile", type=int, default=None, help="profile one add-on rebuild of this row")
    parser.add_argument("--sort", default="cumulative", help="pstats order of the profile: cumulative, tottime")
    parser.add_argument("--new-mesh", action="store_true",
                        help="write a new mesh on every rebuild, as when the topology changed (no kept mesh)")
    parser.add_argument("--interleave", type=int, default=None,
                        help="only core / new-mesh / kept-mesh rebuilds, measured in turn this many times")
    parser.add_argument("--floor", type=int, default=None,
                        help="only Blender's own cost of the PIP's new mesh, step by step, this many times")
    parser.add_argument("--groups", type=int, default=None,
                        help="only the cost of vertex groups on the sources, this many turns")
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                        help="wall time, or this process's CPU time (steadier when other jobs share the cores)")
    return parser.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])


def primitive(name, arguments, place):
    """A new object from bpy.ops.mesh.primitive_<name>_add(**arguments) at ``place``; name "arrays": the UV
    sphere of tests/python/shapes.py, written with foreach_set (at the origin)."""
    if name != "arrays":
        getattr(bpy.ops.mesh, f"primitive_{name}_add")(**arguments, **place)
        return bpy.context.active_object
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "python"))
    import shapes
    vertices, faces = shapes.uv_sphere(**arguments)
    mesh = bpy.data.meshes.new("sphere")
    sizes = np.array([len(f) for f in faces], np.int32)
    mesh.vertices.add(len(vertices))
    mesh.loops.add(int(sizes.sum()))
    mesh.polygons.add(len(sizes))
    mesh.vertices.foreach_set("co", np.asarray(vertices, np.float32).ravel())
    mesh.loops.foreach_set("vertex_index", np.concatenate(faces).astype(np.int32))
    mesh.polygons.foreach_set("loop_start", (np.cumsum(sizes) - sizes).astype(np.int32))
    try:
        mesh.polygons.foreach_set("loop_total", sizes)
    except (AttributeError, TypeError):
        pass  # read-only in newer Blender, where sizes follow from loop_start
    mesh.update(calc_edges=True)
    obj = bpy.data.objects.new("sphere", mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def scene_of(row):
    """(A, B, the PIP object) of ``row`` in a fresh scene, the PIP made by the add-on's create."""
    common.fresh_scene()
    _, (name_a, args_a), (name_b, args_b) = ROWS[row]
    a = primitive(name_a, args_a, {})
    b = primitive(name_b, args_b, PLACE_B)
    obj, _ = addon("kinds.plain").create(bpy.context, (a, b))
    return a, b, obj


def addon(dotted):
    """The enabled add-on's module ``dotted`` under its real name."""
    import importlib
    return importlib.import_module(f"{common.addon_module_name()}.{dotted}")


#: Rebuilds --profile adds up.
PROFILED_RUNS = 5
#: The clock best() reads: time.perf_counter (wall) or time.process_time (--clock cpu).
CLOCK = [time.perf_counter]


def best(run, repeat, setup=lambda: None, returns=None):
    """Minimum time of ``repeat`` calls of run(setup()) on CLOCK, in seconds (setup untimed); what each run
    returned is appended to the list ``returns`` when given."""
    times = []
    for _ in range(repeat):
        prepared = setup()
        started = CLOCK[0]()
        value = run(prepared)
        times.append(CLOCK[0]() - started)
        if returns is not None:
            returns.append(value)
    return min(times)


@contextmanager
def new_meshes():
    """Within the block every rebuild writes a new mesh (mesh_io.keeps_topology says no), as when the topology
    changed."""
    mesh_io = addon("mesh_io")
    kept = mesh_io.keeps_topology
    mesh_io.keeps_topology = lambda *_, **__: False
    try:
        yield
    finally:
        mesh_io.keeps_topology = kept


def core_run(a, b, built=False):
    """run() of the core alone on the arrays the add-on reads from a and b; ``built``: interpolate only, on the
    two polyhedra built beforehand (what a rebuild of unchanged sources needs of the core, which keeps them)."""
    mesh_io, pipcore = addon("mesh_io"), addon("core.interpolate").native()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    arrays = [mesh_io.read_world_mesh(obj, depsgraph) for obj in (a, b)]
    polyhedra = [pipcore.Polyhedron.from_arrays(m.vertices, m.face_sizes, m.face_indices) for m in arrays]

    def run(_):
        if built:
            return pipcore.interpolate(*polyhedra)
        pa, pb = (pipcore.Polyhedron.from_arrays(m.vertices, m.face_sizes, m.face_indices) for m in arrays)
        return pipcore.interpolate(pa, pb)
    return run


def addon_run(obj):
    """run(depsgraph) of one add-on rebuild of the PIP object ``obj``."""
    kinds = addon("kinds")
    return lambda depsgraph: kinds.rebuild(obj, depsgraph)


def drag_run(a, obj, move=False):
    """(run, setup) of one step of a drag of the source ``a`` as Live Update follows it (issue #13): its vertices
    moved a little (a stretch, so it keeps its kind of faces; ``move``: a translation, which keeps the PIP's
    structure) and the depsgraph updated in setup (Blender's own work for the edit, untimed), then live.flush(),
    which rebuilds the PIP reusing the other source's arrays, looks and Polyhedron kept by the step before. The
    run's return value: True when the PIP kept its mesh."""
    live = addon("live")

    def setup():
        positions = np.empty(3 * len(a.data.vertices), dtype=np.float32)
        a.data.vertices.foreach_get("co", positions)
        positions = positions.reshape(-1, 3)
        positions = positions + np.float32(1e-3) if move else positions * np.array([1.0 + 1e-3, 1.0, 1.0], np.float32)
        a.data.vertices.foreach_set("co", positions.ravel())
        a.data.update()
        bpy.context.view_layer.update()
        assert live.pending() == {obj.name}

    def run(_):
        mesh = obj.data.as_pointer()
        assert live.flush() == [obj.name], obj.pip.status
        return obj.data.as_pointer() == mesh
    return run, setup


def evaluated():
    """The evaluated depsgraph, untimed: it evaluates the PIP written by the previous run (Blender drawing it)."""
    return bpy.context.evaluated_depsgraph_get()


def milliseconds(seconds):
    """``seconds`` as a short milliseconds string."""
    ms = 1000.0 * seconds
    return f"{ms:,.0f} ms" if ms >= 100 else f"{ms:.1f} ms"


#: Who spends the time of a profiled rebuild, by the function a call's own time is in (first match wins).
SHARE_RULES = (
    ("core", lambda file, name: name in ("<built-in method pip_addon.pipcore.interpolate>",
                                         "<built-in method pip_addon.pipcore.from_arrays>")),
    ("pipcore helpers", lambda file, name: "pipcore." in name),
    ("Blender's calls", lambda file, name: name.startswith("<method '") and "bpy" in name or
     name in ("<method 'to_mesh' of 'Object' objects>", "<method 'update' of 'Mesh' objects>")),
    ("add-on Python and numpy", lambda file, name: True),
)


def shares(stats):
    """One line: the share of the profiled time each SHARE_RULES group spends (own time of its functions)."""
    spent = dict.fromkeys((name for name, _ in SHARE_RULES), 0.0)
    for (file, _, name), (_, _, own, _, _) in stats.stats.items():
        label = name if file == "~" else f"{file}:{name}"
        spent[next(group for group, rule in SHARE_RULES if rule(file, label))] += own
    total = sum(spent.values()) or 1.0
    return "shares: " + ", ".join(f"{group} {100 * value / total:.0f} %" for group, value in spent.items())


def _kept(kept):
    """"kept" when every step kept the PIP's mesh, "new" when none did, else "kept N of M"."""
    count = sum(kept)
    return "kept" if count == len(kept) else "new" if count == 0 else f"kept {count} of {len(kept)}"


def interleaved(rows, rounds):
    """Print per row the minimum of ``rounds`` turns of (core, rebuild with a new mesh, rebuild keeping it)."""
    print(f"Blender {bpy.app.version_string}, {rounds} turns of core / new mesh / kept mesh, minimum\n"
          "| pair | PIP faces | core | rebuild, new mesh (ratio) | rebuild, mesh kept (ratio) |\n"
          "|---|---:|---:|---:|---:|")
    for row in rows:
        a, b, obj = scene_of(row)
        core, rebuild = core_run(a, b), addon_run(obj)
        addon_run(obj)(evaluated())  # warm: the first rebuild after Create PIP pays one-time costs
        times = [[], [], []]
        for _ in range(rounds):
            times[0].append(best(core, 1))
            with new_meshes():
                times[1].append(best(rebuild, 1, evaluated))
            best(rebuild, 1, evaluated)  # back to a mesh the kept rebuild can keep (its looks digests written)
            times[2].append(best(rebuild, 1, evaluated))
        core, new, kept = (min(t) for t in times)
        print(f"| {ROWS[row][0]} | {len(obj.data.polygons):,} | {milliseconds(core)} | "
              f"{milliseconds(new)} ({new / core:.2f}×) | {milliseconds(kept)} ({kept / core:.2f}×) |", flush=True)


def _arrays(collection, attribute, dtype, width):
    """foreach_get of ``attribute`` of every element of ``collection`` into a flat array of ``dtype``."""
    values = np.empty(width * len(collection), dtype=dtype)
    collection.foreach_get(attribute, values)
    return values


def floor_steps(mesh):
    """(new, kept): the bare steps (name, run(holder)) that make a mesh like ``mesh`` (a PIP's: vertices, edges,
    loops, polygons, UV maps, Basis and one key, nine INT face attributes) on the object ``holder`` in place of
    its mesh, and those that write what a kept mesh gets instead; the arrays read beforehand, in the dtypes the
    add-on writes (compat.index_dtype: 3.4's unsigned indices are copied at once). Long because the steps share
    the arrays and the mesh being made; each step is a few lines."""
    index = addon("compat").index_dtype
    counts = len(mesh.vertices), len(mesh.edges), len(mesh.loops), len(mesh.polygons)
    co = _arrays(mesh.vertices, "co", np.float32, 3)
    key = _arrays(mesh.shape_keys.key_blocks[-1].data, "co", np.float32, 3)
    loops = {name: _arrays(mesh.loops, name, index("MeshLoop", name), 1) for name in ("vertex_index", "edge_index")}
    edges = _arrays(mesh.edges, "vertices", index("MeshEdge", "vertices"), 2)
    polygons = {name: _arrays(mesh.polygons, name, index("MeshPolygon", name), 1)
                for name in ("loop_start", "loop_total")}
    uv = {layer.name: _arrays(layer.data, "uv", np.float32, 2) for layer in mesh.uv_layers}
    ints = np.arange(counts[3], dtype=np.int32)
    made = {}

    def fill(holder):
        new = made["mesh"] = bpy.data.meshes.new("floor")
        for collection, count in zip((new.vertices, new.edges, new.loops, new.polygons), counts):
            collection.add(count)
        new.vertices.foreach_set("co", co)
        new.edges.foreach_set("vertices", edges)
        for name, values in (*loops.items(), *polygons.items()):
            try:
                (new.loops if name in loops else new.polygons).foreach_set(name, values)
            except (AttributeError, TypeError):
                pass  # loop_total is read-only in newer Blender, where sizes follow from loop_start

    def keys(holder):
        made["old"], holder.data = holder.data, made["mesh"]
        holder.shape_key_add(name="Basis", from_mix=False)
        made["mesh"].vertices.foreach_set("co", key)
        holder.shape_key_add(name="PIP", from_mix=False)
        made["mesh"].vertices.foreach_set("co", co)

    def uv_maps(holder):
        for name, values in uv.items():
            made["mesh"].uv_layers.new(name=name, do_init=False).data.foreach_set("uv", values)

    def attributes(holder):
        for i in range(9):
            made["mesh"].attributes.new(f"pip_{i}", 'INT', 'FACE').data.foreach_set("value", ints)

    def positions(holder):
        kept = holder.data
        kept.vertices.foreach_set("co", co)
        for block in kept.shape_keys.key_blocks:
            block.data.foreach_set("co", co)

    def values(holder):
        for i in range(9):
            holder.data.attributes[f"pip_{i}"].data.foreach_set("value", ints)

    new = (("add elements, write vertices, edges, loops, polygons", fill), ("Basis and key", keys),
           ("UV maps", uv_maps), ("nine face attributes", attributes), ("update", lambda h: made["mesh"].update()),
           ("remove the old mesh", lambda h: bpy.data.meshes.remove(made["old"])))
    kept = (("positions", positions), ("nine face attributes' values", values), ("update", lambda h: h.data.update()))
    return new, kept


def floor(rows, rounds):
    """Print per row the minimum over ``rounds`` of each floor_steps step, of a whole new mesh and of a kept one."""
    print(f"Blender {bpy.app.version_string}, Blender's own work for the PIP's mesh, minimum of {rounds} "
          f"({CLOCK[0].__name__})")
    for row in rows:
        _, _, obj = scene_of(row)
        new, kept = floor_steps(obj.data)
        holder = bpy.data.objects.new("holder", bpy.data.meshes.new("floor"))
        bpy.context.scene.collection.objects.link(holder)
        times = {}
        for _ in range(rounds):
            for whole, steps in (("new mesh", new), ("kept mesh", kept)):
                total = 0.0
                for name, step in steps:
                    started = CLOCK[0]()
                    step(holder)
                    spent = CLOCK[0]() - started
                    times.setdefault((whole, name), []).append(spent)
                    total += spent
                times.setdefault((whole, "whole"), []).append(total)
                evaluated()  # Blender evaluates (draws) the mesh before the next write, as between two rebuilds
        print(f"{ROWS[row][0]} ({len(obj.data.polygons):,} faces, {len(obj.data.loops):,} corners):")
        for (whole, name), spent in times.items():
            print(f"  {whole}: {name:55s} {1000 * min(spent):.2f} ms")


def weigh(obj, seed):
    """Give ``obj`` the WEIGHTED groups, named after it: "ramp NAME", every vertex at (a function of) its local z,
    and "patch NAME", the vertices with x above the median at random weights in (0, 1]."""
    co = _arrays(obj.data.vertices, "co", np.float32, 3).reshape(-1, 3)
    ramp = 0.05 + 0.9 * (co[:, 2] - co[:, 2].min()) / max(float(np.ptp(co[:, 2])), 1e-9)
    patch = np.where(co[:, 0] > np.median(co[:, 0]), np.random.default_rng(seed).uniform(0.01, 1.0, len(co)), 0.0)
    for name, weights in (("ramp", ramp), ("patch", patch)):
        group = obj.vertex_groups.new(name=f"{name} {obj.name}")
        for index in np.flatnonzero(weights > 0).tolist():
            group.add([index], float(weights[index]), 'REPLACE')


#: What --groups puts on each source.
WEIGHTED = ("ramp", "patch")


def groups_cost(rows, rounds):
    """Print per row the minimum of ``rounds`` turns of rebuilds (mesh kept, new mesh) without and with WEIGHTED
    groups on the sources, and kept ones with a weight of A edited before each (weigh)."""
    print(f"Blender {bpy.app.version_string}, {rounds} turns each, minimum {CLOCK[0].__name__}\n"
          "| pair | PIP faces (vertices) | sources' vertices | kept, no groups | new mesh, no groups | "
          "kept, weighted (cost) | kept, a weight edited (cost) | new mesh, weighted (cost) | PIP groups |\n"
          "|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for row in rows:
        a, b, obj = scene_of(row)
        rebuild = addon_run(obj)
        rebuild(evaluated())  # warm: the first rebuild after Create PIP pays one-time costs
        plain = [[], []]
        for _ in range(rounds):
            with new_meshes():
                plain[1].append(best(rebuild, 1, evaluated))
            best(rebuild, 1, evaluated)  # back to a mesh the kept rebuild can keep
            plain[0].append(best(rebuild, 1, evaluated))
        weigh(a, 1)
        weigh(b, 2)
        rebuild(evaluated())  # the groups written once
        edits = iter(np.random.default_rng(3).uniform(0.01, 1.0, 2 * rounds).tolist())

        def edited():
            a.vertex_groups[f"ramp {a.name}"].add([0], next(edits), 'REPLACE')
            a.data.update()
            return evaluated()

        weighted = [[], [], []]
        for _ in range(rounds):
            with new_meshes():
                weighted[2].append(best(rebuild, 1, evaluated))
            best(rebuild, 1, evaluated)
            weighted[0].append(best(rebuild, 1, evaluated))
            weighted[1].append(best(rebuild, 1, edited))
        kept, new = (min(t) for t in plain)
        costs = [min(t) for t in weighted]
        cells = [f"{milliseconds(cost)} (+{milliseconds(cost - base)})" for cost, base in zip(costs, (kept, kept, new))]
        print(f"| {ROWS[row][0]} | {len(obj.data.polygons):,} ({len(obj.data.vertices):,}) | "
              f"{len(a.data.vertices):,} + {len(b.data.vertices):,} | {milliseconds(kept)} | {milliseconds(new)} | "
              + " | ".join(cells) + f" | {len(obj.vertex_groups)} |", flush=True)


def main():
    """Print the table, or the profile of one row."""
    args = arguments()
    CLOCK[0] = time.process_time if args.clock == "cpu" else time.perf_counter
    if args.groups is not None:
        groups_cost([int(r) for r in args.rows.split(",")], args.groups)
        return
    if args.interleave is not None or args.floor is not None:
        rows = [int(r) for r in args.rows.split(",")]
        interleaved(rows, args.interleave) if args.floor is None else floor(rows, args.floor)
        return
    if args.profile is not None:
        _, _, obj = scene_of(args.profile)
        profile = cProfile.Profile(CLOCK[0])  # --clock cpu: preemption by other jobs is not counted
        with new_meshes() if args.new_mesh else nullcontext():
            addon_run(obj)(evaluated())  # warm: the first rebuild after Create PIP pays one-time costs
            for _ in range(PROFILED_RUNS):
                profile.runcall(addon_run(obj), evaluated())
        stats = pstats.Stats(profile)
        stats.sort_stats(args.sort).print_stats(30)
        print(shares(stats))
        return
    lines = ["| pair | PIP faces | core | of it interpolate | rebuild, mesh kept (ratio) | rebuild, new mesh (ratio) | "
             "drag step of A (ratio, mesh) | drag step of B (ratio, mesh) | move of A (ratio, mesh) |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    path = ", a new mesh every time (--new-mesh)" if args.new_mesh else ""
    print(f"Blender {bpy.app.version_string}, {args.repeat} runs each, minimum {args.clock} time{path}\n"
          + "\n".join(lines))
    for row in (int(r) for r in args.rows.split(",")):
        a, b, obj = scene_of(row)
        core = best(core_run(a, b), args.repeat)
        interpolate = best(core_run(a, b, built=True), args.repeat)
        cells = []
        with new_meshes() if args.new_mesh else nullcontext():
            cells.append(best(addon_run(obj), args.repeat, evaluated))
            with new_meshes():
                cells.append(best(addon_run(obj), args.repeat, evaluated))
            best(addon_run(obj), 1, evaluated)  # the PIP back, for the next row's scene to be like this one's
            faces = len(obj.data.polygons)
            drags = []
            for dragged, move in ((a, False), (b, False), (a, True)):
                step, setup = drag_run(dragged, obj, move)
                best(step, 1, setup)  # the first step of a drag reads the other source and keeps it
                kept = []
                drags.append((best(step, args.repeat, setup, kept), kept))
        lines.append(f"| {ROWS[row][0]} | {faces:,} | {milliseconds(core)} | {milliseconds(interpolate)} | "
                     + " | ".join(f"{milliseconds(cell)} ({cell / core:.2f}×)" for cell in cells) + " | "
                     + " | ".join(f"{milliseconds(drag)} ({drag / core:.2f}×, {_kept(kept)})" for drag, kept in drags)
                     + " |")
        print(lines[-1], flush=True)
    if args.out:
        Path(args.out).write_text("\n".join(lines) + "\n")


main()
