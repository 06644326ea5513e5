# terrafis::terrain_core — what every robot-side stage and the simulator share: images and their
# readers/writers, the pinhole camera and rig model with its calibration files, the pose/IMU/
# command types and atomic file writing. Small on purpose: the sanitizer build and the readers'
# tests and fuzz targets need only this.
file(GLOB TERRAFIS_TERRAIN_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(terrafis_terrain_core ${TERRAFIS_TERRAIN_CORE_SOURCES})
add_library(terrafis::terrain_core ALIAS terrafis_terrain_core)
set_target_properties(terrafis_terrain_core PROPERTIES EXPORT_NAME terrain_core
  OUTPUT_NAME terrafis_terrain_core POSITION_INDEPENDENT_CODE ON)
target_include_directories(terrafis_terrain_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(terrafis_terrain_core PUBLIC cxx_std_20)
# Eigen is the only third-party library visible in the public headers (header-only); fis for its
# atomic file writer.
target_link_libraries(terrafis_terrain_core PUBLIC Eigen3::Eigen
  PRIVATE terrafis::fis opencv_core opencv_imgproc opencv_imgcodecs yaml-cpp)
terrafis_warnings(terrafis_terrain_core)
terrafis_fuzz_coverage(terrafis_terrain_core)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
