#include "granmod/dem/sizes.hpp"

#include <algorithm>
#include <boost/math/special_functions/erf.hpp>
#include <cmath>
#include <functional>
#include <numeric>
#include <random>

#include "granmod/base/errors.hpp"
#include "granmod/base/portable_random.hpp"
#include "granmod/dem/scene.hpp"

namespace granmod::dem {
namespace {

struct Lognormal {
  double mu;     // mean of ln d
  double sigma;  // standard deviation of ln d
};
// The lognormal law whose number mean is `mean` and standard deviation `width` mean.
Lognormal lognormal_of(const SizeDistribution& sizes) {
  const double sigma_squared = std::log1p(sizes.width * sizes.width);
  return {std::log(sizes.mean_diameter) - sigma_squared / 2, std::sqrt(sigma_squared)};
}

double standard_normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// The diameter at cumulative probability u in [0, 1) of the uniform law, or of the lognormal
// law over its kept part (the inverse transform: exactly truncated).
double diameter_at(const SizeDistribution& s, double u) {
  if (s.kind == SizeKind::uniform) return s.mean_diameter * (1 + s.width * (2 * u - 1));
  const Lognormal law = lognormal_of(s);
  const double low = standard_normal_cdf(-s.truncation), high = standard_normal_cdf(s.truncation);
  const double z = -std::sqrt(2.0) * boost::math::erfc_inv(2 * (low + (high - low) * u));
  return std::exp(law.mu + law.sigma * std::clamp(z, -s.truncation, s.truncation));
}

std::optional<SizeFieldError> outside(const char* field, double value, bool in_range, const std::string& range) {
  if (in_range) return std::nullopt;
  return SizeFieldError{field, "must be in " + range, format_number(value)};
}

std::string closed(double low, double high) {
  std::string range = "[";
  range.append(format_number(low)).append(", ").append(format_number(high)).append("]");
  return range;
}

std::optional<SizeFieldError> field_error(const SizeDistribution& s, std::size_t particles) {
  const double low = 2 * smallest_radius, high = 2 * largest_radius;
  if (s.kind == SizeKind::listed) {
    if (s.listed_radii.size() != particles) {
      return SizeFieldError{"radii", "must hold one radius per sphere (" + std::to_string(particles) + ")",
                            std::to_string(s.listed_radii.size()) + " radii"};
    }
    for (const double r : s.listed_radii) {
      if (auto e = outside("radii", r, r >= smallest_radius && r <= largest_radius,
                           closed(smallest_radius, largest_radius) + " m"))
        return e;
    }
    return std::nullopt;
  }
  if (auto e = outside("diameter", s.mean_diameter, s.mean_diameter >= low && s.mean_diameter <= high,
                       closed(low, high) + " m"))
    return e;
  switch (s.kind) {
    case SizeKind::two:
      if (auto e = outside("size_ratio", s.size_ratio, s.size_ratio >= 1 && s.size_ratio <= largest_size_ratio,
                           closed(1, largest_size_ratio)))
        return e;
      return outside("large_fraction", s.large_fraction, s.large_fraction >= 0 && s.large_fraction <= 1, closed(0, 1));
    case SizeKind::uniform:
      return outside("size_width", s.width, s.width >= 0 && s.width < 1, "[0, 1)");
    case SizeKind::lognormal:
      if (auto e = outside("size_width", s.width, s.width > 0 && s.width <= 1, "(0, 1]")) return e;
      return outside("size_truncation", s.truncation, s.truncation >= 0.5 && s.truncation <= 5, closed(0.5, 5));
    case SizeKind::identical:
    case SizeKind::listed:
      break;
  }
  return std::nullopt;
}

// The field that sets the spread, named when the spread passes largest_size_ratio.
const char* spread_field(SizeKind kind) {
  return kind == SizeKind::listed ? "radii" : kind == SizeKind::two ? "size_ratio" : "size_width";
}

}  // namespace

const char* to_string(SizeKind kind) {
  switch (kind) {
    case SizeKind::identical:
      return "identical";
    case SizeKind::two:
      return "two";
    case SizeKind::uniform:
      return "uniform";
    case SizeKind::lognormal:
      return "lognormal";
    case SizeKind::listed:
      break;
  }
  return "listed";
}

std::optional<SizeKind> size_kind_named(std::string_view name) {
  for (const SizeKind kind :
       {SizeKind::identical, SizeKind::two, SizeKind::uniform, SizeKind::lognormal, SizeKind::listed}) {
    if (name == to_string(kind)) return kind;
  }
  return std::nullopt;
}

double small_diameter(const SizeDistribution& s) {
  return s.mean_diameter / (1 - s.large_fraction + s.large_fraction * s.size_ratio);
}

double smallest_diameter(const SizeDistribution& s) {
  switch (s.kind) {
    case SizeKind::identical:
      return s.mean_diameter;
    case SizeKind::two:
      return small_diameter(s);
    case SizeKind::uniform:
      return s.mean_diameter * (1 - s.width);
    case SizeKind::lognormal: {
      const Lognormal law = lognormal_of(s);
      return std::exp(law.mu - s.truncation * law.sigma);
    }
    case SizeKind::listed:
      break;
  }
  return s.listed_radii.empty() ? 0.0 : 2 * *std::min_element(s.listed_radii.begin(), s.listed_radii.end());
}

double largest_diameter(const SizeDistribution& s) {
  switch (s.kind) {
    case SizeKind::identical:
      return s.mean_diameter;
    case SizeKind::two:
      return s.size_ratio * small_diameter(s);
    case SizeKind::uniform:
      return s.mean_diameter * (1 + s.width);
    case SizeKind::lognormal: {
      const Lognormal law = lognormal_of(s);
      return std::exp(law.mu + s.truncation * law.sigma);
    }
    case SizeKind::listed:
      break;
  }
  return s.listed_radii.empty() ? 0.0 : 2 * *std::max_element(s.listed_radii.begin(), s.listed_radii.end());
}

double mean_diameter(const SizeDistribution& s) {
  if (s.kind != SizeKind::listed) return s.mean_diameter;
  if (s.listed_radii.empty()) return 0.0;
  const auto [low, high] = std::minmax_element(s.listed_radii.begin(), s.listed_radii.end());
  if (*low == *high) return 2 * *low;  // identical spheres: exactly their diameter
  // Summed largest first, as the gas places them: the same bits for the same radii in any order.
  std::vector<double> sorted = s.listed_radii;
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  return 2 * std::accumulate(sorted.begin(), sorted.end(), 0.0) / static_cast<double>(sorted.size());
}

double mean_cubed_diameter(const SizeDistribution& s) {
  const double d = s.mean_diameter;
  switch (s.kind) {
    case SizeKind::identical:
      return d * d * d;
    case SizeKind::two: {
      const double small = small_diameter(s);
      return (1 - s.large_fraction + s.large_fraction * std::pow(s.size_ratio, 3)) * small * small * small;
    }
    case SizeKind::uniform:
      return (1 + s.width * s.width) * d * d * d;  // <(1 + w u)^3> over u uniform in [-1, 1]
    case SizeKind::lognormal: {
      const Lognormal law = lognormal_of(s);
      return std::exp(3 * law.mu + 4.5 * law.sigma * law.sigma);  // untruncated
    }
    case SizeKind::listed:
      break;
  }
  double sum = 0.0;
  for (const double r : s.listed_radii) sum += 8 * r * r * r;
  return s.listed_radii.empty() ? 0.0 : sum / static_cast<double>(s.listed_radii.size());
}

std::optional<SizeFieldError> size_field_error(const SizeDistribution& s, std::size_t particles) {
  if (auto e = field_error(s, particles)) return e;
  const double smallest = smallest_diameter(s), largest = largest_diameter(s);
  if (!(smallest >= 2 * smallest_radius && largest <= 2 * largest_radius)) {
    return SizeFieldError{"diameter",
                          "must give diameters in " + closed(2 * smallest_radius, 2 * largest_radius) + " m",
                          format_number(smallest) + " to " + format_number(largest) + " m"};
  }
  if (!(largest <= largest_size_ratio * smallest)) {
    return SizeFieldError{
        spread_field(s.kind),
        "must keep the largest diameter within " + format_number(largest_size_ratio) + " x the smallest",
        "a ratio of " + format_number(largest / smallest)};
  }
  return std::nullopt;
}

std::vector<double> draw_radii(const SizeDistribution& s, std::size_t particles, std::uint64_t seed) {
  if (const auto error = size_field_error(s, particles)) {
    throw InvalidArgument(error->field + ": " + error->requirement + ", got " + error->value);
  }
  std::vector<double> radii(particles, s.mean_diameter / 2);
  // A stream of its own: the gas's positions (random_gas.cpp) draw from the seed itself.
  std::seed_seq stream{seed, std::uint64_t{0x517e5}};
  std::mt19937_64 engine(stream);
  switch (s.kind) {
    case SizeKind::identical:
      break;
    case SizeKind::two: {
      const auto large = static_cast<std::size_t>(std::llround(s.large_fraction * static_cast<double>(particles)));
      const double small = small_diameter(s);
      for (std::size_t i = 0; i < particles; ++i) radii[i] = (i < large ? s.size_ratio * small : small) / 2;
      break;
    }
    case SizeKind::uniform:
    case SizeKind::lognormal:
      for (double& r : radii) r = diameter_at(s, random::unit_interval(engine())) / 2;  // one draw each
      break;
    case SizeKind::listed:
      radii = s.listed_radii;
      break;
  }
  std::sort(radii.begin(), radii.end(), std::greater<>());
  return radii;
}

std::vector<theory::SizeClass> size_classes(const SizeDistribution& s, std::size_t quantiles) {
  if (const auto error = size_field_error(s, s.kind == SizeKind::listed ? s.listed_radii.size() : 1)) {
    throw InvalidArgument(error->field + ": " + error->requirement + ", got " + error->value);
  }
  if (quantiles == 0) throw InvalidArgument("size classes: at least one quantile");
  const auto count = static_cast<double>(quantiles);
  std::vector<theory::SizeClass> classes;
  switch (s.kind) {
    case SizeKind::identical:
      return {{s.mean_diameter, 1.0}};
    case SizeKind::two:
      return {{small_diameter(s), 1 - s.large_fraction}, {s.size_ratio * small_diameter(s), s.large_fraction}};
    case SizeKind::uniform:
      for (std::size_t k = 0; k < quantiles; ++k) {
        classes.push_back({diameter_at(s, (static_cast<double>(k) + 0.5) / count), 1.0});
      }
      return classes;
    case SizeKind::lognormal: {
      // Midpoints in z = (ln d - mu) / sigma over the kept [-T, T], weighted by the normal
      // density: smooth in z, where equal-probability bins of d are not near the cut.
      const Lognormal law = lognormal_of(s);
      for (std::size_t k = 0; k < quantiles; ++k) {
        const double z = s.truncation * (2 * (static_cast<double>(k) + 0.5) / count - 1);
        classes.push_back({std::exp(law.mu + law.sigma * z), std::exp(-z * z / 2)});
      }
      return classes;
    }
    case SizeKind::listed:
      break;
  }
  // Sorted, in `quantiles` runs of (nearly) equal count, each at its mean diameter.
  std::vector<double> sorted = s.listed_radii;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t runs = std::min(quantiles, sorted.size());
  for (std::size_t k = 0; k < runs; ++k) {
    const std::size_t begin = k * sorted.size() / runs, end = (k + 1) * sorted.size() / runs;
    const double sum = std::accumulate(sorted.begin() + begin, sorted.begin() + end, 0.0);
    classes.push_back({2 * sum / static_cast<double>(end - begin), static_cast<double>(end - begin)});
  }
  return classes;
}

}  // namespace granmod::dem
