#include "granmod/dem/engine.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace granmod::dem {

int available_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

}  // namespace granmod::dem
