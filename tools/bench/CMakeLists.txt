# Google Benchmark programs (bench_*): speed targets live here, not in unit tests.
find_package(benchmark REQUIRED)

# Evaluator speed: Howard et al. Table 2 and the chained rocks -> roughness -> traversability system.
add_executable(bench_fis bench_fis.cpp)
target_link_libraries(bench_fis PRIVATE terrafis::fis benchmark::benchmark)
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
