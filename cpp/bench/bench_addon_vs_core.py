"""Benchmark inside Blender: one rebuild of an existing PIP by the add-on against the core alone (issue #13).

    blender -b --factory-startup --python-exit-code 1 --python cpp/bench/bench_addon_vs_core.py -- \
        [--rows 0,1,2,3] [--repeat 3] [--clock wall|cpu] [--out TABLE.md] [--profile ROW [--sort tottime]]

For each pair of the table (Blender's own primitives, A at the origin, B moved and turned so the two are in
general position) it prints, in one run:

- core:   Polyhedron.from_arrays of A and of B plus pipcore.interpolate, on the arrays the add-on reads
          (mesh_io.read_world_mesh), min of --repeat;
- add-on: kinds.rebuild of the PIP object Create PIP made (read the sources, parts, pairing, build, write the
          mesh with its key, attributes and materials, figures), min of --repeat; the depsgraph it is given is
          evaluated before the clock starts (that evaluates the previous run's PIP, which is Blender's cost of
          showing it, not the rebuild's);
- ratio:  add-on / core;
- Blender's fixed cost: what any rebuild of this pair pays Blender with no geometry to move (fixed_run: the
          sources' evaluated meshes handed over, an empty PIP mesh written with its key and attributes), min of
          --repeat, and the ratio without it, (add-on − fixed) / core, which is what the add-on's own work costs;
- drag step of A / of B: one step of a drag of that source as Live Update follows it (its vertices moved,
          live.flush), which reuses what it read and built of the other source at the step before; min of
          --repeat, and its ratio to the core (which builds both polyhedra every time).

--out also writes the table (Markdown) to a file, for run_all.py. --profile ROW prints the cProfile of one add-on rebuild of that row (top 25 by cumulative time) instead.
Row 3 (a 500k-face UV sphere) takes about a minute per repeat; leave it out with --rows 0,1,2.
"""
import argparse
import cProfile
import pstats
import sys
import time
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


#: The clock best() reads: time.perf_counter (wall) or time.process_time (--clock cpu).
CLOCK = [time.perf_counter]


def best(run, repeat, setup=lambda: None):
    """Minimum time of ``repeat`` calls of run(setup()) on CLOCK, in seconds (setup untimed)."""
    times = []
    for _ in range(repeat):
        prepared = setup()
        started = CLOCK[0]()
        run(prepared)
        times.append(CLOCK[0]() - started)
    return min(times)


def core_run(a, b):
    """run() of the core alone on the arrays the add-on reads from a and b."""
    mesh_io, pipcore = addon("mesh_io"), addon("core.interpolate").native()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    arrays = [mesh_io.read_world_mesh(obj, depsgraph) for obj in (a, b)]

    def run(_):
        pa, pb = (pipcore.Polyhedron.from_arrays(m.vertices, m.face_sizes, m.face_indices) for m in arrays)
        return pipcore.interpolate(pa, pb)
    return run


def addon_run(obj):
    """run(depsgraph) of one add-on rebuild of the PIP object ``obj``."""
    kinds = addon("kinds")
    return lambda depsgraph: kinds.rebuild(obj, depsgraph)


def fixed_run(a, b, obj):
    """run() of what a rebuild pays Blender whatever the geometry: the evaluated mesh of A and B handed over
    twice (to_mesh, once for the solid and once for the looks) and the PIP written empty, as the rebuild
    writes it (a new mesh with no faces, Basis and the "PIP" key, the nine integer face attributes, the
    material indices, the old mesh removed)."""
    mesh_io, family = addon("mesh_io"), addon("core.family")
    empty = family.CombinationMesh(kind="PIP", controls=np.zeros((2, 0, 3)), face_sizes=np.zeros(0, np.int32),
                                   face_indices=np.zeros(0, np.int32), face_dims=np.zeros((0, 2), np.int32),
                                   face_features=np.zeros((0, 2), np.int32), face_polygons=np.zeros((0, 2), np.int32),
                                   face_shape=np.zeros(0, np.int32))
    names = ("pip_shape", "pip_dim_0", "pip_dim_1", "pip_source_0", "pip_source_1", "pip_kind", "pip_source_a",
             "pip_source_b", "pip_pair")

    def run(depsgraph):
        for _ in range(2):
            for source in (a, b):
                mesh_io.with_evaluated_mesh(source, depsgraph, lambda mesh, matrix: len(mesh.polygons))
        mesh = mesh_io.replace_family_mesh(obj, empty, ["PIP"])
        for name in names:
            mesh_io.set_face_ints(mesh, name, np.zeros(0, np.int32))
        mesh_io.set_material_indices(mesh, np.zeros(0, np.int32))
    return run


