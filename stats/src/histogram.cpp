#include "granmod/stats/histogram.hpp"

#include <algorithm>
#include <cmath>

#include "granmod/base/errors.hpp"

namespace granmod::stats {

std::vector<HistogramBin> histogram(std::span<const double> sorted, std::size_t bins, Binning binning) {
  if (sorted.empty()) throw InvalidArgument("histogram: no values");
  if (bins == 0) throw InvalidArgument("histogram: number of bins must be >= 1");
  const bool logarithmic = binning == Binning::logarithmic;
  const double low = logarithmic ? sorted.front() : 0.0;
  const double high = sorted.back();
  if (logarithmic && !(low > 0.0 && high > low)) {
    throw InvalidArgument("histogram: logarithmic bins need 0 < min < max");
  }
  if (!(high > low)) throw InvalidArgument("histogram: every value is zero");
  const double span = logarithmic ? std::log(high / low) : high - low;
  std::vector<HistogramBin> result(bins);
  for (std::size_t i = 0; i < bins; ++i) {
    const double t0 = static_cast<double>(i) / static_cast<double>(bins);
    const double t1 = static_cast<double>(i + 1) / static_cast<double>(bins);
    auto& bin = result[i];
    bin.left = logarithmic ? low * std::exp(span * t0) : low + span * t0;
    bin.right = i + 1 == bins ? high : (logarithmic ? low * std::exp(span * t1) : low + span * t1);
    bin.center = logarithmic ? std::sqrt(bin.left * bin.right) : (bin.left + bin.right) / 2;
  }
  // Counts by position in the sorted data: [left, right) except the closed last bin.
  for (std::size_t i = 0; i < bins; ++i) {
    auto& bin = result[i];
    const auto begin = std::lower_bound(sorted.begin(), sorted.end(), bin.left);
    const auto end = i + 1 == bins ? sorted.end() : std::lower_bound(sorted.begin(), sorted.end(), bin.right);
    bin.count = static_cast<std::size_t>(end - begin);
    bin.density = static_cast<double>(bin.count) / (static_cast<double>(sorted.size()) * (bin.right - bin.left));
  }
  return result;
}

}  // namespace granmod::stats
