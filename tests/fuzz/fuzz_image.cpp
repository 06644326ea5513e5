// libFuzzer target: terrain's PNG/JPEG reader (tests/fuzz/fuzz_terrain_common.h).
#include <cstddef>
#include <cstdint>

#include "fuzz_terrain_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  terrafis::fuzz::FuzzImage(data, size);
  return 0;
}
