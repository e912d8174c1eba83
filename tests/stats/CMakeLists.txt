add_executable(test_stats
  test_force_laws.cpp
  test_fitting.cpp
  test_histogram_coordination.cpp
  test_irreversibility.cpp
  test_theory_fit.cpp
  test_portable_random.cpp)
target_link_libraries(test_stats PRIVATE granmod::stats Catch2::Catch2WithMain)
granmod_warnings(test_stats)
granmod_front_end(test_stats)
catch_discover_tests(test_stats TEST_PREFIX "stats/")
