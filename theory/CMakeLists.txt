granmod_library(granmod_theory theory
  src/material.cpp
  src/force_average.cpp
  src/fluctuation.cpp
  src/prediction.cpp
  src/size_moments.cpp
  src/refit.cpp)
# GSL for quadrature, Boost.Math (header-only) for Gamma; both stay private to the library.
target_link_libraries(granmod_theory PUBLIC granmod::base PRIVATE GSL::gsl Boost::headers)
