# Google Benchmark programs (bench_*): speed targets live here, not in unit tests.
find_package(benchmark REQUIRED)
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE terrafis::terrain benchmark::benchmark)
terrafis_warnings(bench_sim)
