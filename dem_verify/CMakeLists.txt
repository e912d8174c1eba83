find_package(OpenMP REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
granmod_library(granmod_dem dem
  src/cell.cpp
  src/pair_list.cpp
  src/measure.cpp
  src/prepare.cpp
  src/packing_file.cpp
  src/probe.cpp
  src/linear_response.cpp
  src/ladder.cpp)
# The engine is a header template (the contact laws are compile-time policies), so OpenMP and
# the theory headers are part of its public interface.
target_link_libraries(granmod_dem PUBLIC granmod::theory granmod::stats OpenMP::OpenMP_CXX
  PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen)
# The force kernel's square roots inline only when they need not set errno (nothing reads it).
target_compile_options(granmod_dem PUBLIC -fno-math-errno)
