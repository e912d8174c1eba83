add_library(granmod_stats
  src/force_sample.cpp
  src/force_laws.cpp
  src/goodness.cpp
  src/histogram.cpp
  src/coordination.cpp
  src/irreversibility.cpp)
add_library(granmod::stats ALIAS granmod_stats)
set_target_properties(granmod_stats PROPERTIES EXPORT_NAME stats)
target_include_directories(granmod_stats PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# stats uses theory (the stiffness factor, errors); theory knows nothing of stats.
target_link_libraries(granmod_stats PUBLIC granmod::theory PRIVATE GSL::gsl Boost::headers)
granmod_warnings(granmod_stats)

install(TARGETS granmod_stats EXPORT granmodTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
