# Google Benchmark programs (bench_*): speed targets live here, not in unit tests.
find_package(benchmark REQUIRED)
# The DOP tuner: 24 trapezoid parameters on 17 samples to convergence (target < 100 ms).
add_executable(bench_tuner bench_tuner.cpp)
target_link_libraries(bench_tuner PRIVATE terrafis::tuner benchmark::benchmark)
target_compile_definitions(bench_tuner PRIVATE TERRAFIS_SOURCE_DIR="${TERRAFIS_SOURCE_DIR}")
terrafis_warnings(bench_tuner)