def drag_run(a, obj):
    """(run, setup) of one step of a drag of the source ``a`` as Live Update follows it (issue #13): its vertices
    moved a little (a stretch, so it keeps its kind of faces) and the depsgraph updated in setup (Blender's own
    work for the edit, untimed), then live.flush(), which rebuilds the PIP reusing the other source's arrays,
    looks and Polyhedron kept by the step before."""
    live = addon("live")

    def setup():
        scale = np.array([1.0 + 1e-3, 1.0, 1.0], dtype=np.float32)
        positions = np.empty(3 * len(a.data.vertices), dtype=np.float32)
        a.data.vertices.foreach_get("co", positions)
        a.data.vertices.foreach_set("co", (positions.reshape(-1, 3) * scale).ravel())
        a.data.update()
        bpy.context.view_layer.update()
        assert live.pending() == {obj.name}

    def run(_):
        assert live.flush() == [obj.name], obj.pip.status
    return run, setup


def evaluated():
    """The evaluated depsgraph, untimed: it evaluates the PIP written by the previous run (Blender drawing it)."""
    return bpy.context.evaluated_depsgraph_get()


def milliseconds(seconds):
    """``seconds`` as a short milliseconds string."""
    ms = 1000.0 * seconds
    return f"{ms:,.0f} ms" if ms >= 100 else f"{ms:.1f} ms"


def main():
    """Print the table, or the profile of one row."""
    args = arguments()
    CLOCK[0] = time.process_time if args.clock == "cpu" else time.perf_counter
    if args.profile is not None:
        _, _, obj = scene_of(args.profile)
        profile = cProfile.Profile()
        profile.runcall(addon_run(obj), evaluated())
        pstats.Stats(profile).sort_stats(args.sort).print_stats(30)
        return
    lines = ["| pair | PIP faces | core | add-on rebuild | ratio | Blender's fixed cost | ratio without it | "
             "drag step of A (ratio) | drag step of B (ratio) |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    print(f"Blender {bpy.app.version_string}, {args.repeat} runs each, minimum {args.clock} time\n" + "\n".join(lines))
    for row in (int(r) for r in args.rows.split(",")):
        a, b, obj = scene_of(row)
        core = best(core_run(a, b), args.repeat)
        rebuild = best(addon_run(obj), args.repeat, evaluated)
        faces = len(obj.data.polygons)
        fixed = best(fixed_run(a, b, obj), args.repeat, evaluated)
        best(addon_run(obj), 1, evaluated)  # the PIP back, for the next row's scene to be like this one's
        drags = []
        for dragged in (a, b):
            step, setup = drag_run(dragged, obj)
            best(step, 1, setup)  # the first step of a drag reads the other source and keeps it
            drags.append(best(step, args.repeat, setup))
        lines.append(f"| {ROWS[row][0]} | {faces:,} | {milliseconds(core)} | {milliseconds(rebuild)} | "
                     f"{rebuild / core:.2f}× | {milliseconds(fixed)} | {(rebuild - fixed) / core:.2f}× | "
                     + " | ".join(f"{milliseconds(drag)} ({drag / core:.2f}×)" for drag in drags) + " |")
        print(lines[-1], flush=True)
    if args.out:
        Path(args.out).write_text("\n".join(lines) + "\n")


main()
