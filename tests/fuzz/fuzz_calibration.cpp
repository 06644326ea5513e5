// libFuzzer target: terrain's calibration reader (OpenCV-style YAML)
// (tests/fuzz/fuzz_terrain_common.h).
#include <cstddef>
#include <cstdint>

#include "fuzz_terrain_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  terrafis::fuzz::FuzzCalibration(data, size);
  return 0;
}
