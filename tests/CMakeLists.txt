# Every test runs through ctest; GoogleTest from Debian's libgtest-dev.
find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per area; sources are globbed so that each area owns its folder. Every test
# is a ctest of its own, except the suites named after ONE_PROCESS_SUITES: each of those runs as one
# ctest (one process), because its SetUpTestSuite renders or teaches something every test of the
# suite reads, which one process per test would redo for each.
function(terrafis_test_area name dir)
  cmake_parse_arguments(ARG "" "" "ONE_PROCESS_SUITES" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARG_UNPARSED_ARGUMENTS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}"
    TERRAFIS_BINARY_DIR="${CMAKE_BINARY_DIR}")
  terrafis_warnings(${name})
  # The test code itself is compiled at -O1 in Release builds: the code under test is in the
  # libraries (at -O3), and gtest-heavy test sources take a third longer to compile at -O3. No
  # floating-point result depends on the level (no -ffast-math, SSE2 arithmetic).
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  # In the sanitizer build the test code (not the libraries under test) compiles at -O0: a sixth
  # faster to build, and the sanitizers check it the same.
  if(TERRAFIS_SANITIZE)
    target_compile_options(${name} PRIVATE -O0)
  endif()
  # GoogleTest's header costs two seconds per test file: parsed once per area instead.
  target_precompile_headers(${name} PRIVATE <gtest/gtest.h> <string> <vector>)
  set(excluded "")
  foreach(suite IN LISTS ARG_ONE_PROCESS_SUITES)
    add_test(NAME ${suite}.all COMMAND ${name} --gtest_filter=${suite}.*)
    set_tests_properties(${suite}.all PROPERTIES LABELS ${name})
    string(APPEND excluded ":${suite}.*")
  endforeach()
  if(excluded)
    string(SUBSTRING "${excluded}" 1 -1 excluded)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${excluded}"
      PROPERTIES LABELS ${name})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
  endif()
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
include(${CMAKE_CURRENT_SOURCE_DIR}/tunedata/tunedata_tests.cmake)
terrafis_test_area(terrain_tests ${CMAKE_CURRENT_SOURCE_DIR}/terrain terrafis::sim opencv_calib3d opencv_imgproc opencv_core)
# The sanitizer build (./tools/run test, build-harden/) runs terrain's readers' tests (calibration
# YAML, PNG/JPEG images, the fuzz regressions of both) against terrafis::terrain_core alone, not
# perception or the simulator (PCL, OSMesa), which keeps that build small. The normal build runs
# the same tests in terrain_tests.
if(TERRAFIS_SANITIZE)
  set(terrain_tests_dir ${CMAKE_CURRENT_SOURCE_DIR}/terrain)
  add_executable(terrain_reader_tests ${terrain_tests_dir}/calibration_reader_test.cpp
    ${terrain_tests_dir}/image_read_test.cpp ${terrain_tests_dir}/fuzz_regression_terrain_test.cpp)
  target_link_libraries(terrain_reader_tests PRIVATE terrafis::terrain_core opencv_imgcodecs
    opencv_imgproc opencv_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(terrain_reader_tests PRIVATE
    TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}" TERRAFIS_BINARY_DIR="${CMAKE_BINARY_DIR}")
  terrafis_warnings(terrain_reader_tests)
  gtest_discover_tests(terrain_reader_tests DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS terrain_reader_tests)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/layering/layering.cmake)
terrafis_test_area(label_tests ${CMAKE_CURRENT_SOURCE_DIR}/label terrafis_label terrafis::sim)
if(TARGET label_tests)  # the end-to-end test runs the binary in headless Chromium
  target_compile_definitions(label_tests PRIVATE TERRAFIS_CLI="$<TARGET_FILE:terrafis>")
  target_link_libraries(label_tests PRIVATE PkgConfig::HTTPLIB)
  add_dependencies(label_tests terrafis)
