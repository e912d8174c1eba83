# granmod_library(TARGET EXPORT_NAME SOURCES...): one of granmod's static libraries, with its
# public headers under include/, the alias granmod::EXPORT_NAME, the project's warnings, and
# installed into the exported CMake package.
function(granmod_library target export_name)
  add_library(${target} ${ARGN})
  add_library(granmod::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  granmod_warnings(${target})
  install(TARGETS ${target} EXPORT granmodTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
