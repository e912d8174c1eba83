#include "granmod/dem/pair_list.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "granmod/base/errors.hpp"
#include "granmod/dem/state_stream.hpp"

namespace granmod::dem {
namespace {

struct Candidate {
  std::uint32_t first;
  std::uint32_t second;
  std::array<std::int8_t, 3> image;
};

// A pair appears at most once (the cutoff is below half the smallest face distance), so the
// particles alone identify it, whatever images re-wrapping gives it.
bool key_less(const Candidate& a, const Candidate& b) {
  if (a.first != b.first) return a.first < b.first;
  return a.second < b.second;
}

// Adds the pair (i, j) at image `img` to `pairs` if its centres are within R_i + R_j + skin
// (pairs with different radii get their own cutoff).
void consider(const Cell& cell, std::span<const Vec3> positions, std::span<const double> radii, double skin,
              std::uint32_t i, std::uint32_t j, std::array<std::int8_t, 3> img, std::vector<Candidate>& pairs) {
  const Vec3 shift_vector = cell.to_cartesian({double(img[0]), double(img[1]), double(img[2])});
  const Vec3 r = positions[j] - positions[i] + shift_vector;
  const double reach = radii[i] + radii[j] + skin;
  if (norm_squared(r) < reach * reach) pairs.push_back({i, j, img});
}

// The candidates from a grid of bins at least a cutoff wide: each particle against the 27 bins
// around its own.
std::vector<Candidate> binned_candidates(const Cell& cell, std::span<const Vec3> positions,
                                         std::span<const double> radii, const std::vector<Vec3>& fractional,
                                         const std::array<int, 3>& bins, double skin) {
  const std::size_t n = positions.size();
  std::vector<Candidate> pairs;
  const std::size_t bin_count = static_cast<std::size_t>(bins[0]) * bins[1] * bins[2];
  std::vector<std::uint32_t> head(bin_count + 1, 0), members(n);
  std::vector<std::size_t> bin_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::array<int, 3> b{};
    for (int k = 0; k < 3; ++k) b[k] = std::min(bins[k] - 1, static_cast<int>(fractional[i][k] * bins[k]));
    bin_of[i] = (static_cast<std::size_t>(b[0]) * bins[1] + b[1]) * bins[2] + b[2];
    ++head[bin_of[i] + 1];
  }
  std::partial_sum(head.begin(), head.end(), head.begin());
  std::vector<std::uint32_t> fill(head.begin(), head.end() - 1);
  for (std::size_t i = 0; i < n; ++i) members[fill[bin_of[i]]++] = static_cast<std::uint32_t>(i);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t own = bin_of[i];
    const int b0 = static_cast<int>(own / (static_cast<std::size_t>(bins[1]) * bins[2]));
    const int b1 = static_cast<int>((own / bins[2]) % bins[1]);
    const int b2 = static_cast<int>(own % bins[2]);
    for (int d0 = -1; d0 <= 1; ++d0) {
      for (int d1 = -1; d1 <= 1; ++d1) {
        for (int d2 = -1; d2 <= 1; ++d2) {
          const int c[3] = {b0 + d0, b1 + d1, b2 + d2};
          std::array<std::int8_t, 3> img{};
          int wrapped[3];
          for (int k = 0; k < 3; ++k) {
            img[k] = static_cast<std::int8_t>(c[k] < 0 ? -1 : (c[k] >= bins[k] ? 1 : 0));
            wrapped[k] = c[k] - img[k] * bins[k];
          }
          const std::size_t bin = (static_cast<std::size_t>(wrapped[0]) * bins[1] + wrapped[1]) * bins[2] + wrapped[2];
          for (std::uint32_t m = head[bin]; m < head[bin + 1]; ++m) {
            const std::uint32_t j = members[m];
            if (j > i) consider(cell, positions, radii, skin, static_cast<std::uint32_t>(i), j, img, pairs);
          }
        }
      }
    }
  }
  return pairs;
}

