# The use cases both front ends call (the command line in tools/, the Python module in
# python/): make a packing and write it, the reports of probes and force fits, the refit file,
# the columns of a prediction. Above the DEM and interop, below the front ends; neither front
# end knows the other.
granmod_library(granmod_workflows workflows
  src/make_packing.cpp
  src/preparation_flags.cpp
  src/probe_reports.cpp
  src/force_fit_report.cpp
  src/refit_file.cpp
  src/prediction_columns.cpp
  src/relax_imported.cpp
  src/modes_report.cpp
  src/modes_analysis.cpp
  src/scene_request.cpp)
target_link_libraries(granmod_workflows PUBLIC granmod::dem granmod::interop granmod::io nlohmann_json::nlohmann_json)
target_compile_definitions(granmod_workflows PRIVATE GRANMOD_VERSION="${PROJECT_VERSION}")
granmod_front_end(granmod_workflows)  # JSON assembly: -O1 compiles its templates faster, nothing hot here
