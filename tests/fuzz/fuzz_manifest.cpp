// libFuzzer target: the labelled-set manifest reader (CSV) (tests/fuzz/fuzz_common.h).
#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  terrafis::fuzz::FuzzManifest(data, size);
  return 0;
}