// Small cells: every pair, at its nearest image (the cutoff check makes it unique).
std::vector<Candidate> every_candidate(const Cell& cell, std::span<const Vec3> positions, std::span<const double> radii,
                                       const std::vector<Vec3>& fractional, double skin) {
  const std::size_t n = positions.size();
  std::vector<Candidate> pairs;
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j = i + 1; j < n; ++j) {
      const Vec3 ds = fractional[j] - fractional[i];
      consider(cell, positions, radii, skin, i, j,
               {static_cast<std::int8_t>(-std::nearbyint(ds.x)), static_cast<std::int8_t>(-std::nearbyint(ds.y)),
                static_cast<std::int8_t>(-std::nearbyint(ds.z))},
               pairs);
    }
  }
  return pairs;
}

}  // namespace

std::vector<std::uint32_t> spatial_order(const Cell& cell, std::span<const Vec3> positions, double cutoff) {
  const Vec3 faces = cell.face_distances();
  std::array<int, 3> bins{};
  // At most 2^20 a side, so that the key's product cannot overflow (a kilometre cell of
  // nanometre grains asks for 10^12); packings are far below it, so their order is unchanged.
  for (int k = 0; k < 3; ++k)
    bins[k] = std::max(1, static_cast<int>(std::min(std::floor(faces[k] / cutoff), 1048576.0)));
  if (bins[0] < 3 || bins[1] < 3 || bins[2] < 3) return {};
  std::vector<std::pair<std::size_t, std::uint32_t>> keyed(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    Vec3 s = cell.to_fractional(positions[i]);
    std::array<int, 3> b{};
    for (int k = 0; k < 3; ++k) {
      s[k] -= std::floor(s[k]);
      b[k] = std::min(bins[k] - 1, static_cast<int>(s[k] * bins[k]));
    }
    keyed[i] = {(static_cast<std::size_t>(b[0]) * bins[1] + b[1]) * bins[2] + b[2], static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> order(positions.size());
  for (std::size_t i = 0; i < keyed.size(); ++i) order[i] = keyed[i].second;
  return order;
}

std::vector<std::int64_t> PairList::build(const Cell& cell, std::span<Vec3> positions, std::span<const double> radii,
                                          double skin) {
  const std::size_t n = positions.size();
  skin_ = skin;
  const double max_radius = n ? *std::max_element(radii.begin(), radii.end()) : 0.0;
  const double cutoff = 2 * max_radius + skin;
  const Vec3 faces = cell.face_distances();
  const double smallest_face = std::min({faces.x, faces.y, faces.z});
  if (2 * cutoff > smallest_face) {
    throw InvalidArgument("periodic cell too small: its smallest face distance " + format_number(smallest_face) +
                          " m must exceed twice the cutoff 2 R_max + skin = " + format_number(cutoff) + " m");
  }
  std::vector<Vec3> fractional(n);
  for (std::size_t i = 0; i < n; ++i) {
    positions[i] = cell.wrap(positions[i]);
    fractional[i] = cell.to_fractional(positions[i]);
  }
  std::array<int, 3> bins{};
  // Bins wider than the cutoff find the same candidates (each is checked against it, then all
  // are sorted), so a dilute cell's bins are capped near 4 per particle: a kilometre cell of
  // nanometre grains would otherwise ask for 10^36 of them.
  const double widest = std::max(3.0, std::ceil(std::cbrt(4.0 * static_cast<double>(std::max<std::size_t>(n, 1)))));
  for (int k = 0; k < 3; ++k) bins[k] = std::max(1, static_cast<int>(std::min(std::floor(faces[k] / cutoff), widest)));
  const bool use_bins = bins[0] >= 3 && bins[1] >= 3 && bins[2] >= 3;

  std::vector<Candidate> pairs = use_bins ? binned_candidates(cell, positions, radii, fractional, bins, skin)
                                          : every_candidate(cell, positions, radii, fractional, skin);
  std::sort(pairs.begin(), pairs.end(), key_less);

  // Carry history: both lists are sorted by (first, second), so one merge pass finds
  // every surviving pair.
  std::vector<std::int64_t> previous(pairs.size(), no_previous);
  std::size_t old = 0;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const Candidate& c = pairs[p];
    while (old < first.size() && key_less({first[old], second[old], image[old]}, c)) ++old;
    if (old < first.size() && first[old] == c.first && second[old] == c.second) {
      previous[p] = static_cast<std::int64_t>(old);
    }
  }
  first.resize(pairs.size());
  second.resize(pairs.size());
  image.resize(pairs.size());
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    first[p] = pairs[p].first;
    second[p] = pairs[p].second;
    image[p] = pairs[p].image;
  }
  update_shifts(cell);

  first_offset.assign(n + 1, 0);
  second_offset.assign(n + 1, 0);
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    ++first_offset[first[p] + 1];
    ++second_offset[second[p] + 1];
  }
  std::partial_sum(first_offset.begin(), first_offset.end(), first_offset.begin());
  std::partial_sum(second_offset.begin(), second_offset.end(), second_offset.begin());
  second_slot.resize(pairs.size());
  std::vector<std::uint32_t> fill(second_offset.begin(), second_offset.end() - 1);
  for (std::size_t p = 0; p < pairs.size(); ++p) second_slot[p] = fill[second[p]]++;
  reference_.assign(positions.begin(), positions.end());
  reach_ = cutoff;
  map_since_build_ = Mat3::identity();
  allowed_displacement_squared_ = 0.25 * skin * skin;
  ++builds;
  return previous;
}

