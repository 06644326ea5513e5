// Replays every input kept under tests/fuzz/regressions/{calibration,image}/ (bad inputs that
// broke or fooled a reader) and the seeds under tests/fuzz/seeds/ through the fuzz targets' own
// code (tests/fuzz/fuzz_terrain_common.h), in the normal and the sanitizer builds.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "../fuzz/fuzz_terrain_common.h"

namespace terrafis::fuzz {
namespace {

template <typename Target>
int Replay(const std::string& target, Target run) {
  int replayed = 0;
  for (const char* kind : {"regressions", "seeds"}) {
    const std::filesystem::path dir =
        std::filesystem::path(TERRAFIS_SOURCE_DIR) / "tests/fuzz" / kind / target;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (!entry.is_regular_file()) continue;
      SCOPED_TRACE(entry.path().string());
      std::ifstream in(entry.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
      run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++replayed;
    }
  }
  return replayed;
}

TEST(FuzzRegression, Calibration) { EXPECT_GE(Replay("calibration", FuzzCalibration), 8); }
TEST(FuzzRegression, Image) { EXPECT_GE(Replay("image", FuzzImage), 8); }

}  // namespace
}  // namespace terrafis::fuzz
