# The tunedata tests: the stereo feature cache, `terrafis tune` on image sets, and the accuracy of
# the tuned traversability index on unseen simulator scenes. The full accuracy sweep is its own
# executable with the ctest label `report` (run with `ctest -L report`).
terrafis_test_area(tunedata_tests ${CMAKE_CURRENT_LIST_DIR} terrafis::sim terrafis::tuner
  terrafis::fis ONE_PROCESS_SUITES FeatureCacheTest TuneImagesCliTest)
add_executable(tunedata_report_tests ${CMAKE_CURRENT_LIST_DIR}/report/accuracy_report_test.cpp)
target_link_libraries(tunedata_report_tests PRIVATE terrafis::sim terrafis::tuner terrafis::fis
  GTest::gtest GTest::gtest_main)
target_include_directories(tunedata_report_tests PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../support)
terrafis_warnings(tunedata_report_tests)
gtest_discover_tests(tunedata_report_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS report TIMEOUT 1800)
target_compile_definitions(tunedata_report_tests PRIVATE
  TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}")
# The fingerprint script's test runs CMake itself.
target_compile_definitions(tunedata_tests PRIVATE TERRAFIS_CMAKE="${CMAKE_COMMAND}")
foreach(target tunedata_tests tunedata_report_tests)
  target_compile_definitions(${target} PRIVATE TERRAFIS_CLI="$<TARGET_FILE:terrafis>")
  add_dependencies(${target} terrafis)
endforeach()
