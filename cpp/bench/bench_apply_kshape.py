"""Benchmark inside Blender: the exact solid of non-convex Bézier PIPs, patches and PIP Sequences per frame (#12).

    blender -b --factory-startup --python-exit-code 1 --python cpp/bench/bench_apply_kshape.py [-- WORD...]

For each family (shapes exact in float32 from bench_render_general: an L prism, a comb prism of 4 teeth, a cube, an
octahedron; and a Blender torus 12 × 6 with a cube and an icosphere, float32 data) it builds the PIP with the
add-on's API and prints, at each of a few frames of 1..101: the PIP's faces; wall seconds (min of 3) of the
solid alone (core.exact_solid.combination_solid: the pair steps and the face matching) and of api.
exact_solid_maker's make (what Apply at Frame and each rendered frame cost: the solid, its looks, the new mesh);
the pair steps (shapes of non-zero weight - 1); the solid's faces; and how many faces fell back in the matching
(match_family_faces: 0 when every face found its family face). Words after -- keep the cases whose shapes name one.
"""
import importlib
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples"))
import bench_render_general as shapes  # noqa: E402
import common  # noqa: E402

REPEATS = 3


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


def rows(part, label, kind, makers, frames, repeats):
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
            solid_seconds, solid = best(lambda: exact_solid.combination_solid(family, w), repeats)
        except ValueError as exc:  # pipcore.GeometryError: the kernel could not close a step
            print(f"{kind:<9} {label:<24} {frame:>5} {len(obj.data.polygons):>6} failed after "
                  f"{time.perf_counter() - start:.3f} s: {str(exc)[:90]}", flush=True)
            continue
        make_seconds, mesh = best(lambda: make(w, "bench solid"), repeats)
        found = exact_solid.match_family_faces(solid.vertices, solid.face_sizes, solid.face_indices, family,
                                                     w / w.sum())
        print(f"{kind:<9} {label:<24} {frame:>5} {len(obj.data.polygons):>6} {solid_seconds:>8.3f} "
              f"{make_seconds:>8.3f} {int((w > 0).sum()) - 1:>5} {len(mesh.polygons):>6} {found.fallbacks:>5}",
              flush=True)


def main():
    addon = common.enable_addon()

    def part(dotted):
        return importlib.import_module(f"{addon.__name__}.{dotted}")
    print(f"Exact solid of non-convex k-shape PIPs, Blender {bpy.app.version_string}, wall seconds, min of "
          f"{REPEATS} (1 for the torus) (kind, shapes, frame, PIP faces, solid, make, pair steps, solid faces, "
          f"fallbacks)")
    only = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []  # e.g. -- torus: those cases only
    for case in CASES:
        if not only or any(word in case[0] for word in only):
            rows(part, *case)


if __name__ == "__main__":
    main()
