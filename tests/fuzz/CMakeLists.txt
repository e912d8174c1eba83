# The readers' fuzz harness in every build, driven by seeded mutations for a bounded time (under
# AddressSanitizer + UBSan in the sanitize build); bench/fuzz.sh runs it with libFuzzer.
add_executable(mutate_readers mutate_readers.cpp ${PROJECT_SOURCE_DIR}/bench/fuzz/fuzz_readers.cpp)
target_link_libraries(mutate_readers PRIVATE granmod::dem granmod::interop)
granmod_warnings(mutate_readers)
granmod_front_end(mutate_readers)
add_test(NAME fuzz/readers_mutated
  COMMAND mutate_readers ${CMAKE_CURRENT_SOURCE_DIR}/../fuzz_corpus 30 1)
