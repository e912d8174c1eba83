granmod_library(granmod_io io
  src/atomic_file.cpp
  src/read_file.cpp
  src/file_set.cpp)
