// A fresh, empty working directory for the running GoogleTest test, under the build tree and
// named after its suite and test, so tests running in parallel ctest processes never share one.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace terrafis::test_support {

inline std::filesystem::path FreshTestDirectory(const std::string& area) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(TERRAFIS_BINARY_DIR) / area /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace terrafis::test_support
