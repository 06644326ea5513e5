# Google Benchmark programs (bench_*): speed targets live here, not in unit tests.
find_package(benchmark REQUIRED)

# Evaluator speed: Howard et al. Table 2 and the chained rocks -> roughness -> traversability system.
add_executable(bench_fis bench_fis.cpp)
target_link_libraries(bench_fis PRIVATE terrafis::fis benchmark::benchmark)
terrafis_warnings(bench_fis)
