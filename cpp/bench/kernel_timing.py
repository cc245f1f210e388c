"""The exact-solid kernel's share of what the add-on does, for the Blender benchmarks (bench_apply_general.py,
bench_render_stop.py)."""
import contextlib
import time


@contextlib.contextmanager
def kernel_timed(pipcore, spent, walls=None):
    """Within the block, pipcore.general_family_boundary (as the add-on calls it) adds its CPU seconds to ``spent``
    (process time: all of the kernel's threads) and, when ``walls`` is a list, its wall seconds to ``walls`` (with
    the kernel in threads, CPU seconds exceed wall seconds: both shares are worth printing)."""
    kernel = pipcore.general_family_boundary

    def timed(*args, **kwargs):
        start, wall = time.process_time(), time.perf_counter()
        try:
            return kernel(*args, **kwargs)
        finally:
            spent.append(time.process_time() - start)
            if walls is not None:
                walls.append(time.perf_counter() - wall)
    pipcore.general_family_boundary = timed
    try:
        yield
    finally:
        pipcore.general_family_boundary = kernel
