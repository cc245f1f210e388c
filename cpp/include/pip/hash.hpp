#pragma once
// A fast 128-bit hash of raw bytes, for the add-on's "is this array the same as last time" keys (core/kept.py).
#include <array>
#include <cstddef>
#include <cstdint>

namespace pip {

/// MurmurHash3_x64_128 (Austin Appleby, public domain) of `size` bytes at `data` with `seed`: 16 bytes, about
/// 5 GB/s, where BLAKE2b does about 1 GB/s (#13). Not cryptographic: for change detection of arrays, never
/// against an adversary. Complexity O(size).
std::array<uint8_t, 16> hash128(const void* data, size_t size, uint64_t seed = 0);

}  // namespace pip
