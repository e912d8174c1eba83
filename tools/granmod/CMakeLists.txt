# The probe's JSON documents, shared with the Python module (python/).
add_library(granmod_reports STATIC probe_reports.cpp fit_reports.cpp)
target_link_libraries(granmod_reports PUBLIC granmod::dem nlohmann_json::nlohmann_json)
target_include_directories(granmod_reports PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
granmod_warnings(granmod_reports)

add_executable(granmod main.cpp cli_support.cpp column_file.cpp predict_command.cpp fit_forces_command.cpp
  pack_command.cpp export_lammps_command.cpp probe_command.cpp sweep_command.cpp atomic_file.cpp)
target_link_libraries(granmod PRIVATE granmod::theory granmod::stats granmod::dem granmod_reports CLI11::CLI11
  nlohmann_json::nlohmann_json)
target_compile_definitions(granmod PRIVATE GRANMOD_VERSION="${PROJECT_VERSION}")
granmod_warnings(granmod)
# The tool sits at the top of the build tree so scripts find it at build/<dir>/granmod.
set_target_properties(granmod PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS granmod RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
