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

class StateWriter;
class StateReader;

/// Particle order by cell-list bin (bins at least `cutoff` wide), so that neighbours sit close
/// in memory and each thread works on its own slab. Empty when the cell holds fewer than three
/// bins along some direction (small systems keep their order).
std::vector<std::uint32_t> spatial_order(const Cell& cell, std::span<const Vec3> positions, double cutoff);

class PairList {
 public:
  static constexpr std::int64_t no_previous = -1;

  /// Wraps `positions` into the cell, then lists the pairs. Returns, for each new pair, the index
  /// of the same pair (same two particles) in the previous list, or no_previous, so the
  /// caller can carry contact history across rebuilds. Throws granmod::InvalidArgument when the
  /// cell is too small for the cutoff (2 (2 R_max + skin) > smallest face distance).
  std::vector<std::int64_t> build(const Cell& cell, std::span<Vec3> positions, std::span<const double> radii,
                                  double skin);

  /// After the cell is deformed: recompute the Cartesian image shifts.
  void update_shifts(const Cell& cell);

  /// After the cell and every particle were mapped x -> map x (map = I + displacement
  /// gradient): the build's reference positions follow the map, so the displacement test below
  /// sees only how far particles moved against the affine field, and what it allows shrinks
  /// with the strain since the build. Returns false once that strain alone takes half the
  /// skin: the list is then to be rebuilt (update_shifts is still the caller's).
  bool strain_affinely(const Mat3& map);

  /// True once some particle has moved further than allowed (skin/2 without strain) since the build.
  bool stale(std::span<const Vec3> positions) const;
  /// Whether particle i, now at `position`, has moved further than allowed since the build.
  bool moved_beyond_allowance(std::size_t i, const Vec3& position) const {
    return norm_squared(position - reference_[i]) > allowed_displacement_squared_;
  }

  std::size_t size() const { return first.size(); }

  /// The whole list, its build's reference positions and allowance included, for a checkpoint
  /// (state_stream.hpp): restored, it rebuilds when the list it was saved from would have.
  void save_state(StateWriter& state) const;
  void restore_state(StateReader& state);

  std::vector<std::uint32_t> first;
  std::vector<std::uint32_t> second;
  std::vector<std::array<std::int8_t, 3>> image;  // periodic image of `second`
  std::vector<Vec3> shift;                        // lattice * image, m
  /// Pairs are sorted by `first`: particle i is `first` of pairs [first_offset[i],
  /// first_offset[i+1]). As `second` it owns the slots [second_offset[i], second_offset[i+1])
  /// of a second array into which pair q writes at second_slot[q]. Each particle then sums two
  /// contiguous ranges in a fixed order: deterministic, the same for every thread count, and
  /// without scattered reads.
  std::vector<std::uint32_t> first_offset;
  std::vector<std::uint32_t> second_offset;
  std::vector<std::uint32_t> second_slot;
  std::size_t builds = 0;

 private:
  std::vector<Vec3> reference_;
  double skin_ = 0.0;
  double reach_ = 0.0;  // 2 R_max + skin: the farthest a listed pair can be apart at the build
  Mat3 map_since_build_ = Mat3::identity();
  double allowed_displacement_squared_ = 0.0;
};

}  // namespace granmod::dem
