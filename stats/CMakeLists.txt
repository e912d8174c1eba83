granmod_library(granmod_stats stats
  src/force_sample.cpp
  src/force_laws.cpp
  src/goodness.cpp
  src/histogram.cpp
  src/coordination.cpp
  src/irreversibility.cpp
  src/theory_fit.cpp)
# stats uses theory (the stiffness factor, errors); theory knows nothing of stats.
target_link_libraries(granmod_stats PUBLIC granmod::theory PRIVATE GSL::gsl Boost::headers)
