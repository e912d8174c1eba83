# The Python module `granmod` (pybind11), for Debian's /usr/bin/python3. From the build tree:
#   PYTHONPATH=build/release/python /usr/bin/python3 -c "import granmod"
pybind11_add_module(granmod_python NO_EXTRAS granmod_module.cpp theory_bindings.cpp packing_bindings.cpp analysis_bindings.cpp
  interop_bindings.cpp modes_bindings.cpp)  # no LTO: a long serial link for nothing measurable
set_target_properties(granmod_python PROPERTIES OUTPUT_NAME granmod
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(granmod_python PRIVATE granmod::theory granmod::stats granmod::dem granmod::interop granmod::workflows)
target_compile_definitions(granmod_python PRIVATE GRANMOD_VERSION="${PROJECT_VERSION}")
granmod_warnings(granmod_python)
granmod_front_end(granmod_python)

set(GRANMOD_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
  "Where cmake --install puts the Python module (relative to the prefix)")
install(TARGETS granmod_python LIBRARY DESTINATION ${GRANMOD_PYTHON_INSTALL_DIR})

if(GRANMOD_BUILD_TESTS)
  add_test(NAME python/pytest
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python/pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GRANMOD=$<TARGET_FILE:granmod>")
endif()
