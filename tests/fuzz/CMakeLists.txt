# libFuzzer targets (TERRAFIS_FUZZ=ON, clang): one executable per reader, run by tools/fuzz.sh.
# The libraries are built with -fsanitize=fuzzer-no-link (coverage only); only these link the
# libFuzzer driver.
foreach(target rules fll fis fcl manifest)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE terrafis::fis terrafis::tuner)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  terrafis_warnings(fuzz_${target})
endforeach()
add_custom_target(fuzz_all DEPENDS fuzz_rules fuzz_fll fuzz_fis fuzz_fcl fuzz_manifest)
