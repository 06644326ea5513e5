# terrafis::terrain — perception and navigation, the code that runs on a robot: the stereo terrain
# assessment (Howard et al. 2001; src/stereo/, PCL only in ground_plane.cpp), the stereo feature
# extraction for tuning sets (src/tunedata/), feature tracking (src/features/), the monocular
# motion navigator (Ravari et al. 2009; src/motion/), teach and replay with the funnel lane (Chen &
# Birchfield 2009; src/follow/) and the Controller interface. Depends on terrafis::terrain_core
# and terrafis::fis only: no simulator header is reachable from here.
# SHA-256 of image content for the stereo feature cache (src/tunedata).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# PCL's plane fit (VoxelGrid + SACSegmentation) for the stereo slope; private to src/stereo/.
find_package(PCL 1.10 REQUIRED COMPONENTS common filters sample_consensus segmentation)

file(GLOB_RECURSE TERRAFIS_PERCEPTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The stereo assessment and the motion navigator embed the shipped rule files, so that they need
# no files at run time (an installed or relocated binary keeps working); other rule files can still
# be given at run time.
set(TERRAFIS_PERCEPTION_EMBEDDED_SOURCES)
function(terrafis_perception_embed_rules rules_file header prefix)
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
  set(TERRAFIS_PERCEPTION_EMBEDDED_SOURCES ${TERRAFIS_PERCEPTION_EMBEDDED_SOURCES} ${output}
    PARENT_SCOPE)
endfunction()
terrafis_perception_embed_rules(traversability.rules embedded_traversability_rules.h
  kTraversabilityRules)
terrafis_perception_embed_rules(motion_scoring.rules embedded_motion_rules.h
  kMotionScoringRules)
terrafis_perception_embed_rules(motion_steering.rules embedded_motion_rules.h
  kMotionSteeringRules)
terrafis_perception_embed_rules(motion_steering_avoid.rules embedded_motion_rules.h
  kMotionSteeringAvoidRules)
# The stereo pipeline's fingerprint (stereo_pair.h, StereoPipelineFingerprint): SHA-256 of the code
# that turns a pair's files into features, hashed as a build step whenever one of these files
# changes, so that feature caches notice any change of that code.
file(GLOB TERRAFIS_STEREO_PIPELINE_FILES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/stereo/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/stereo/*.h)
list(APPEND TERRAFIS_STEREO_PIPELINE_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/include/terrafis/terrain/terrain_assessment.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/terrafis/terrain/stereo_pair.h
  ${TERRAFIS_SOURCE_DIR}/terrain/core/src/image.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/tunedata/stereo_set_features.cpp)
string(REPLACE ";" "|" terrafis_stereo_pipeline_list "${TERRAFIS_STEREO_PIPELINE_FILES}")
set(TERRAFIS_STEREO_FINGERPRINT_HEADER ${CMAKE_CURRENT_BINARY_DIR}/stereo_pipeline_fingerprint.h)
add_custom_command(OUTPUT ${TERRAFIS_STEREO_FINGERPRINT_HEADER}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${TERRAFIS_STEREO_FINGERPRINT_HEADER}
    -DBASE=${TERRAFIS_SOURCE_DIR}/terrain "-DFILES=${terrafis_stereo_pipeline_list}"
    "-DNAMESPACE=terrafis::terrain::detail" -DCONSTANT=kStereoPipelineFingerprint
    -P ${TERRAFIS_SOURCE_DIR}/tools/cmake/TerrafisFingerprint.cmake
  DEPENDS ${TERRAFIS_STEREO_PIPELINE_FILES} ${TERRAFIS_SOURCE_DIR}/tools/cmake/TerrafisFingerprint.cmake
  COMMENT "Fingerprinting the stereo pipeline's sources"
  VERBATIM)
add_library(terrafis_terrain ${TERRAFIS_PERCEPTION_SOURCES} ${TERRAFIS_PERCEPTION_EMBEDDED_SOURCES}
  ${TERRAFIS_STEREO_FINGERPRINT_HEADER})
add_library(terrafis::terrain ALIAS terrafis_terrain)
set_target_properties(terrafis_terrain PROPERTIES EXPORT_NAME terrain OUTPUT_NAME terrafis_terrain
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(terrafis_terrain PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(terrafis_terrain PUBLIC cxx_std_20)
# fis is public: TerrainAssessor::program() hands out the compiled rules.
target_link_libraries(terrafis_terrain PUBLIC terrafis::terrain_core terrafis::fis
  PRIVATE ${OpenCV_LIBS} ${PCL_LIBRARIES} yaml-cpp nlohmann_json::nlohmann_json OpenSSL::Crypto)
target_include_directories(terrafis_terrain PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/stereo
  ${CMAKE_CURRENT_SOURCE_DIR}/src/motion ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(terrafis_terrain SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(terrafis_terrain PRIVATE ${PCL_DEFINITIONS})
terrafis_warnings(terrafis_terrain)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
