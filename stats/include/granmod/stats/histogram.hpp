#pragma once
// Histograms normalised to a probability density, for plotting measured force distributions
// beside fitted laws.
#include <cstddef>
#include <span>
#include <vector>

namespace granmod::stats {

enum class Binning {
  linear,       // equal widths on [0, max]
  logarithmic,  // equal ratios on [min, max], min > 0; centre is the geometric mean of the edges
};

struct HistogramBin {
  double left;
  double right;
  double center;
  std::size_t count;
  double density;  // count / (n width): integrates to 1 over the bins
};

/// `sorted` ascending, finite, >= 0 (a ForceSample's normalised forces). The last bin is closed.
/// Throws granmod::InvalidArgument for no values, bins == 0, or a logarithmic range that is a
/// point.
std::vector<HistogramBin> histogram(std::span<const double> sorted, std::size_t bins, Binning binning);

}  // namespace granmod::stats
