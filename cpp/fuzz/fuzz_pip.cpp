// libFuzzer target: bytes -> two (possibly damaged) polyhedra -> Polyhedron, interpolate, combine.
// Build with -DPIP_BUILD_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ and run, e.g.:
//   build-fuzz/cpp/fuzz_pip -max_total_time=600 -max_len=64
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size > 0 && data[0] % 4 == 0) pip::fuzz::run_bent_multiscale(data + 1, size - 1);  // #11
  else pip::fuzz::run_one(data, size);
  return 0;
}
