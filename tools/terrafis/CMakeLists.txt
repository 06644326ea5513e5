# The terrafis command-line tool: one binary with subcommands. Every *.cpp here is part of it, so a
# new subcommand is one new *_command.cpp file (see command.h).
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)

add_subdirectory(plot)

# The demo's default system is compiled into the binary, so `terrafis demo` needs no files: the
# shipped rules/traversability.rules when it exists, otherwise the Howard et al. (2001) Table 2
# system in default_traversability.rules.
set(TERRAFIS_DEMO_RULES ${TERRAFIS_SOURCE_DIR}/rules/traversability.rules)
set(TERRAFIS_DEMO_NAME "rules/traversability.rules")
if(NOT EXISTS ${TERRAFIS_DEMO_RULES})
  set(TERRAFIS_DEMO_RULES ${CMAKE_CURRENT_SOURCE_DIR}/default_traversability.rules)
  set(TERRAFIS_DEMO_NAME "tools/terrafis/default_traversability.rules")
endif()
set(TERRAFIS_DEMO_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_demo_rules.cpp)
add_custom_command(OUTPUT ${TERRAFIS_DEMO_CPP}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${TERRAFIS_DEMO_RULES} -DOUTPUT=${TERRAFIS_DEMO_CPP}
    "-DNAME=${TERRAFIS_DEMO_NAME}"
    -P ${TERRAFIS_SOURCE_DIR}/tools/cmake/TerrafisEmbedText.cmake
  DEPENDS ${TERRAFIS_DEMO_RULES} ${TERRAFIS_SOURCE_DIR}/tools/cmake/TerrafisEmbedText.cmake
  COMMENT "Embedding ${TERRAFIS_DEMO_RULES} for terrafis demo")
# A rules/traversability.rules added later is picked up at the next configure.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${TERRAFIS_SOURCE_DIR}/rules)

# Two binaries (terrain_binary.h): `terrafis` has the fis-only commands and links no OpenCV, PCL or
# OSMesa, so it starts at once; `terrafis-terrain` has every command, and `terrafis` execs it for
# the terrain commands below (and for `tune` on stereo pairs). The sources both share are compiled
# once; a new *_command.cpp is a fis command unless it is added to this list.
set(TERRAFIS_TERRAIN_ONLY_SOURCES demo_command.cpp follow_command.cpp label_command.cpp
  motion_command.cpp sim_command.cpp terrain_command.cpp tune_set_stereo.cpp terrain_binary.cpp)
file(GLOB TERRAFIS_CLI_SOURCES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM TERRAFIS_CLI_SOURCES ${TERRAFIS_TERRAIN_ONLY_SOURCES} launcher.cpp)
add_library(terrafis_cli_common OBJECT ${TERRAFIS_CLI_SOURCES})
target_include_directories(terrafis_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(terrafis_cli_common PUBLIC terrafis::fis terrafis::tuner terrafis_plot
  CLI11::CLI11 fmt::fmt)
target_compile_definitions(terrafis_cli_common PRIVATE TERRAFIS_VERSION="${PROJECT_VERSION}"
  TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}")
terrafis_warnings(terrafis_cli_common)
# Build time: every command includes CLI11 (header-only, five seconds of parsing per file), so the
# CLI's sources share it precompiled; and they compile at -O1 in Release, since their work is
# parsing options and calling the libraries (at -O3), not computing.
set(TERRAFIS_CLI_PRECOMPILED <CLI/CLI.hpp> <fmt/format.h> <string> <vector>)
target_precompile_headers(terrafis_cli_common PRIVATE ${TERRAFIS_CLI_PRECOMPILED})
target_compile_options(terrafis_cli_common PRIVATE $<$<CONFIG:Release>:-O1>)
# The sanitizer build runs the CLI only in the tune tests: there it compiles at -O0.
if(TERRAFIS_SANITIZE)
  target_compile_options(terrafis_cli_common PRIVATE -O0)
endif()

add_executable(terrafis_full_cli ${TERRAFIS_TERRAIN_ONLY_SOURCES} ${TERRAFIS_DEMO_CPP})
set_target_properties(terrafis_full_cli PROPERTIES OUTPUT_NAME terrafis-terrain)
target_link_libraries(terrafis_full_cli PRIVATE terrafis_cli_common terrafis::sim terrafis_label)
target_compile_definitions(terrafis_full_cli PRIVATE TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}")
terrafis_warnings(terrafis_full_cli)
target_precompile_headers(terrafis_full_cli PRIVATE ${TERRAFIS_CLI_PRECOMPILED})
target_compile_options(terrafis_full_cli PRIVATE $<$<CONFIG:Release>:-O1>)

add_executable(terrafis launcher.cpp)
target_link_libraries(terrafis PRIVATE terrafis_cli_common)
terrafis_warnings(terrafis)
# Whatever runs `terrafis` (tests, tools/run demo) may need terrafis-terrain beside it. The
# sanitizer build (tools/run test) runs `terrafis` only for fis commands (tuner_tests' `tune` on
# feature sets), so there it does not pull in the terrain library (PCL, OpenCV, OSMesa), which it
# would otherwise compile with the sanitizers for nothing.
if(NOT TERRAFIS_SANITIZE)
  add_dependencies(terrafis terrafis_full_cli)
endif()
install(TARGETS terrafis terrafis_full_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
