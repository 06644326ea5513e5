// libFuzzer target: fuzzylite's FLL reader, then the compiler, evaluator and writers on every
// model it accepts (tests/fuzz/fuzz_common.h).
#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  terrafis::fuzz::FuzzFormat(data, size, terrafis::fis::Format::kFll);
  return 0;
}