endif()
# The stereo assessment: accuracy on rendered scenes, the Middlebury pair (ground truth read with
# Debian's python3-numpy), and the `terrafis terrain` command's messages.
terrafis_test_area(stereo_tests ${CMAKE_CURRENT_SOURCE_DIR}/stereo terrafis::sim opencv_calib3d opencv_imgcodecs opencv_imgproc opencv_core)
if(TARGET stereo_tests)
  target_compile_definitions(stereo_tests PRIVATE TERRAFIS_CLI="$<TARGET_FILE:terrafis>"
    TERRAFIS_PYTHON3="/usr/bin/python3")
  add_dependencies(stereo_tests terrafis)
  # The rock scenes not developed on, pooled, and the large set: a report, not part of
  # the suite.
  add_test(NAME stereo_rocks_heldout
    COMMAND stereo_tests
    --gtest_filter=StereoAccuracy.RocksOnLargeScenesFoundWithF1AtLeast085:StereoAccuracy.RocksOnAllHeldOutScenesPooledFoundWithF1AtLeast085)
  set_tests_properties(stereo_rocks_heldout PROPERTIES LABELS report ENVIRONMENT TERRAFIS_REPORT=1
    TIMEOUT 1800)
  # The real pairs of ../shared/real_stereo rated by a person (skipped when absent), and the same
  # pairs at half resolution: reports.
  add_test(NAME stereo_real_pairs
    COMMAND stereo_tests --gtest_filter=RealPairs.SectorsWithinOneAndAHalfPointsOfThePersonsRatings)
  add_test(NAME stereo_real_pairs_half_resolution
    COMMAND stereo_tests --gtest_filter=RealPairs.HalfResolutionGivesVerdictsWithinOnePoint)
  set_tests_properties(stereo_real_pairs stereo_real_pairs_half_resolution PROPERTIES
    LABELS report ENVIRONMENT TERRAFIS_REPORT=1 TIMEOUT 600)
endif()
# Writers on a really full disk (a small tmpfs; skipped without root).
terrafis_test_area(disk_tests ${CMAKE_CURRENT_SOURCE_DIR}/disk terrafis::fis terrafis::tuner terrafis::sim)
if(TARGET disk_tests)  # `fmt --in-place` and `convert` run the binary
  target_compile_definitions(disk_tests PRIVATE TERRAFIS_CLI="$<TARGET_FILE:terrafis>")
  add_dependencies(disk_tests terrafis)
endif()
# Monocular motion navigation (Ravari et al. 2009): navigator, `terrafis motion`, closed loop.
terrafis_test_area(motion_tests ${CMAKE_CURRENT_SOURCE_DIR}/motion terrafis::sim terrafis::fis
  ONE_PROCESS_SUITES MotionCliTest)
if(TARGET motion_tests)
  target_compile_definitions(motion_tests PRIVATE TERRAFIS_CLI="$<TARGET_FILE:terrafis>")
  add_dependencies(motion_tests terrafis)
endif()
# The full closed-loop sweep (20 seeds of each grassland scenario, four controllers): an hour of
# rendering on two cores, so only with `ctest -L report`.
add_test(NAME motion_sweep COMMAND ${TERRAFIS_SOURCE_DIR}/tools/motion_sweep.sh
  $<TARGET_FILE:terrafis> ${CMAKE_BINARY_DIR}/motion_sweep 20 30)
set_tests_properties(motion_sweep PROPERTIES LABELS report TIMEOUT 36000)
terrafis_test_area(follow_tests ${CMAKE_CURRENT_SOURCE_DIR}/follow terrafis::sim
  ONE_PROCESS_SUITES IndoorPath)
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
# Every source in the .clang-format style (tools/check_format.sh --fix formats them).
find_program(TERRAFIS_CLANG_FORMAT clang-format)
if(TERRAFIS_CLANG_FORMAT)
  add_test(NAME format_check COMMAND ${TERRAFIS_SOURCE_DIR}/tools/check_format.sh)
  set_tests_properties(format_check PROPERTIES LABELS format_check)
endif()
