add_executable(test_io test_file_claim.cpp test_atomic_file.cpp)
target_link_libraries(test_io PRIVATE granmod::io Catch2::Catch2WithMain)
granmod_warnings(test_io)
catch_discover_tests(test_io TEST_PREFIX "io/")
