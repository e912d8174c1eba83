# The sweep and the notebooks (issue 6). The small sweep (N = 1000, 16 points, about two minutes)
# is the notebooks' input; both run in the plain build only, where they take minutes rather than
# the sanitizers' tens of minutes, and so does the Slurm array's. The resume test is tiny and runs
# everywhere.
add_test(NAME sweep/resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_resume.sh $<TARGET_FILE:granmod>)
add_test(NAME sweep/shards COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_shards.sh $<TARGET_FILE:granmod>)
add_test(NAME docs/claims_quoted COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_claims_quoted.sh ${PROJECT_SOURCE_DIR})
add_test(NAME docs/manual_links COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_manual_links.sh ${PROJECT_SOURCE_DIR})
if(NOT GRANMOD_SANITIZE)
  set(small_sweep ${CMAKE_BINARY_DIR}/sweep-small)
  add_test(NAME sweep/small COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_small.sh $<TARGET_FILE:granmod> ${small_sweep})
  set_tests_properties(sweep/small PROPERTIES FIXTURES_SETUP small_sweep)
  # A real single-node Slurm (issue 40): needs root for its daemons, skipped without.
  add_test(NAME sweep/slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_slurm.sh $<TARGET_FILE:granmod>)
  set_tests_properties(sweep/slurm PROPERTIES SKIP_RETURN_CODE 77)
  # The notebook draws its theory curves through the Python module.
  if(TARGET granmod_python)
    add_test(NAME notebooks/figures
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_notebooks.sh ${PROJECT_SOURCE_DIR}/notebooks ${small_sweep}
              ${CMAKE_BINARY_DIR}/notebook-figures)
    set_tests_properties(notebooks/figures PROPERTIES FIXTURES_REQUIRED small_sweep
      ENVIRONMENT "PYTHONPATH=${GRANMOD_PYTHON_BUILD_DIR}")
  else()
    message(STATUS "no Python module: the notebook test is not run")
  endif()
endif()
