# The SuiteSparse libraries granmod::dem links (CHOLMOD, SuiteSparseQR and SuiteSparse_config,
# Debian libsuitesparse-dev) as the imported target GranmodDeps::SuiteSparse, found by name on
# the machine that configures: this build, and (installed beside granmodConfig.cmake) a project
# that links the installed granmod::dem, so the exported targets name no library path.
if(NOT TARGET GranmodDeps::SuiteSparse)
  find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
  find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
  find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)  # its allocator table
  find_library(SPQR_LIBRARY spqr REQUIRED)  # SuiteSparseQR: the rigidity matrix's rank
  find_library(UMFPACK_LIBRARY umfpack REQUIRED)  # UMFPACK: LU of K with the tangential turning
  find_library(BLAS_LIBRARY blas REQUIRED)  # the BLAS they call (OpenBLAS), also the modes' block products
  find_library(LAPACK_LIBRARY lapack REQUIRED)  # LAPACK (theirs too): the block Lanczos's Ritz problems
  add_library(GranmodDeps::SuiteSparse INTERFACE IMPORTED)
  set_target_properties(GranmodDeps::SuiteSparse PROPERTIES
    INTERFACE_LINK_LIBRARIES "${UMFPACK_LIBRARY};${SPQR_LIBRARY};${CHOLMOD_LIBRARY};${SUITESPARSE_CONFIG_LIBRARY};${LAPACK_LIBRARY};${BLAS_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}")
endif()
