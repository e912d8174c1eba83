# granmod_front_end(target): a layer on top of the libraries (the command line, the Python
# bindings, the tests and benchmarks' drivers) is compiled at -O1 in the optimised builds. Its
# time at run time is spent in the libraries, which stay at the build type's level, while its
# own files are heavy in templates (CLI11, nlohmann/json, pybind11, Catch2) that -O1 compiles a
# quarter to a third faster. Results do not change: nothing is built with fast-math, and
# granmod::dem's -ffp-contract=off reaches every target that uses it.
function(granmod_front_end target)
  target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1>)
endfunction()
