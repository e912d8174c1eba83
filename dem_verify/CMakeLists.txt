find_package(OpenMP REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# CHOLMOD (Debian libsuitesparse-dev) for the linear response's supernodal Cholesky, SuiteSparseQR
# for the rigidity matrix's rank; they call whichever BLAS the system provides (Debian's
# alternatives: OpenBLAS once libopenblas-dev is in).
include(${PROJECT_SOURCE_DIR}/cmake/GranmodSuiteSparse.cmake)
# Spectra (Debian libspectra-dev, header-only over Eigen): the modes' shift-invert Lanczos.
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsShiftSolver.h REQUIRED)
granmod_library(granmod_dem dem
  src/cell.cpp
  src/scene.cpp
  src/thread_layout.cpp
  src/engine_frictionless.cpp
  src/engine_coulomb.cpp
  src/engine_no_slip.cpp
  src/pair_list.cpp
  src/measure.cpp
  src/prepare.cpp
  src/frictionless_course.cpp
  src/frictional_course.cpp
  src/random_gas.cpp
  src/sizes.cpp
  src/materials.cpp
  src/enthalpy_minimiser.cpp
  src/preparation_checkpoint.cpp
  src/preparation_options.cpp
  src/packing_file.cpp
  src/probe.cpp
  src/linear_network.cpp
  src/linear_response.cpp
  src/block_cg.cpp
  src/network_blocks.cpp
  src/prestressed_solver.cpp
  src/sparse_lu.cpp
  src/rigidity.cpp
  src/modes.cpp
  src/block_lanczos.cpp
  src/dynamical_matrix.cpp
  src/density_of_states.cpp
  src/ladder.cpp)
# The engine is a template over the contact law (compile-time policies), instantiated once per
# law in the library (src/engine_*.cpp). The theory headers and OpenMP stay part of its public
# interface.
target_link_libraries(granmod_dem PUBLIC granmod::theory granmod::stats OpenMP::OpenMP_CXX
  PRIVATE granmod::io nlohmann_json::nlohmann_json Eigen3::Eigen GranmodDeps::SuiteSparse)
target_include_directories(granmod_dem PRIVATE ${SPECTRA_INCLUDE_DIR})
# In a unity build its sources compile in three batches, one per room: the engine, the
# preparation with the packing file and the probes, the linear response (Eigen and CHOLMOD).
set_target_properties(granmod_dem PROPERTIES UNITY_BUILD_MODE GROUP)
set_source_files_properties(src/cell.cpp src/scene.cpp src/thread_layout.cpp src/engine_frictionless.cpp
  src/engine_coulomb.cpp src/engine_no_slip.cpp src/pair_list.cpp src/measure.cpp PROPERTIES UNITY_GROUP engine)
set_source_files_properties(src/prepare.cpp src/frictionless_course.cpp src/frictional_course.cpp src/random_gas.cpp src/sizes.cpp src/materials.cpp src/enthalpy_minimiser.cpp src/preparation_checkpoint.cpp src/preparation_options.cpp
  src/packing_file.cpp src/probe.cpp src/ladder.cpp PROPERTIES UNITY_GROUP preparation)
set_source_files_properties(src/linear_network.cpp src/linear_response.cpp src/block_cg.cpp src/network_blocks.cpp src/prestressed_solver.cpp src/rigidity.cpp src/modes.cpp src/block_lanczos.cpp src/dynamical_matrix.cpp
  src/density_of_states.cpp
  PROPERTIES UNITY_GROUP linear_response)
# The force kernel's square roots inline only when they need not set errno (nothing reads it).
# No contraction into fused multiply-adds: the force kernel gives the same bits on every x86-64,
# whichever of its versions (lanes.hpp, GRANMOD_KERNEL_CLONES) the processor runs.
# -Wno-psabi: Lanes (32-byte vectors) passed by value between inline functions prompts a
# note about a GCC 4.6 ABI change that concerns no boundary of ours.
target_compile_options(granmod_dem PUBLIC -fno-math-errno -ffp-contract=off -Wno-psabi)
if(GRANMOD_SANITIZE OR GRANMOD_FUZZ)
  target_compile_definitions(granmod_dem PUBLIC GRANMOD_NO_KERNEL_CLONES)
endif()

# The exact rung on PETSc with MPI (issue 44; petsc/): optional, built where Debian's PETSc
# (petsc-dev: Open MPI, MUMPS, hypre) is found by pkg-config, for the MPI tool granmod-mpi
# (tools/granmod_mpi). The library above and the granmod tool stay free of MPI. Not installed
# as a library: it reaches into the network's private headers (src/).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(PETSC QUIET IMPORTED_TARGET GLOBAL petsc)
endif()
find_package(MPI QUIET COMPONENTS CXX)
if(PETSC_FOUND AND MPI_CXX_FOUND AND NOT GRANMOD_SANITIZE)
  add_library(granmod_dem_petsc STATIC petsc/petsc_linear_response.cpp)
  target_include_directories(granmod_dem_petsc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/petsc PRIVATE src)
  target_link_libraries(granmod_dem_petsc PUBLIC granmod_dem MPI::MPI_CXX PRIVATE PkgConfig::PETSC Eigen3::Eigen)
  granmod_warnings(granmod_dem_petsc)
  set(GRANMOD_HAVE_PETSC ON CACHE INTERNAL "PETSc and MPI found: granmod-mpi is built")
else()
  set(GRANMOD_HAVE_PETSC OFF CACHE INTERNAL "PETSc and MPI found: granmod-mpi is built")
  message(STATUS "PETSc (pkg-config petsc) or MPI not found: no granmod-mpi (Debian: petsc-dev)")
endif()
