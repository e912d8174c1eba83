add_executable(granmod_bench_fit fit_forces_bench.cpp)
target_link_libraries(granmod_bench_fit PRIVATE granmod::stats)
granmod_warnings(granmod_bench_fit)

# The readers' libFuzzer harness (bench/fuzz.sh builds it with clang; GRANMOD_FUZZ instruments
# every library for it).
if(GRANMOD_FUZZ)
  add_executable(granmod_fuzz_readers fuzz/fuzz_readers.cpp)
  target_link_libraries(granmod_fuzz_readers PRIVATE granmod::dem granmod::interop)
  target_link_options(granmod_fuzz_readers PRIVATE -fsanitize=fuzzer)
endif()
