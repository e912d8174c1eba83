cmake_minimum_required(VERSION 3.25)
project(granmod VERSION 0.1.0 DESCRIPTION "Elasticity of granular sphere packings" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GRANMOD_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(GRANMOD_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRANMOD_BUILD_TESTS "Build the Catch2 test suite" ON)
option(GRANMOD_BUILD_BENCHMARKS "Build the benchmark programs under bench/" ON)
option(GRANMOD_BUILD_PYTHON "Build the Python module when pybind11 and Python 3 are found (not with GRANMOD_SANITIZE)" ON)
option(GRANMOD_FUZZ "Instrument everything for libFuzzer and build the readers' harness (clang; bench/fuzz.sh)" OFF)
option(GRANMOD_NATIVE "Optimise for this machine's processor (-march=native); binaries then run only on such processors" OFF)
# Unity build by default: a target's sources compiled as one file (granmod_dem as three), so
# the headers (Eigen, nlohmann/json, pybind11, CLI11, Catch2, the DEM's) are parsed and their
# templates instantiated once a target instead of once a file, which halves the clean build
# (bench/README.md, "The DEM's rooms"). -DCMAKE_UNITY_BUILD=OFF compiles file by file (quicker
# to rebuild after editing one file).
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
endif()
if(NOT DEFINED CMAKE_UNITY_BUILD_BATCH_SIZE)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 0)
endif()

include(GNUInstallDirs)
# The static libraries also go into the Python module, a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(cmake/GranmodWarnings.cmake)
include(cmake/GranmodLibrary.cmake)
include(cmake/GranmodFrontEnd.cmake)

if(GRANMOD_NATIVE)
  add_compile_options(-march=native)
endif()

if(GRANMOD_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(GRANMOD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies come from Debian packages only (see README "Dependencies").
find_package(GSL 2.6 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 CONFIG REQUIRED)

add_subdirectory(base)
add_subdirectory(io)
add_subdirectory(theory)
add_subdirectory(stats)
add_subdirectory(dem_verify)
add_subdirectory(interop)
add_subdirectory(workflows)
add_subdirectory(tools/granmod)
if(GRANMOD_HAVE_PETSC)
  add_subdirectory(tools/granmod_mpi)
endif()
if(GRANMOD_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(GRANMOD_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
  include(CTest)
  include(Catch)
endif()

# After include(CTest), so that its pytest suite registers; before tests/, whose notebook test
# imports it.
if(GRANMOD_BUILD_PYTHON AND NOT GRANMOD_SANITIZE)
  # Debian's interpreter, which sees Debian's numpy (the first python3 on PATH may not).
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "pybind11 not found: the Python module is not built (Debian: pybind11-dev python3-dev)")
  endif()
endif()

if(GRANMOD_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# Installed CMake package: find_package(granmod) gives granmod::theory and granmod::stats.
include(CMakePackageConfigHelpers)
install(EXPORT granmodTargets NAMESPACE granmod:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granmod)
configure_package_config_file(cmake/granmodConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/granmodConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granmod)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/granmodConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/granmodConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/granmodConfigVersion.cmake
  cmake/GranmodSuiteSparse.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granmod)
# pkg-config: granmod.pc, its prefix relative to its own folder (relocatable).
file(RELATIVE_PATH GRANMOD_PC_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
configure_file(cmake/granmod.pc.in ${CMAKE_CURRENT_BINARY_DIR}/granmod.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/granmod.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
# The license notice and how to cite, beside the documentation of an installed copy.
install(FILES LICENSE CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR})
