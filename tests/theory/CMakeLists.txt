add_executable(test_theory
  test_hertz_mindlin.cpp
  test_force_average.cpp
  test_effective_medium.cpp
  test_fluctuation.cpp
  test_prediction.cpp
  test_size_moments.cpp)
target_link_libraries(test_theory PRIVATE granmod::theory Boost::headers Catch2::Catch2WithMain)
granmod_warnings(test_theory)
granmod_front_end(test_theory)
catch_discover_tests(test_theory TEST_PREFIX "theory/")
