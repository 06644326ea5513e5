# libFuzzer targets (TERRAFIS_FUZZ=ON, clang): one executable per reader, run by tools/fuzz.sh.
# fis, the tuner and the terrain core are built with -fsanitize=fuzzer-no-link (coverage only,
# terrafis_fuzz_coverage); only these link the libFuzzer driver.
foreach(target rules fll fis fcl manifest)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE terrafis::fis terrafis::tuner)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  terrafis_warnings(fuzz_${target})
endforeach()
# terrain's readers link terrafis::terrain_core alone, not perception or the simulator (PCL,
# OSMesa), which keeps the fuzz build of these two targets small.
add_executable(fuzz_calibration fuzz_calibration.cpp)
target_link_libraries(fuzz_calibration PRIVATE terrafis::terrain_core opencv_core)
add_executable(fuzz_image fuzz_image.cpp)
target_link_libraries(fuzz_image PRIVATE terrafis::terrain_core opencv_imgcodecs opencv_imgproc
  opencv_core)
foreach(target calibration image)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  terrafis_warnings(fuzz_${target})
endforeach()
add_custom_target(fuzz_all DEPENDS fuzz_rules fuzz_fll fuzz_fis fuzz_fcl fuzz_manifest
  fuzz_calibration fuzz_image)
