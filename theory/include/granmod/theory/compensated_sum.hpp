#pragma once
// Neumaier's compensated sum: the rounding error stays O(eps), independent of the number of
// terms, so means over 1e7 contact forces keep full double precision.
#include <cmath>

namespace granmod {

class CompensatedSum {
 public:
  void add(double value) {
    const double total = sum_ + value;
    if (std::abs(sum_) >= std::abs(value)) {
      compensation_ += (sum_ - total) + value;
    } else {
      compensation_ += (value - total) + sum_;
    }
    sum_ = total;
  }
  double value() const { return sum_ + compensation_; }

 private:
  double sum_ = 0.0;
  double compensation_ = 0.0;
};

}  // namespace granmod
