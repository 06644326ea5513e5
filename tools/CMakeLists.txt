# The terrafis CLI and the benchmarks.
add_subdirectory(terrafis)
if(TERRAFIS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
