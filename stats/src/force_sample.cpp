#include "granmod/stats/force_sample.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "granmod/base/errors.hpp"
#include "granmod/theory/compensated_sum.hpp"

namespace granmod::stats {

ForceSample::ForceSample(std::span<const double> forces) {
  if (forces.empty()) throw InvalidArgument("force sample is empty; need at least one force > 0");
  sorted_.reserve(forces.size());
  CompensatedSum raw_sum;
  for (std::size_t i = 0; i < forces.size(); ++i) {
    const double force = forces[i];
    if (!std::isfinite(force) || force < 0.0) {
      throw InvalidArgument("force " + format_number(force) + " at index " + std::to_string(i) +
                            " must be finite and >= 0");
    }
    if (force == 0.0) {
      ++zero_count_;
      continue;
    }
    sorted_.push_back(force);
    raw_sum.add(force);
  }
  if (sorted_.empty()) {
    throw InvalidArgument("every force in the sample is zero; need at least one force > 0");
  }
  mean_force_ = raw_sum.value() / static_cast<double>(sorted_.size());
  std::sort(sorted_.begin(), sorted_.end());
  log_sorted_.resize(sorted_.size());
  CompensatedSum sum, sum_log, sum_log_squared;
  for (std::size_t i = 0; i < sorted_.size(); ++i) {
    sorted_[i] /= mean_force_;
    log_sorted_[i] = std::log(sorted_[i]);
    sum.add(sorted_[i]);
    sum_log.add(log_sorted_[i]);
    sum_log_squared.add(log_sorted_[i] * log_sorted_[i]);
  }
  sum_ = sum.value();
  sum_log_ = sum_log.value();
  sum_log_squared_ = sum_log_squared.value();
}

}  // namespace granmod::stats
