"""pipcore.hash128, the hash core.kept's keys take of an array's bytes (issue #13): MurmurHash3_x64_128 against the
reference values the mmh3 package documents (its README: mmh3.hash64("foo") and the empty string, the two halves
as signed little-endian 64-bit integers), then what core.kept needs of it: any changed byte, length or seed
changes it, and a numpy array hashes as its bytes."""
import os
import pathlib
import struct

import numpy as np
import pytest

os.environ.setdefault("PIPCORE_PATH", str(pathlib.Path(__file__).resolve().parents[2] / "build" / "cpp"))

from pip_addon.core import kept  # noqa: E402
from pip_addon.core.interpolate import native  # noqa: E402


def halves(data, seed=0):
    """The two signed 64-bit halves of hash128(data), as mmh3.hash64 returns them."""
    return struct.unpack("<qq", native().hash128(data, seed))


def test_reference_values():
    assert halves(b"foo") == (-2129773440516405919, 9128664383759220103)
    assert halves(b"") == (0, 0)  # seed 0, no bytes: the finalizer of zeros is zero


def test_every_byte_length_and_seed_counts():
    rng = np.random.default_rng(5)
    data = bytearray(rng.integers(0, 256, 1000, dtype=np.uint8).tobytes())
    seen = {native().hash128(bytes(data))}
    for position in (0, 7, 8, 15, 16, 500, 991, 999):  # block starts and ends, the tail
        changed = bytearray(data)
        changed[position] ^= 1
        seen.add(native().hash128(bytes(changed)))
    for length in (0, 1, 8, 9, 15, 16, 17, 999):
        seen.add(native().hash128(bytes(data[:length])))
    seen.add(native().hash128(bytes(data), 1))
    assert len(seen) == 1 + 8 + 8 + 1


def test_an_array_hashes_as_its_bytes_and_must_be_contiguous():
    values = np.arange(12, dtype=np.float64)
    assert native().hash128(values) == native().hash128(values.tobytes())
    with pytest.raises(ValueError, match="contiguous"):
        native().hash128(values[::2])


def test_kept_digests_with_it_once_pipcore_is_loaded():
    values = np.arange(12, dtype=np.float64)
    assert kept.BYTES_HASH[0](values) == native().hash128(values)
