# The terrafis command-line tool: one binary with subcommands.
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
file(GLOB TERRAFIS_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(terrafis ${TERRAFIS_CLI_SOURCES})
target_link_libraries(terrafis PRIVATE terrafis::fis CLI11::CLI11 fmt::fmt)
target_compile_definitions(terrafis PRIVATE TERRAFIS_VERSION="${PROJECT_VERSION}"
  TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}")
terrafis_warnings(terrafis)
install(TARGETS terrafis RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
