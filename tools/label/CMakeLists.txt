# terrafis_label: the labelling page of `terrafis label` (server, JSON API, report) with the page's
# HTML/JS/CSS compiled in. HTTP by Debian's header-only cpp-httplib (libcpp-httplib-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

file(GLOB TERRAFIS_LABEL_PAGE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page/*)
set(TERRAFIS_LABEL_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/label_assets.cpp)
# '|'-separated: a ';' list would be split into separate command arguments.
string(REPLACE ";" "|" TERRAFIS_LABEL_PAGE_ARG "${TERRAFIS_LABEL_PAGE}")
add_custom_command(OUTPUT ${TERRAFIS_LABEL_ASSETS}
  COMMAND ${CMAKE_COMMAND} "-DINPUTS=${TERRAFIS_LABEL_PAGE_ARG}" -DOUTPUT=${TERRAFIS_LABEL_ASSETS}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/EmbedAssets.cmake
  DEPENDS ${TERRAFIS_LABEL_PAGE} ${CMAKE_CURRENT_SOURCE_DIR}/EmbedAssets.cmake
  COMMENT "Embedding the labelling page" VERBATIM)

add_library(terrafis_label STATIC manifest.cpp report.cpp label_server.cpp processed.cpp
  ${TERRAFIS_LABEL_ASSETS})
target_include_directories(terrafis_label PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(terrafis_label PUBLIC terrafis::tuner terrafis::terrain
  PRIVATE PkgConfig::HTTPLIB fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)
terrafis_warnings(terrafis_label)
