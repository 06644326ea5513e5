# The labelling page's library (label/, tests in tests/label), the terrafis CLI and the benchmarks.
add_subdirectory(label)
add_subdirectory(terrafis)
# The benchmarks are not part of the default build (tests never run them, and they cost CI a
# minute of compiling): `cmake --build build --target benchmarks` or `./tools/run bench`.
if(TERRAFIS_BUILD_BENCHMARKS)
  add_subdirectory(bench EXCLUDE_FROM_ALL)
endif()
