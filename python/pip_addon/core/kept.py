"""Per-source work kept for sources whose arrays did not change (issue #13), keyed by what the work reads.

A rebuild reads its sources again (the user may have changed anything), but most rebuilds change one source or
none: a drag of A leaves B as it was, a new method or alignment leaves both. The work that depends on one
source's arrays alone (its loose parts with their walls removed and bent polygons split, each part's
Polyhedron, the vertex each PIP corner lands on) is handed out again when every array it reads has the same
dtype, shape and bytes as the last time in that slot: the key is a 16-byte digest of them (digest(), about 0.2 ms
per MB), never an object or its name, so an edit of any vertex, index or tessellation triangle misses.

Memory is bounded per slot (one slot per operand role, e.g. ("parts", "A", 0), or per loose part): the newest
PER_SLOT entries, so two PIPs that share a role (two plain PIPs' A) do not evict each other on every rebuild.
forget() drops everything (a file was loaded). No bpy: the add-on's core and its tests use it alike.
"""
import hashlib

import numpy as np

#: Entries kept per slot, newest last.
PER_SLOT = 2
#: slot → [(key, value)], newest last.
_kept = {}


def digest(*arrays):
    """16 bytes that differ when any of ``arrays`` (numpy arrays or None) differs in dtype, shape or a byte: a
    BLAKE2b digest of each array's dtype, shape and BYTES_HASH of its bytes."""
    hashed = hashlib.blake2b(digest_size=16)
    for array in arrays:
        if array is None:
            hashed.update(b"none;")
            continue
        array = np.ascontiguousarray(array)
        hashed.update(f"{array.dtype.str}{array.shape};".encode())
        hashed.update(BYTES_HASH[0](array))
    return hashed.digest()


def _blake2b(array):
    """16 bytes: BLAKE2b of the contiguous ``array``'s bytes (about 1 ms per MB)."""
    return hashlib.blake2b(array.data, digest_size=16).digest()


#: The 16-byte hash digest() takes of an array's bytes: BLAKE2b, or pipcore.hash128 (MurmurHash3, about 5×
#: faster: 1 of a rebuild's 20 ms at 6,000 faces went to digests, #13) once core.interpolate, which loads
#: pipcore, hands it over (use_bytes_hash). Either way a changed byte changes the key.
BYTES_HASH = [_blake2b]


def use_bytes_hash(function):
    """Make ``function`` (contiguous array → bytes) the hash digest() takes of an array's bytes."""
    BYTES_HASH[0] = function


def kept(slot, key, compute):
    """compute() for ``key`` (a digest of everything compute reads, plus any other argument it takes), handed
    out again while ``key`` is among the newest PER_SLOT keys of ``slot``. A compute() that raises keeps
    nothing. The value is shared: callers must not change it in place."""
    entries = _kept.setdefault(slot, [])
    for i, (kept_key, value) in enumerate(entries):
        if kept_key == key:
            entries.append(entries.pop(i))
            return value
    value = compute()
    entries.append((key, value))
    del entries[:-PER_SLOT]
    return value


def forget():
    """Drop every kept value (another file was loaded, the add-on is unregistered)."""
    _kept.clear()


def size():
    """How many values are kept, over all slots (for tests)."""
    return sum(len(entries) for entries in _kept.values())
