add_executable(granmod main.cpp cli_support.cpp column_file.cpp predict_command.cpp fit_forces_command.cpp
  pack_command.cpp export_lammps_command.cpp probe_command.cpp sweep_command.cpp atomic_file.cpp)
target_link_libraries(granmod PRIVATE granmod::theory granmod::stats granmod::dem CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(granmod PRIVATE GRANMOD_VERSION="${PROJECT_VERSION}")
granmod_warnings(granmod)
# The tool sits at the top of the build tree so scripts find it at build/<dir>/granmod.
set_target_properties(granmod PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS granmod RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
