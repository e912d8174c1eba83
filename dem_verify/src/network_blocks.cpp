#include "network_blocks.hpp"

#include <algorithm>

namespace granmod::dem::detail {

NetworkBlocks network_blocks(const Network& network, std::uint32_t held, NetworkPart part) {
  NetworkBlocks result;
  const std::size_t particles = network.particles();
  const int size = network.rotations ? 6 : 3;
  result.block_of.assign(particles, -1);
  std::int64_t rows = 0;
  for (std::size_t p = 0; p < particles; ++p)
    if (!network.rattler[p]) result.block_of[p] = rows++;
  // Each block row's block columns: the particle itself and its contact neighbours, in order.
  std::vector<std::vector<int>> columns(static_cast<std::size_t>(rows));
  for (std::size_t p = 0; p < particles; ++p)
    if (result.block_of[p] >= 0)
      columns[static_cast<std::size_t>(result.block_of[p])].push_back(static_cast<int>(result.block_of[p]));
  for (const auto& c : network.contacts) {
    const auto bi = result.block_of[c.i], bj = result.block_of[c.j];
    columns[static_cast<std::size_t>(bi)].push_back(static_cast<int>(bj));
    columns[static_cast<std::size_t>(bj)].push_back(static_cast<int>(bi));
  }
  BlockSparseMatrix& k = result.k;
  k.block = size;
  for (auto& list : columns) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    k.inner.insert(k.inner.end(), list.begin(), list.end());
    k.outer.push_back(static_cast<int>(k.inner.size()));
  }
  const auto piece_size = static_cast<std::size_t>(size * size);
  k.values.assign(k.inner.size() * piece_size, 0.0);
  auto piece = [&](std::int64_t row, std::int64_t column) {
    const auto& list = columns[static_cast<std::size_t>(row)];
    const auto slot = std::lower_bound(list.begin(), list.end(), static_cast<int>(column)) - list.begin();
    return k.values.data() +
           (static_cast<std::size_t>(k.outer[static_cast<std::size_t>(row)]) + static_cast<std::size_t>(slot)) *
               piece_size;
  };
  // Contact blocks in the order (u_i, theta_i, u_j, theta_j); without rotations u_i, u_j.
  const int sub_blocks = network.rotations ? 2 : 1;
  const double prestress_sign = part == NetworkPart::stiffness ? -1.0 : 1.0;
  for (const auto& c : network.contacts) {
    const std::uint32_t ends[2] = {c.i, c.j};
    for (int side_row = 0; side_row < 2; ++side_row)
      for (int side_column = 0; side_column < 2; ++side_column) {
        double* target = piece(result.block_of[ends[side_row]], result.block_of[ends[side_column]]);
        for (int sr = 0; sr < sub_blocks; ++sr)
          for (int sc = 0; sc < sub_blocks; ++sc) {
            const int a = 2 * side_row + sr, b = 2 * side_column + sc;
            const Matrix3 m = c.spring_block(a, b) + prestress_sign * c.prestress_block(a, b);
            for (int r = 0; r < 3; ++r)
              for (int s = 0; s < 3; ++s) target[(3 * sr + r) * size + 3 * sc + s] += m(r, s);
          }
      }
  }
  // The held translations: out of every product but their own.
  const auto h = result.block_of[held];
  for (std::size_t row = 0; row + 1 < k.outer.size(); ++row)
    for (int at = k.outer[row]; at < k.outer[row + 1]; ++at) {
      double* values = k.values.data() + static_cast<std::size_t>(at) * piece_size;
      const bool row_held = static_cast<std::int64_t>(row) == h,
                 column_held = k.inner[static_cast<std::size_t>(at)] == h;
      for (int r = 0; r < size; ++r)
        for (int s = 0; s < size; ++s)
          if ((row_held && r < 3) || (column_held && s < 3))
            values[r * size + s] = row_held && column_held && r == s ? 1.0 : 0.0;
    }
  return result;
}

}  // namespace granmod::dem::detail
