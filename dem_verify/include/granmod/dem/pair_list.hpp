#pragma once
// Neighbour search: a cell list (bins in fractional coordinates, so sheared cells work) builds a
// Verlet list of pairs closer than R_i + R_j + skin; it is rebuilt when some particle has moved
// more than skin/2 since the last build. Each pair stores its periodic image, so the force loop
// needs no minimum-image arithmetic: r_ij = x_j - x_i + shift.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "granmod/dem/cell.hpp"

namespace granmod::dem {

class PairList {
 public:
  static constexpr std::int64_t no_previous = -1;

  /// Wraps `positions` into the cell, then lists the pairs. Returns, for each new pair, the index
  /// of the same pair (same two particles) in the previous list, or no_previous, so the
  /// caller can carry contact history across rebuilds. Throws granmod::InvalidArgument when the
  /// cell is too small for the cutoff (2 (2 R_max + skin) > smallest face distance).
  std::vector<std::int64_t> build(const Cell& cell, std::span<Vec3> positions,
                                  std::span<const double> radii, double skin);

  /// After the cell is deformed: recompute the Cartesian image shifts.
  void update_shifts(const Cell& cell);

  /// True once some particle has moved more than skin/2 since the build.
  bool stale(std::span<const Vec3> positions) const;

  std::size_t size() const { return first.size(); }

  std::vector<std::uint32_t> first;
  std::vector<std::uint32_t> second;
  std::vector<std::array<std::int8_t, 3>> image;  // periodic image of `second`
  std::vector<Vec3> shift;                         // lattice * image, m
  /// Pairs of each particle, in increasing pair order: entries 2 p (+1 if it is `second`) for
  /// particles [offset[i], offset[i+1]). A fixed order makes force sums deterministic and the
  /// same for every thread count.
  std::vector<std::uint32_t> incident_offset;
  std::vector<std::uint64_t> incident;
  std::size_t builds = 0;

 private:
  std::vector<Vec3> reference_;
  double skin_ = 0.0;
};

}  // namespace granmod::dem
