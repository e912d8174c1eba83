# The command line: option parsing, tables for people, and the commands' glue over
# granmod::workflows (what the Python module calls too).
add_executable(granmod main.cpp cli_support.cpp predict_command.cpp fit_forces_command.cpp
  pack_command.cpp export_lammps_command.cpp probe_command.cpp sweep_command.cpp sweep_plan.cpp sweep_folder.cpp sweep_slurm.cpp sweep_point.cpp sweep_tables.cpp scene_flags.cpp scene_file.cpp import_command.cpp
  export_vtk_command.cpp export_xyz_command.cpp import_probe_command.cpp fit_theory_command.cpp modes_command.cpp)
# toml++ (Debian libtomlplusplus-dev), header-only here: the scene files (scene_file.cpp).
find_path(TOMLPLUSPLUS_INCLUDE_DIR toml++/toml.h REQUIRED)
target_include_directories(granmod PRIVATE ${TOMLPLUSPLUS_INCLUDE_DIR})
target_link_libraries(granmod PRIVATE granmod::theory granmod::stats granmod::dem granmod::interop granmod::workflows CLI11::CLI11
  nlohmann_json::nlohmann_json)
target_compile_definitions(granmod PRIVATE GRANMOD_VERSION="${PROJECT_VERSION}")
granmod_warnings(granmod)
granmod_front_end(granmod)
# The tool sits at the top of the build tree so scripts find it at build/<dir>/granmod.
set_target_properties(granmod PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS granmod RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Man pages made from --help by help2man (Debian help2man), and the bash completion, installed
# with the tool.
find_program(HELP2MAN help2man)
set(GRANMOD_MAN_DIR ${CMAKE_BINARY_DIR}/man CACHE INTERNAL "The build tree's man pages")
if(HELP2MAN)
  add_custom_command(OUTPUT ${GRANMOD_MAN_DIR}/granmod.1
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/share/make_man_pages.sh $<TARGET_FILE:granmod> ${PROJECT_VERSION}
            ${GRANMOD_MAN_DIR}
    DEPENDS granmod ${CMAKE_CURRENT_SOURCE_DIR}/share/make_man_pages.sh VERBATIM)
  add_custom_target(granmod_man ALL DEPENDS ${GRANMOD_MAN_DIR}/granmod.1)
  install(DIRECTORY ${GRANMOD_MAN_DIR}/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 FILES_MATCHING PATTERN "*.1")
else()
  message(STATUS "help2man not found: no man pages (Debian: help2man)")
endif()
install(FILES share/granmod-completion.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
  RENAME granmod)
