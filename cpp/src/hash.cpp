// MurmurHash3_x64_128 (pip/hash.hpp): the public-domain reference algorithm, blocks read with memcpy so that any
// alignment is fine; little-endian, as every platform the add-on ships for.
#include "pip/hash.hpp"

#include <cstring>

namespace pip {
namespace {

constexpr uint64_t kC1 = 0x87c37b91114253d5ULL;
constexpr uint64_t kC2 = 0x4cf5ad432745937fULL;

uint64_t rotl(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

uint64_t fmix(uint64_t k) {
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdULL;
  k ^= k >> 33;
  k *= 0xc4ceb9fe1a85ec53ULL;
  k ^= k >> 33;
  return k;
}

uint64_t mix1(uint64_t k) { return rotl(k * kC1, 31) * kC2; }
uint64_t mix2(uint64_t k) { return rotl(k * kC2, 33) * kC1; }

}  // namespace

std::array<uint8_t, 16> hash128(const void* data, size_t size, uint64_t seed) {
  const auto* bytes = static_cast<const uint8_t*>(data);
  uint64_t h1 = seed, h2 = seed;
  const size_t blocks = size / 16;
  for (size_t i = 0; i < blocks; ++i) {
    uint64_t k1, k2;
    std::memcpy(&k1, bytes + 16 * i, 8);
    std::memcpy(&k2, bytes + 16 * i + 8, 8);
    h1 ^= mix1(k1);
    h1 = rotl(h1, 27) + h2;
    h1 = h1 * 5 + 0x52dce729;
    h2 ^= mix2(k2);
    h2 = rotl(h2, 31) + h1;
    h2 = h2 * 5 + 0x38495ab5;
  }
  const size_t rest = size - 16 * blocks;
  if (rest > 0) {  // the tail, zero-padded: the reference's byte switch, little-endian
    uint64_t k1 = 0, k2 = 0;
    std::memcpy(&k1, bytes + 16 * blocks, rest < 8 ? rest : 8);
    if (rest > 8) std::memcpy(&k2, bytes + 16 * blocks + 8, rest - 8);
    if (rest > 8) h2 ^= mix2(k2);
    h1 ^= mix1(k1);
  }
  h1 ^= size;
  h2 ^= size;
  h1 += h2;
  h2 += h1;
  h1 = fmix(h1);
  h2 = fmix(h2);
  h1 += h2;
  h2 += h1;
  std::array<uint8_t, 16> out;
  std::memcpy(out.data(), &h1, 8);
  std::memcpy(out.data() + 8, &h2, 8);
  return out;
}

}  // namespace pip
