# Every test runs through ctest; GoogleTest from Debian's libgtest-dev.
find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per area; sources are globbed so that each area owns its folder.
function(terrafis_test_area name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}"
    TERRAFIS_BINARY_DIR="${CMAKE_BINARY_DIR}")
  terrafis_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endfunction()

terrafis_test_area(fis_tests ${CMAKE_CURRENT_SOURCE_DIR}/fis terrafis::fis)
terrafis_test_area(cli_tests ${CMAKE_CURRENT_SOURCE_DIR}/cli)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/consumer/consumer_test.cmake)
terrafis_test_area(tuner_tests ${CMAKE_CURRENT_SOURCE_DIR}/tuner terrafis::tuner)
terrafis_test_area(export_tests ${CMAKE_CURRENT_SOURCE_DIR}/export terrafis::fis terrafis::tuner dl)
if(TARGET export_tests)
  target_include_directories(export_tests PRIVATE ${TERRAFIS_SOURCE_DIR}/fis/runtime)
endif()
terrafis_test_area(interop_tests ${CMAKE_CURRENT_SOURCE_DIR}/interop terrafis::fis)
# libfuzzylite is the reference; linked after gtest_main because it exports a main() of its own.
target_link_libraries(interop_tests PRIVATE fuzzylite)
# Replays tests/fuzz/regressions/<target>/* through the fuzz targets' code in every build.
terrafis_test_area(fuzz_regression_tests ${CMAKE_CURRENT_SOURCE_DIR}/fuzz terrafis::tuner)
terrafis_test_area(terrain_tests ${CMAKE_CURRENT_SOURCE_DIR}/terrain terrafis::terrain opencv_calib3d opencv_imgproc opencv_core)
terrafis_test_area(follow_tests ${CMAKE_CURRENT_SOURCE_DIR}/follow terrafis::terrain)
if(TARGET tuner_tests)  # the `terrafis tune` tests run the binary
  target_compile_definitions(tuner_tests PRIVATE TERRAFIS_CLI="$<TARGET_FILE:terrafis>")
  add_dependencies(tuner_tests terrafis)
endif()
# The teach-and-replay evaluation protocol (Chen & Birchfield 2009): minutes of simulation, so
# only under `ctest -L report`; writes report.md / report.json into the build tree.
if(TARGET terrafis)
  add_test(NAME follow_evaluation
    COMMAND terrafis follow evaluate --out ${CMAKE_BINARY_DIR}/follow_evaluation)
  set_tests_properties(follow_evaluation PROPERTIES LABELS report TIMEOUT 7200)
endif()
