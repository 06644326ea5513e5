# The terrafis command-line tool: one binary with subcommands. Every *.cpp here is part of it, so a
# new subcommand is one new *_command.cpp file (see command.h).
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)

add_subdirectory(plot)
add_subdirectory(label)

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

file(GLOB TERRAFIS_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(terrafis ${TERRAFIS_CLI_SOURCES} ${TERRAFIS_DEMO_CPP})
target_include_directories(terrafis PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(terrafis PRIVATE terrafis::fis terrafis::tuner terrafis::terrain terrafis_plot terrafis_label
  CLI11::CLI11 fmt::fmt)
target_compile_definitions(terrafis PRIVATE TERRAFIS_VERSION="${PROJECT_VERSION}"
  TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}")
terrafis_warnings(terrafis)
install(TARGETS terrafis RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
