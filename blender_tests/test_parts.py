"""Multi-part sources: loose parts paired by optimal assignment, overridable; a part alone grows from a point."""
import bpy
import numpy as np
import pytest

from helpers import add_primitive, hull_of_sums, join, pip_object, rebuild, run_pip, select_pair, \
    signed_volume, world_mesh

VOLUME_RTOL = 1e-5  # float32 storage and mixing; sums of a few parts


def parts_by_x(vertices, splits):
    """Split world vertices into groups by x coordinate thresholds (parts are far apart along x)."""
    edges = [-np.inf, *splits, np.inf]
    return [vertices[(vertices[:, 0] > lo) & (vertices[:, 0] <= hi)] for lo, hi in zip(edges, edges[1:])]


@pytest.fixture
def two_to_three(empty_scene):
    """A: cubes of size 1.6 at x=-4 and 2.4 at x=+4. B: spheres r 0.8 at x=-4, 1.2 at x=+4, 0.5 at x=10."""
    empty_scene.frame_start, empty_scene.frame_end = 1, 21
    cubes = [add_primitive("cube", f"C{i}", location=(x, 0, 0), scale=(s, s, s))
             for i, (x, s) in enumerate([(-4, 0.8), (4, 1.2)])]
    spheres = [add_primitive("icosphere", f"S{i}", location=(x, 0, 0), scale=(r, r, r))
               for i, (x, r) in enumerate([(-4, 0.8), (4, 1.2), (10, 0.5)])]
    a, b = join(cubes, "A"), join(spheres, "B")
    select_pair(a, b)
    assert run_pip() == {'FINISHED'}
    return a, b, pip_object()


def mid_reference(a, b, pairing):
    """Σ hull((A_i + B_j)/2) over pairing [(i, j)] plus B's unpaired far sphere scaled by 1/2 (volume/8)."""
    parts_a = parts_by_x(world_mesh(a)[0], [0])
    parts_b = parts_by_x(world_mesh(b)[0], [0, 7])
    total = sum(hull_of_sums(parts_a[i], parts_b[j], 0.5).volume for i, j in pairing)
    return total + hull_of_sums(parts_b[2], parts_b[2], 0.5).volume / 8


def test_parts_are_counted_and_paired_nearest(two_to_three):
    a, b, obj = two_to_three
    assert tuple(obj.pip.stat_parts) == (2, 3)
    assert len(obj.pip.pairs) == 3 and sum(p.part_a == -1 for p in obj.pip.pairs) == 1
    assert obj.pip.stat_mid_volume == pytest.approx(mid_reference(a, b, [(0, 0), (1, 1)]), rel=VOLUME_RTOL)
    assert sorted(set(item.value for item in obj.data.attributes["pip_pair"].data)) == [0, 1, 2]


def test_ends_are_a_and_b(two_to_three, empty_scene):
    a, b, obj = two_to_three
    for frame, source in ((1, a), (21, b)):
        empty_scene.frame_set(frame)
        assert signed_volume(*world_mesh(obj)) == pytest.approx(signed_volume(*world_mesh(source)),
                                                                rel=VOLUME_RTOL)
    empty_scene.frame_set(1)  # the unpaired sphere starts as a point at its own centre
    far = world_mesh(obj)[0]
    far = far[far[:, 0] > 7]
    assert len(far) > 0 and np.ptp(far, axis=0).max() < 1e-5  # float32 coordinates of size 10: ~1e-6


def test_user_pairing_overrides_the_assignment(two_to_three):
    a, b, obj = two_to_three
    real = [p for p in obj.pip.pairs if p.part_a >= 0]
    real[0].part_b, real[1].part_b = real[1].part_b, real[0].part_b  # swap: small cube ↔ big sphere
    assert obj.pip.custom_pairs
    assert rebuild() == {'FINISHED'}
    assert obj.pip.stat_mid_volume == pytest.approx(mid_reference(a, b, [(0, 1), (1, 0)]), rel=VOLUME_RTOL)
    assert bpy.ops.pip.auto_pairs() == {'FINISHED'}
    assert obj.pip.stat_mid_volume == pytest.approx(mid_reference(a, b, [(0, 0), (1, 1)]), rel=VOLUME_RTOL)


def test_invalid_user_pairing_falls_back_with_a_note(two_to_three):
    a, b, obj = two_to_three
    obj.pip.pairs[0].part_b = obj.pip.pairs[1].part_b  # one part of B used twice, another not at all
    assert rebuild() == {'FINISHED'}
    assert "automatic pairs used" in obj.pip.status
    assert obj.pip.stat_mid_volume == pytest.approx(mid_reference(a, b, [(0, 0), (1, 1)]), rel=VOLUME_RTOL)
