add_subdirectory(theory)
add_subdirectory(stats)
add_subdirectory(dem)
add_subdirectory(io)
add_subdirectory(interop)
add_subdirectory(cli)
add_subdirectory(sweep)
add_subdirectory(fuzz)
add_subdirectory(budgets)

# find_package(granmod) from an outside project. A sanitizer build would need the same flags
# in the consumer, so the check runs in the plain build only.
if(NOT GRANMOD_SANITIZE)
  add_test(NAME package/find_package_consumer
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
            -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
            -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer-check
            -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
endif()

# The sources' format (.clang-format), where clang-format is installed (the quick start
# installs it); once, in the plain build.
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT AND NOT GRANMOD_SANITIZE)
  add_test(NAME format/clang-format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format)
endif()
add_subdirectory(mpi)
