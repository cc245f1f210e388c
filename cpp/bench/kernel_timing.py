"""The exact-solid kernel's share of what the add-on does, for the Blender benchmarks (bench_apply_general.py,
bench_render_stop.py)."""
import contextlib
import time


@contextlib.contextmanager
def kernel_timed(pipcore, spent):
    """Within the block, pipcore.general_family_boundary (as the add-on calls it) adds its CPU seconds to ``spent``
    (process time: all of the kernel's threads)."""
    kernel = pipcore.general_family_boundary

    def timed(*args, **kwargs):
        start = time.process_time()
        try:
            return kernel(*args, **kwargs)
        finally:
            spent.append(time.process_time() - start)
    pipcore.general_family_boundary = timed
    try:
        yield
    finally:
        pipcore.general_family_boundary = kernel
