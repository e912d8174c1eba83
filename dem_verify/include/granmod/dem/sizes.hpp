#pragma once
// The sizes of a scene's spheres (issue 43, SPEC 9): identical, two sizes by number fraction,
// uniform or lognormal by mean and relative width (the lognormal truncated), or a list of
// radii. Drawn from the seed through the 64-bit Mersenne twister's raw output and conversions
// written here, so a seed gives the same radii with any standard library.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "granmod/theory/size_moments.hpp"

namespace granmod::dem {

enum class SizeKind : std::uint8_t { identical, two, uniform, lognormal, listed };
/// "identical", "two", "uniform", "lognormal" or "listed".
const char* to_string(SizeKind kind);
std::optional<SizeKind> size_kind_named(std::string_view name);

/// The size ratio (largest over smallest diameter) a scene may have: the cell list's bins are
/// as wide as the largest pair's reach, so past it a small sphere's neighbour search visits
/// ~ratio^3 times the spheres it touches. Tested to 3.
inline constexpr double largest_size_ratio = 10.0;

struct SizeDistribution {
  SizeKind kind = SizeKind::identical;
  /// The number mean of the diameters, m (lognormal: of the distribution before truncation;
  /// listed: computed from the list, not read).
  double mean_diameter = 2e-4;
  double size_ratio = 1.4;      // two: d_large / d_small, in [1, largest_size_ratio]
  double large_fraction = 0.5;  // two: number fraction of the large spheres, in [0, 1]
  /// uniform: half the range over the mean, in [0, 1) (d uniform in mean (1 -+ width));
  /// lognormal: the standard deviation over the mean of the untruncated distribution, in (0, 1].
  double width = 0.1;
  /// lognormal: ln d kept within this many of its standard deviations of its mean, in [0.5, 5].
  double truncation = 2.0;
  std::vector<double> listed_radii;  // listed: one radius per sphere, m
};

/// The diameters the distribution can give, m: its support (two: d_small and d_large).
double smallest_diameter(const SizeDistribution& sizes);
double largest_diameter(const SizeDistribution& sizes);
/// The number-mean diameter, m (listed: of the list; lognormal: of the untruncated law).
double mean_diameter(const SizeDistribution& sizes);
/// The number mean of d^3, m^3 (lognormal: of the untruncated law).
double mean_cubed_diameter(const SizeDistribution& sizes);
/// Two sizes: the small one, so that the number mean is mean_diameter.
double small_diameter(const SizeDistribution& sizes);

/// The first field out of its range, as {name, requirement, value}, or nothing: the preparation's
/// options report it under their own names (preparation_options.hpp). `particles`: a listed
/// distribution must hold that many radii.
struct SizeFieldError {
  std::string field;  // "diameter", "size_ratio", "large_fraction", "size_width", "size_truncation", "radii"
  std::string requirement;
  std::string value;
};
std::optional<SizeFieldError> size_field_error(const SizeDistribution& sizes, std::size_t particles);

/// `particles` radii (m) drawn with `seed`, largest first (the random gas places them in this
/// order). Identical and two sizes draw nothing; two sizes give round(large_fraction n) large
/// spheres. Throws granmod::InvalidArgument where size_field_error finds a field out of range.
std::vector<double> draw_radii(const SizeDistribution& sizes, std::size_t particles, std::uint64_t seed);

/// The distribution as the theory's size classes (theory/size_moments.hpp), number-weighted:
/// identical and two sizes exactly; uniform at the midpoints of `quantiles` equal-probability
/// bins, lognormal (truncated, as drawn) at `quantiles` midpoints in ln d weighted by the
/// normal density (either's moments to ~1e-6 at the default);
/// listed radii sorted into at most `quantiles` runs of equal count, each at its mean. Throws
/// granmod::InvalidArgument where size_field_error finds a field out of range.
std::vector<theory::SizeClass> size_classes(const SizeDistribution& sizes, std::size_t quantiles = 256);

}  // namespace granmod::dem
