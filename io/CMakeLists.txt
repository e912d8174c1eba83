granmod_library(granmod_io io
  src/atomic_file.cpp
  src/read_file.cpp
  src/writable.cpp
  src/file_set.cpp
  src/file_claim.cpp)
target_link_libraries(granmod_io PUBLIC granmod::base)
