# Google Benchmark programs (bench_*): speed targets live here, not in unit tests.
find_package(benchmark REQUIRED)

# Evaluator speed: Howard et al. Table 2 and the chained rocks -> roughness -> traversability system
# (the shipped rules/ files).
add_executable(bench_fis bench_fis.cpp)
target_link_libraries(bench_fis PRIVATE terrafis::fis benchmark::benchmark)
target_compile_definitions(bench_fis PRIVATE TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}")
terrafis_warnings(bench_fis)
# terrafis against fuzzylite 6 (Debian's libfuzzylite-dev) on the same systems, in the same run.
find_library(TERRAFIS_FUZZYLITE_LIBRARY fuzzylite)
if(TERRAFIS_FUZZYLITE_LIBRARY)
  add_executable(bench_vs_fuzzylite bench_vs_fuzzylite.cpp)
  target_link_libraries(bench_vs_fuzzylite PRIVATE terrafis::fis benchmark::benchmark
    ${TERRAFIS_FUZZYLITE_LIBRARY})
  target_compile_definitions(bench_vs_fuzzylite PRIVATE TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}")
  terrafis_warnings(bench_vs_fuzzylite)
endif()
# The DOP tuner: 24 trapezoid parameters on 17 samples to convergence (target < 100 ms).
add_executable(bench_tuner bench_tuner.cpp)
target_link_libraries(bench_tuner PRIVATE terrafis::tuner benchmark::benchmark)
target_compile_definitions(bench_tuner PRIVATE TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}")
terrafis_warnings(bench_tuner)
# The .rules front end: parse + check of a 100 000-rule file, fmt, and checking a shipped file.
add_executable(bench_rules bench_rules.cpp)
target_link_libraries(bench_rules PRIVATE terrafis::fis benchmark::benchmark)
target_compile_definitions(bench_rules PRIVATE TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}")
terrafis_warnings(bench_rules)
# Simulator: 640x480 OSMesa frames with readback (target >= 30 frames/s mono, <= 50 k triangles).
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE terrafis::sim benchmark::benchmark)
terrafis_warnings(bench_sim)
# Stereo terrain assessment: full pipeline at 640x480 (target >= 10 Hz) with per-stage shares, side
# by side with the bare StereoSGBM it is built on, at 640x480 and 1280x960 (target: <= 1.5x), on
# the real pairs of ../shared/real_stereo (when present) and rendered frames.
add_executable(bench_stereo bench_stereo.cpp)
target_link_libraries(bench_stereo PRIVATE terrafis::sim opencv_calib3d opencv_imgproc
  opencv_core benchmark::benchmark)
target_compile_definitions(bench_stereo PRIVATE TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}")
terrafis_warnings(bench_stereo)
# Generated C (terrafis export --c) against the engine on rules/traversability.rules, and the
# generated code's object size: the header is exported at build time and compiled as C99 at -O2.
set(TERRAFIS_EXPORT_HEADER ${CMAKE_CURRENT_BINARY_DIR}/traversability_export.h)
set(TERRAFIS_EXPORT_C ${CMAKE_CURRENT_BINARY_DIR}/traversability_export.c)
add_custom_command(OUTPUT ${TERRAFIS_EXPORT_HEADER}
  COMMAND terrafis export ${TERRAFIS_SOURCE_DIR}/rules/traversability.rules
    --c ${TERRAFIS_EXPORT_HEADER} --prefix trav
  DEPENDS terrafis ${TERRAFIS_SOURCE_DIR}/rules/traversability.rules
  COMMENT "Exporting rules/traversability.rules as C")
file(WRITE ${TERRAFIS_EXPORT_C} "#include \"traversability_export.h\"\n"
  "void trav_bench_eval(const double* in, double* out);\n"
  "int trav_bench_inputs(void);\nint trav_bench_outputs(void);\n"
  "void trav_bench_eval(const double* in, double* out) { trav_eval(in, out); }\n"
  "int trav_bench_inputs(void) { return TRAV_N_IN; }\n"
  "int trav_bench_outputs(void) { return TRAV_N_OUT; }\n")
set_source_files_properties(${TERRAFIS_EXPORT_C} PROPERTIES OBJECT_DEPENDS ${TERRAFIS_EXPORT_HEADER})
add_library(bench_export_generated OBJECT ${TERRAFIS_EXPORT_C})
target_include_directories(bench_export_generated PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(bench_export_generated PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
target_compile_options(bench_export_generated PRIVATE -O2 -Wall -Wextra -pedantic)
add_executable(bench_export bench_export.cpp $<TARGET_OBJECTS:bench_export_generated>)
target_link_libraries(bench_export PRIVATE terrafis::fis benchmark::benchmark m)
target_compile_definitions(bench_export PRIVATE TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}"
  "TERRAFIS_EXPORT_OBJECT=\"$<TARGET_OBJECTS:bench_export_generated>\"")
terrafis_warnings(bench_export)
# Monocular motion navigation (Ravari et al. 2009): tracking + scoring + decision per 640x480
# frame with 250 features (target >= 60 frames/s on one core) and the fuzzy systems' share.
add_executable(bench_motion bench_motion.cpp)
target_link_libraries(bench_motion PRIVATE terrafis::sim benchmark::benchmark)
terrafis_warnings(bench_motion)
# Teach-and-replay: replay cost per 320x240 frame with 60 features (target >= 100 frames/s, 1 core).
add_executable(bench_follow bench_follow.cpp)
target_link_libraries(bench_follow PRIVATE terrafis::sim opencv_core benchmark::benchmark)
terrafis_warnings(bench_follow)
# Every benchmark program, for `cmake --build build --target benchmarks` (this folder is not in
# the default build).
get_property(terrafis_bench_targets DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
add_custom_target(benchmarks)
add_dependencies(benchmarks ${terrafis_bench_targets})
