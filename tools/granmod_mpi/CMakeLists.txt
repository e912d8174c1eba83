# granmod-mpi: the exact rung over MPI ranks on PETSc (dem_verify/petsc), built where PETSc is.
add_executable(granmod-mpi main.cpp)
target_link_libraries(granmod-mpi PRIVATE granmod_dem_petsc granmod::dem granmod::workflows CLI11::CLI11 nlohmann_json::nlohmann_json
  PkgConfig::PETSC)
target_compile_definitions(granmod-mpi PRIVATE GRANMOD_VERSION="${PROJECT_VERSION}")
granmod_warnings(granmod-mpi)
granmod_front_end(granmod-mpi)
set_target_properties(granmod-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS granmod-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
