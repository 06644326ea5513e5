# Google Benchmark programs (bench_*): speed targets live here, not in unit tests.
find_package(benchmark REQUIRED)