void PairList::update_shifts(const Cell& cell) {
  shift.resize(image.size());
  for (std::size_t p = 0; p < image.size(); ++p) {
    shift[p] = cell.to_cartesian({double(image[p][0]), double(image[p][1]), double(image[p][2])});
  }
}

// A pair left out at the build was further apart than R_i + R_j + skin. Since then its
// separation r has changed by (A - I) r plus the two particles' displacements against the
// affine field A (each at most delta): |r_now| >= (1 - e) |r| - 2 delta with e = |A - I|
// (bounded by the Frobenius norm). It stays out of contact while 2 delta <= skin - e reach:
// the allowance below, for every separation at once since (1 - e) |r| grows with |r|.
bool PairList::strain_affinely(const Mat3& map) {
  for (auto& x : reference_) x = map * x;
  map_since_build_ = map * map_since_build_;
  double strain_squared = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const double e = map_since_build_.m[a][b] - (a == b ? 1.0 : 0.0);
      strain_squared += e * e;
    }
  const double room = skin_ - std::sqrt(strain_squared) * reach_;
  if (!(room >= 0.5 * skin_)) return false;
  allowed_displacement_squared_ = 0.25 * room * room;
  return true;
}

bool PairList::stale(std::span<const Vec3> positions) const {
  if (positions.size() != reference_.size()) return true;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (moved_beyond_allowance(i, positions[i])) return true;
  }
  return false;
}

void PairList::save_state(StateWriter& state) const {
  state.values(first);
  state.values(second);
  state.values(image);
  state.values(shift);
  state.values(first_offset);
  state.values(second_offset);
  state.values(second_slot);
  state.value<std::uint64_t>(builds);
  state.values(reference_);
  state.value(skin_);
  state.value(reach_);
  state.value(map_since_build_);
  state.value(allowed_displacement_squared_);
}

void PairList::restore_state(StateReader& state) {
  first = state.values<std::uint32_t>();
  second = state.values<std::uint32_t>();
  image = state.values<std::array<std::int8_t, 3>>();
  shift = state.values<Vec3>();
  first_offset = state.values<std::uint32_t>();
  second_offset = state.values<std::uint32_t>();
  second_slot = state.values<std::uint32_t>();
  builds = state.value<std::uint64_t>();
  reference_ = state.values<Vec3>();
  skin_ = state.value<double>();
  reach_ = state.value<double>();
  map_since_build_ = state.value<Mat3>();
  allowed_displacement_squared_ = state.value<double>();
  const std::size_t pairs = first.size();
  if (second.size() != pairs || image.size() != pairs || shift.size() != pairs || second_slot.size() != pairs ||
      first_offset.size() != reference_.size() + 1 || second_offset.size() != reference_.size() + 1) {
    throw InvalidArgument(state.source() + ": the neighbour list's arrays do not match");
  }
}

}  // namespace granmod::dem
