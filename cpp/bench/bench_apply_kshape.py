"""Benchmark inside Blender: the exact solid of non-convex Bézier PIPs, patches and PIP Sequences per frame (#12).

    blender -b --factory-startup --python-exit-code 1 --python cpp/bench/bench_apply_kshape.py [-- WORD... [--old FILE]]

For each family (shapes exact in float32 from bench_render_general: an L prism, a comb prism of 4 teeth, a cube, an
octahedron; and a Blender torus 12 × 6 with a cube and an icosphere, float32 data) it builds the PIP with the
add-on's API and prints, at each of a few frames of 1..101: the PIP's faces; wall seconds (min of 3) of the
solid alone (core.exact_solid.combination_solid: the pair steps and the face matching) and of api.
exact_solid_maker's make (what Apply at Frame and each rendered frame cost: the solid, its looks, the new mesh);
the split of the solid's seconds into the pair steps (_fold_in_some_order), the face matching (match_family_faces,
pipcore's since session 15) and the rest (rebuilding the shapes, welding), in ms, from the fastest of the runs; the
matching alone on the frame's solid (min of MATCH_REPEATS); the pair steps (shapes of non-zero weight - 1); the
solid's faces; and how many faces fell back in the matching (0 when every face found its family face). Words after
-- keep the cases whose shapes name one; ``--old FILE`` (a copy of an older core/exact_solid.py, e.g. session 14's
Python matching: `git show c459688:python/pip_addon/core/exact_solid.py > /tmp/old.py`) also times, in the same run
and frame, make and the matching with that file's match_family_faces in place of the current one.
"""
import importlib
import importlib.util
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples"))
import bench_render_general as shapes  # noqa: E402
import common  # noqa: E402

REPEATS = 3
MATCH_REPEATS = 5  # the matching alone, on the frame's solid (every case, the torus too)


def l_prism():
    return shapes.prism("L", [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)])


def comb4():
    return shapes.prism("comb", shapes.comb(4))


def torus():
    bpy.ops.mesh.primitive_torus_add(major_segments=12, minor_segments=6)
    return bpy.context.active_object


def icosphere():
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=1, radius=0.6)
    return bpy.context.active_object


#: (label, kind, shape makers in order, frames, repeats); the torus's frames are t = 0.1 … 0.9 in steps of 0.1
CASES = [("L, cube, octahedron", "BEZIER", [l_prism, lambda: shapes.cube("cube"),
                                            lambda: shapes.octahedron("octa")], [26, 51], REPEATS),
         ("L, cube, octa, comb 4", "PATCH", [l_prism, lambda: shapes.cube("cube"), lambda: shapes.octahedron("octa"),
                                             comb4], [26, 51], REPEATS),
         ("L, cube, octahedron", "SEQUENCE", [l_prism, lambda: shapes.cube("cube"),
                                              lambda: shapes.octahedron("octa")], [26, 76], REPEATS),
         ("torus, cube, ico", "BEZIER", [torus, lambda: shapes.cube("cube"), icosphere], list(range(11, 100, 10)), 1)]


def create(api, kind, objects):
    if kind == "BEZIER":
        return api.create_bezier_pip(objects)
    if kind == "PATCH":
        return api.create_patch([objects[:2], objects[2:]])
    return api.create_sequence(objects, frames=[1, 51, 101])


def best(run, repeats):
    """(min wall seconds of ``repeats`` runs of run(), its last result)."""
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = run()
        times.append(time.perf_counter() - start)
    return min(times), result


class Split:
    """Wall seconds spent in some functions of a module during a call, patched in for the call."""

    def __init__(self, module, names):
        self.module, self.names = module, names

    def run(self, call):
        """(total seconds, {name: seconds}, result) of call() with the names timed."""
        originals = {name: getattr(self.module, name) for name in self.names}
        spent = dict.fromkeys(self.names, 0.0)

        def timed(name):
            def wrapper(*args, **kwargs):
                start = time.perf_counter()
                try:
                    return originals[name](*args, **kwargs)
                finally:
                    spent[name] += time.perf_counter() - start
            return wrapper
        for name in self.names:
            setattr(self.module, name, timed(name))
        try:
            start = time.perf_counter()
            result = call()
            return time.perf_counter() - start, spent, result
        finally:
            for name, original in originals.items():
                setattr(self.module, name, original)


