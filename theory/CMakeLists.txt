add_library(granmod_theory
  src/errors.cpp
  src/material.cpp
  src/force_average.cpp
  src/fluctuation.cpp
  src/prediction.cpp)
add_library(granmod::theory ALIAS granmod_theory)
set_target_properties(granmod_theory PROPERTIES EXPORT_NAME theory)
target_include_directories(granmod_theory PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(granmod_theory PUBLIC cxx_std_20)
# GSL for quadrature, Boost.Math (header-only) for Gamma; both stay private to the library.
target_link_libraries(granmod_theory PRIVATE GSL::gsl Boost::headers)
granmod_warnings(granmod_theory)

install(TARGETS granmod_theory EXPORT granmodTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
