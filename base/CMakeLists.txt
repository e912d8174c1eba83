# The base room every floor may use: granmod's error type and its checks, and the limits the
# command line and the Python module share. No dependency of its own.
granmod_library(granmod_base base
  src/errors.cpp)