def split_solid(exact_solid, family, w, repeats):
    """(solid seconds, pair steps seconds, matching seconds, solid) of the fastest of ``repeats`` runs."""
    split = Split(exact_solid, ["_fold_in_some_order", "match_family_faces"])
    runs = [split.run(lambda: exact_solid.combination_solid(family, w)) for _ in range(repeats)]
    total, spent, solid = min(runs, key=lambda r: r[0])
    return total, spent["_fold_in_some_order"], spent["match_family_faces"], solid


class Matching:
    """Puts another match_family_faces (an older module's) in place of exact_solid's while it is entered."""

    def __init__(self, exact_solid, match):
        self.exact_solid, self.match, self.kept = exact_solid, match, None

    def __enter__(self):
        self.kept, self.exact_solid.match_family_faces = self.exact_solid.match_family_faces, self.match

    def __exit__(self, *exc):
        self.exact_solid.match_family_faces = self.kept


def rows(part, old, label, kind, makers, frames, repeats):
    shapes.new_scene()
    objects = [make() for make in makers]
    for k, obj in enumerate(objects):
        obj.location.x += 4 * k
    bpy.context.view_layer.update()
    obj = create(part("api"), kind, objects)
    family = part("mesh_io").read_family(obj.data)
    make = part("api").exact_solid_maker(obj)
    exact_solid = part("core.exact_solid")
    for frame in frames:
        bpy.context.scene.frame_set(frame)
        w = part("mesh_io").key_weights(obj.data)
        start = time.perf_counter()
        try:
            solid_seconds, steps, match, solid = split_solid(exact_solid, family, w, repeats)
        except ValueError as exc:  # pipcore.GeometryError: the kernel could not close a step
            print(f"{kind:<9} {label:<24} {frame:>5} {len(obj.data.polygons):>6} failed after "
                  f"{time.perf_counter() - start:.3f} s: {str(exc)[:90]}", flush=True)
            continue
        make_seconds, mesh = best(lambda: make(w, "bench solid"), repeats)
        alone, found = best(lambda: exact_solid.match_family_faces(solid.vertices, solid.face_sizes,
                                                                    solid.face_indices, family, w / w.sum()),
                            MATCH_REPEATS)
        line = (f"{kind:<9} {label:<24} {frame:>5} {len(obj.data.polygons):>6} {solid_seconds:>8.3f} "
                f"{make_seconds:>8.3f} {1e3 * steps:>8.1f} {1e3 * match:>7.2f} {1e3 * alone:>7.2f} "
                f"{1e3 * (solid_seconds - steps - match):>7.1f} {int((w > 0).sum()) - 1:>5} {len(mesh.polygons):>6} "
                f"{found.fallbacks:>5}")
        if old is not None:
            with Matching(exact_solid, old.match_family_faces):
                _, _, old_match, _ = split_solid(exact_solid, family, w, repeats)
                old_make, _ = best(lambda: make(w, "bench solid"), repeats)
            old_alone, was = best(lambda: old.match_family_faces(solid.vertices, solid.face_sizes, solid.face_indices,
                                                                  family, w / w.sum()), MATCH_REPEATS)
            line += f" | {1e3 * old_match:>7.2f} {1e3 * old_alone:>7.2f} {old_make:>8.3f} {was.fallbacks:>5}"
        print(line, flush=True)


def older_module(addon, path):
    """The module at ``path`` as a sibling of the add-on's core.exact_solid (its relative imports work)."""
    spec = importlib.util.spec_from_file_location(f"{addon.__name__}.core.old_exact_solid", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main():
    addon = common.enable_addon()

    def part(dotted):
        return importlib.import_module(f"{addon.__name__}.{dotted}")
    words = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []  # e.g. -- torus: those cases only
    old = None
    if "--old" in words:
        at = words.index("--old")
        old, words = older_module(addon, words[at + 1]), words[:at] + words[at + 2:]
    print(f"Exact solid of non-convex k-shape PIPs, Blender {bpy.app.version_string}, wall seconds, min of "
          f"{REPEATS} (1 for the torus) (kind, shapes, frame, PIP faces, solid s, make s, of the solid: pair steps ms, "
          f"matching ms, rest ms; matching alone ms (min of {MATCH_REPEATS}); pair steps, solid faces, fallbacks"
          + ("; | with --old's matching: matching ms, alone ms, make s, fallbacks)" if old else ")"))
    for case in CASES:
        if not words or any(word in case[0] for word in words):
            rows(part, old, *case)


if __name__ == "__main__":
    main()
