"""pipcore.opposite_faces (issue #13): the polygons that cancel in pairs, against a brute-force reference that
compares every two polygons' vertex cycles (rotations of one against the reversal of the other)."""
import os
import pathlib

import numpy as np
import pytest

os.environ.setdefault("PIPCORE_PATH", str(pathlib.Path(__file__).resolve().parents[2] / "build" / "cpp"))

from pip_addon.core.interpolate import native  # noqa: E402


def opposite(p, q):
    """True when polygon q is polygon p's vertices in the opposite cyclic order."""
    r = list(reversed(q))
    return len(p) == len(q) and any(r[k:] + r[:k] == list(p) for k in range(len(r)))


def brute_force(polygons):
    """The rule as documented: polygons in increasing order, each paired with the lowest-numbered opposite
    polygon not paired yet."""
    dropped = [False] * len(polygons)
    for f, p in enumerate(polygons):
        if dropped[f]:
            continue
        g = next((g for g, q in enumerate(polygons) if g != f and not dropped[g] and opposite(p, q)), None)
        if g is not None:
            dropped[f] = dropped[g] = True
    return dropped


def call(polygons, vertices=12):
    sizes = np.array([len(p) for p in polygons], np.int32)
    indices = np.array([v for p in polygons for v in p], np.int32)
    return native().opposite_faces(np.zeros((vertices, 3)), sizes, indices).tolist()


@pytest.mark.parametrize("seed", range(6))
def test_random_soups_match_brute_force(seed):
    """Random polygons over few vertices, with reversed, rotated and repeated copies (three walls on one cycle,
    a polygon and its copy the same way round), so that pairing order matters."""
    rng = np.random.default_rng(seed)
    polygons = []
    for _ in range(40):
        choice = rng.random()
        if polygons and choice < 0.4:
            p = list(polygons[rng.integers(len(polygons))])
            p = p[::-1] if rng.random() < 0.7 else p
            k = int(rng.integers(len(p)))
            polygons.append(p[k:] + p[:k])
        else:
            polygons.append([int(v) for v in rng.choice(12, size=int(rng.integers(3, 6)), replace=False)])
    want = brute_force(polygons)
    assert any(want), "the soup must have walls"
    assert call(polygons) == want


def test_glued_cubes_wall_and_errors():
    """Two quads of one wall cancel, a third one like the second (rotated) stays: its partner is taken; a
    copy the same way round cancels nothing; a bad index is a ValueError."""
    assert call([[0, 1, 2, 3], [3, 2, 1, 0], [2, 1, 0, 3]]) == [True, True, False]
    assert call([[0, 1, 2, 3], [1, 2, 3, 0]]) == [False, False]
    with pytest.raises(ValueError):
        call([[0, 1, 20]])
