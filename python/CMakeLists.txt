# The Python package `granmod`: the pybind11 extension granmod._core beside the package's pure
# Python (__init__.py: numpy matrices, to_frame(), Python warnings), its stubs and py.typed.
# From the build tree:
#   PYTHONPATH=build/release/python /usr/bin/python3 -c "import granmod"
set(GRANMOD_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "The build tree's folder for PYTHONPATH")
pybind11_add_module(granmod_python NO_EXTRAS granmod_module.cpp theory_bindings.cpp packing_bindings.cpp analysis_bindings.cpp
  interop_bindings.cpp modes_bindings.cpp relax_export_bindings.cpp)  # no LTO: a long serial link for nothing measurable
set_target_properties(granmod_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${GRANMOD_PYTHON_BUILD_DIR}/granmod)
target_link_libraries(granmod_python PRIVATE granmod::theory granmod::stats granmod::dem granmod::interop granmod::workflows)
target_compile_definitions(granmod_python PRIVATE GRANMOD_VERSION="${PROJECT_VERSION}")
granmod_warnings(granmod_python)
granmod_front_end(granmod_python)

set(granmod_python_sources __init__.py __init__.pyi py.typed)
foreach(source IN LISTS granmod_python_sources)
  configure_file(granmod/${source} ${GRANMOD_PYTHON_BUILD_DIR}/granmod/${source} COPYONLY)
endforeach()

# Where cmake --install puts the package: the prefix's own site folder as its interpreter sees
# it, decided when installing (so `cmake --install --prefix P` is honoured): a virtual
# environment's site-packages, Debian's dist-packages for /usr/local and /usr, else the
# prefix's lib/python3.X/site-packages (then on PYTHONPATH). GRANMOD_PYTHON_SITE_DIR, a
# folder relative to the prefix, overrides.
set(GRANMOD_PYTHON_SITE_DIR "" CACHE STRING
  "Where cmake --install puts the Python package, relative to the prefix (empty: the prefix's site folder)")
install(CODE "
  set(granmod_site \"${GRANMOD_PYTHON_SITE_DIR}\")
  if(granmod_site STREQUAL \"\")
    execute_process(COMMAND \"${Python_EXECUTABLE}\" \"${CMAKE_CURRENT_SOURCE_DIR}/site_folder.py\" \"\${CMAKE_INSTALL_PREFIX}\"
      OUTPUT_VARIABLE granmod_site OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  endif()
  set(GRANMOD_PYTHON_SITE \"\${CMAKE_INSTALL_PREFIX}/\${granmod_site}\")
")
install(CODE "file(INSTALL DESTINATION \"\${GRANMOD_PYTHON_SITE}/granmod\" TYPE MODULE FILES \"$<TARGET_FILE:granmod_python>\")")
foreach(source IN LISTS granmod_python_sources)
  install(CODE "file(INSTALL DESTINATION \"\${GRANMOD_PYTHON_SITE}/granmod\" TYPE FILE FILES \"${CMAKE_CURRENT_SOURCE_DIR}/granmod/${source}\")")
endforeach()

if(GRANMOD_BUILD_TESTS)
  add_test(NAME python/pytest
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python/pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${GRANMOD_PYTHON_BUILD_DIR};GRANMOD=$<TARGET_FILE:granmod>")
  # mypy --strict over the stubs and a user script calling every public function.
  add_test(NAME python/mypy
    COMMAND ${Python_EXECUTABLE} -m mypy --config-file ${CMAKE_CURRENT_SOURCE_DIR}/typing/mypy.ini
            --cache-dir ${CMAKE_CURRENT_BINARY_DIR}/mypy-cache
            ${CMAKE_CURRENT_SOURCE_DIR}/typing/user_script.py ${GRANMOD_PYTHON_BUILD_DIR}/granmod/__init__.pyi)
  set_tests_properties(python/mypy PROPERTIES ENVIRONMENT "MYPYPATH=${GRANMOD_PYTHON_BUILD_DIR}")
  # cmake --install and pip install, then import with no PYTHONPATH (reuses this build folder).
  add_test(NAME python/install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_install.sh
                                      ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(python/install PROPERTIES RUN_SERIAL TRUE)
endif()
