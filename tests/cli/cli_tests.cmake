# The CLI tests run the terrafis binary (included from tests/CMakeLists.txt after the cli_tests
# area is declared): they need its path and must be built after it.
if(TARGET cli_tests)
  target_compile_definitions(cli_tests PRIVATE TERRAFIS_CLI="$<TARGET_FILE:terrafis>"
    TERRAFIS_CLI_DATA="${CMAKE_CURRENT_LIST_DIR}/data")
  add_dependencies(cli_tests terrafis)
endif()
