# The exact rung on PETSc over MPI ranks (issue 44), where granmod-mpi is built.
if(TARGET granmod-mpi)
  add_test(NAME mpi/petsc_linear_response COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_petsc_linear.sh
    $<TARGET_FILE:granmod> $<TARGET_FILE:granmod-mpi>)
  set_tests_properties(mpi/petsc_linear_response PROPERTIES SKIP_RETURN_CODE 77)
endif()
