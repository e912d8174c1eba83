# What the command line shares with the Python module (python/): the argument helpers, the
# JSON documents of probe and fit-forces, and pack's preparation-to-file.
add_library(granmod_cli_common STATIC cli_support.cpp atomic_file.cpp probe_reports.cpp fit_reports.cpp pack_run.cpp preparation_cli.cpp refit_file.cpp)
target_link_libraries(granmod_cli_common PUBLIC granmod::dem granmod::interop granmod::io nlohmann_json::nlohmann_json)
target_include_directories(granmod_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(granmod_cli_common PRIVATE GRANMOD_VERSION="${PROJECT_VERSION}")
granmod_warnings(granmod_cli_common)
granmod_front_end(granmod_cli_common)

add_executable(granmod main.cpp column_file.cpp predict_command.cpp fit_forces_command.cpp
  pack_command.cpp export_lammps_command.cpp probe_command.cpp sweep_command.cpp sweep_point.cpp sweep_tables.cpp import_command.cpp
  export_vtk_command.cpp import_probe_command.cpp fit_theory_command.cpp)
target_link_libraries(granmod PRIVATE granmod::theory granmod::stats granmod::dem granmod::interop granmod_cli_common CLI11::CLI11
  nlohmann_json::nlohmann_json)
target_compile_definitions(granmod PRIVATE GRANMOD_VERSION="${PROJECT_VERSION}")
granmod_warnings(granmod)
granmod_front_end(granmod)
# The tool sits at the top of the build tree so scripts find it at build/<dir>/granmod.
set_target_properties(granmod PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS granmod RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
