granmod_library(granmod_io io
  src/atomic_file.cpp)
