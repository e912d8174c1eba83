#include "granmod/dem/measure.hpp"

namespace granmod::dem {

double deviatoric_ratio(const Mat3& stress) {
  const double p = stress.trace() / 3;
  double ss = 0.0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      const double s = stress.m[a][b] - (a == b ? p : 0.0);
      ss += s * s;
    }
  }
  return p != 0.0 ? std::sqrt(1.5 * ss) / std::abs(p) : INFINITY;
}

}  // namespace granmod::dem
