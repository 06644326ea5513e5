# terrafis::terrain — perception, simulator and navigation (OpenCV, Eigen, yaml-cpp, OSMesa).
# Sources under src/ are globbed recursively: src/sim/ is the simulator; other issues add folders.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d video features2d videoio)
# Tests and tools that check the simulator's images use OpenCV directly (e.g. stereo matching).
set_target_properties(${OpenCV_LIBS} PROPERTIES IMPORTED_GLOBAL TRUE)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
# SHA-256 of image content for the stereo feature cache (src/tunedata).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED osmesa)
# PCL's plane fit (VoxelGrid + SACSegmentation) for the stereo slope; private to src/stereo/.
find_package(PCL 1.10 REQUIRED COMPONENTS common filters sample_consensus segmentation)

file(GLOB_RECURSE TERRAFIS_TERRAIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The stereo assessment and the motion navigator embed the shipped rule files, so that they need
# no files at run time (an installed or relocated binary keeps working); other rule files can still
# be given at run time.
set(TERRAFIS_TERRAIN_EMBEDDED_SOURCES)
function(terrafis_terrain_embed_rules rules_file header prefix)
  set(input ${TERRAFIS_SOURCE_DIR}/rules/${rules_file})
  get_filename_component(stem ${rules_file} NAME_WE)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/embedded_${stem}_rules.cpp)
  add_custom_command(OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${output}
      "-DNAME=rules/${rules_file}" "-DNAMESPACE=terrafis::terrain::detail"
      "-DHEADER=${header}" "-DPREFIX=${prefix}"
      -P ${TERRAFIS_SOURCE_DIR}/tools/cmake/TerrafisEmbedText.cmake
    DEPENDS ${input} ${TERRAFIS_SOURCE_DIR}/tools/cmake/TerrafisEmbedText.cmake
    COMMENT "Embedding rules/${rules_file} in terrafis::terrain")
  set(TERRAFIS_TERRAIN_EMBEDDED_SOURCES ${TERRAFIS_TERRAIN_EMBEDDED_SOURCES} ${output} PARENT_SCOPE)
endfunction()
terrafis_terrain_embed_rules(traversability.rules embedded_traversability_rules.h
  kTraversabilityRules)
terrafis_terrain_embed_rules(motion_scoring.rules embedded_motion_rules.h
  kMotionScoringRules)
terrafis_terrain_embed_rules(motion_steering.rules embedded_motion_rules.h
  kMotionSteeringRules)
terrafis_terrain_embed_rules(motion_steering_avoid.rules embedded_motion_rules.h
  kMotionSteeringAvoidRules)
# The stereo pipeline's fingerprint (stereo_pair.h, StereoPipelineFingerprint): SHA-256 of the code
# that turns a pair's files into features, hashed as a build step whenever one of these files
# changes, so that feature caches notice any change of that code.
file(GLOB TERRAFIS_STEREO_PIPELINE_FILES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/stereo/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/stereo/*.h)
list(APPEND TERRAFIS_STEREO_PIPELINE_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/include/terrafis/terrain/terrain_assessment.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/terrafis/terrain/stereo_pair.h
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/image.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/tunedata/stereo_set_features.cpp)
string(REPLACE ";" "|" terrafis_stereo_pipeline_list "${TERRAFIS_STEREO_PIPELINE_FILES}")
set(TERRAFIS_STEREO_FINGERPRINT_HEADER ${CMAKE_CURRENT_BINARY_DIR}/stereo_pipeline_fingerprint.h)
add_custom_command(OUTPUT ${TERRAFIS_STEREO_FINGERPRINT_HEADER}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${TERRAFIS_STEREO_FINGERPRINT_HEADER}
    -DBASE=${CMAKE_CURRENT_SOURCE_DIR} "-DFILES=${terrafis_stereo_pipeline_list}"
    "-DNAMESPACE=terrafis::terrain::detail" -DCONSTANT=kStereoPipelineFingerprint
    -P ${TERRAFIS_SOURCE_DIR}/tools/cmake/TerrafisFingerprint.cmake
  DEPENDS ${TERRAFIS_STEREO_PIPELINE_FILES} ${TERRAFIS_SOURCE_DIR}/tools/cmake/TerrafisFingerprint.cmake
  COMMENT "Fingerprinting the stereo pipeline's sources"
  VERBATIM)
add_library(terrafis_terrain ${TERRAFIS_TERRAIN_SOURCES} ${TERRAFIS_TERRAIN_EMBEDDED_SOURCES}
  ${TERRAFIS_STEREO_FINGERPRINT_HEADER})
add_library(terrafis::terrain ALIAS terrafis_terrain)
set_target_properties(terrafis_terrain PROPERTIES EXPORT_NAME terrain OUTPUT_NAME terrafis_terrain
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(terrafis_terrain PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(terrafis_terrain PUBLIC cxx_std_20)
# Eigen is the only third-party library visible in the public headers (header-only).
# fis is public: TerrainAssessor::program() hands out the compiled rules.
target_link_libraries(terrafis_terrain PUBLIC Eigen3::Eigen terrafis::fis
  PRIVATE ${OpenCV_LIBS} ${PCL_LIBRARIES} yaml-cpp nlohmann_json::nlohmann_json
  OpenSSL::Crypto ${OSMESA_LINK_LIBRARIES})
target_include_directories(terrafis_terrain PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/stereo
  ${CMAKE_CURRENT_SOURCE_DIR}/src/motion ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(terrafis_terrain SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(terrafis_terrain PRIVATE ${PCL_DEFINITIONS})
# OSMesa by full path (not an imported target), so the installed package needs no pkg-config.
target_include_directories(terrafis_terrain PRIVATE ${OSMESA_INCLUDE_DIRS})
# Shipped scenarios: the source tree for builds, <prefix>/share/terrafis/scenarios when installed
# (found beside the running binary, at the configured prefix, or via $TERRAFIS_SCENARIO_DIR).
include(GNUInstallDirs)
target_compile_definitions(terrafis_terrain PRIVATE
  TERRAFIS_TERRAIN_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios"
  TERRAFIS_TERRAIN_INSTALLED_SCENARIO_DIR="${CMAKE_INSTALL_FULL_DATADIR}/terrafis/scenarios")
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/terrafis/scenarios
  FILES_MATCHING PATTERN "*.yaml" PATTERN "README.md" PATTERN "previews" EXCLUDE)
terrafis_warnings(terrafis_terrain)
terrafis_install_component(terrain TARGETS terrafis_terrain
  DEPENDENCIES "Eigen3 NO_MODULE" "OpenCV COMPONENTS core imgproc imgcodecs calib3d video features2d videoio"
  "yaml-cpp" "nlohmann_json" "PCL COMPONENTS common filters sample_consensus segmentation"
  "OpenSSL COMPONENTS Crypto")
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
