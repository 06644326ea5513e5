# libFuzzer targets (TERRAFIS_FUZZ=ON, clang): one executable per reader, run by tools/fuzz.sh.
# The libraries are built with -fsanitize=fuzzer-no-link (coverage only); only these link the
# libFuzzer driver.
foreach(target rules fll fis fcl manifest)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE terrafis::fis terrafis::tuner)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  terrafis_warnings(fuzz_${target})
endforeach()
# terrain's readers are built from their own sources only, not the whole simulator library (OSMesa
# renderer and all), which keeps the sanitizer build of these two targets small.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
set(terrain_src ${TERRAFIS_SOURCE_DIR}/terrain/src/sim)
add_executable(fuzz_calibration fuzz_calibration.cpp ${terrain_src}/calibration.cpp
  ${terrain_src}/camera.cpp ${terrain_src}/files.cpp)
target_link_libraries(fuzz_calibration PRIVATE yaml-cpp opencv_core Eigen3::Eigen)
add_executable(fuzz_image fuzz_image.cpp ${terrain_src}/image.cpp ${terrain_src}/files.cpp)
target_link_libraries(fuzz_image PRIVATE opencv_imgcodecs opencv_imgproc opencv_core Eigen3::Eigen)
foreach(target calibration image)
  target_include_directories(fuzz_${target} PRIVATE ${TERRAFIS_SOURCE_DIR}/terrain/include)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  terrafis_warnings(fuzz_${target})
endforeach()
add_custom_target(fuzz_all DEPENDS fuzz_rules fuzz_fll fuzz_fis fuzz_fcl fuzz_manifest
  fuzz_calibration fuzz_image)
