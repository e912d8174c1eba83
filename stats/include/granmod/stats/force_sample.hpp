#pragma once
// A validated sample of normal contact forces, normalised by its own mean (f = P / Pbar), with
// the sufficient statistics every fit needs computed once.
#include <cstddef>
#include <span>
#include <vector>

namespace granmod::stats {

class ForceSample {
 public:
  /// `forces` in any unit (N, or already normalised). Every value must be finite and >= 0.
  /// Exact zeros (touching, force-free contacts) are counted and left out: the families below
  /// have densities on f > 0 and log f enters their likelihoods. At least one force must be > 0.
  /// Throws granmod::InvalidArgument naming the first bad value and its index.
  explicit ForceSample(std::span<const double> forces);

  std::size_t size() const { return sorted_.size(); }  // positive forces used
  std::size_t zero_count() const { return zero_count_; }
  double mean_force() const { return mean_force_; }  // Pbar of the positive forces, input unit
  /// f = P / Pbar, ascending.
  std::span<const double> sorted() const { return sorted_; }
  std::span<const double> log_sorted() const { return log_sorted_; }  // ln f, same order
  double sum() const { return sum_; }                                 // sum of f (= n up to rounding)
  double sum_log() const { return sum_log_; }                         // sum of ln f
  double sum_log_squared() const { return sum_log_squared_; }
  double min() const { return sorted_.front(); }
  double max() const { return sorted_.back(); }
  /// True when all positive forces are equal: no distribution can be fitted.
  bool degenerate() const { return sorted_.front() == sorted_.back(); }

 private:
  std::vector<double> sorted_;
  std::vector<double> log_sorted_;
  std::size_t zero_count_ = 0;
  double mean_force_ = 0.0;
  double sum_ = 0.0;
  double sum_log_ = 0.0;
  double sum_log_squared_ = 0.0;
};

}  // namespace granmod::stats
