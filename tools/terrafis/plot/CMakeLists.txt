# terrafis_plot: line charts and heat maps drawn with cairo, shared by the CLI's subcommands
# (plot, and the tuner's history and before/after charts). Include as "plot/plot.h".
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(fmt REQUIRED)

add_library(terrafis_plot STATIC plot.cpp)
target_include_directories(terrafis_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(terrafis_plot PUBLIC terrafis::fis PRIVATE PkgConfig::CAIRO fmt::fmt)
terrafis_warnings(terrafis_plot)
