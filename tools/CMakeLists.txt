# The labelling page's library (label/, tests in tests/label), the terrafis CLI and the benchmarks.
add_subdirectory(label)
add_subdirectory(terrafis)
if(TERRAFIS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
