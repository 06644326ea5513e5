# terrafis::sim — the simulator, a test bed for the robot-side libraries: the world built from a
# scenario, the OSMesa renderer, the simulated robot, the scenario files (scenarios/), the
# closed-loop drive harness with its controller table, teach-and-replay runs and their evaluation,
# and labelled stereo sets. Depends on terrafis::terrain (perception), never the reverse.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED osmesa)

file(GLOB TERRAFIS_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(terrafis_sim ${TERRAFIS_SIM_SOURCES})
add_library(terrafis::sim ALIAS terrafis_sim)
set_target_properties(terrafis_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME terrafis_sim
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(terrafis_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(terrafis_sim PUBLIC terrafis::terrain
  PRIVATE ${OpenCV_LIBS} yaml-cpp nlohmann_json::nlohmann_json ${OSMESA_LINK_LIBRARIES})
# OSMesa by full path (not an imported target), so the installed package needs no pkg-config.
target_include_directories(terrafis_sim PRIVATE ${OSMESA_INCLUDE_DIRS})
# Shipped scenarios: the source tree for builds, <prefix>/share/terrafis/scenarios when installed
# (found beside the running binary, at the configured prefix, or via $TERRAFIS_SCENARIO_DIR).
target_compile_definitions(terrafis_sim PRIVATE
  TERRAFIS_TERRAIN_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios"
  TERRAFIS_TERRAIN_INSTALLED_SCENARIO_DIR="${CMAKE_INSTALL_FULL_DATADIR}/terrafis/scenarios")
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/terrafis/scenarios
  FILES_MATCHING PATTERN "*.yaml" PATTERN "README.md" PATTERN "previews" EXCLUDE)
terrafis_warnings(terrafis_sim)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
