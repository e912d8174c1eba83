#pragma once
// The linear response's stiffness K (linear_network.hpp) in pieces of one particle's degrees of
// freedom (block_cg.hpp), for conjugate gradients: one block row per backbone particle.
#include <cstdint>
#include <vector>

#include "block_cg.hpp"
#include "linear_network.hpp"

namespace granmod::dem::detail {

struct NetworkBlocks {
  BlockSparseMatrix k;
  std::vector<std::int64_t> block_of;  // per particle: its block row, or -1 for a rattler
};

/// Which of the contacts' blocks (linear_network.hpp): K = springs - prestress (no turning: the
/// solvers that take these blocks need it symmetric), or K0 + G = springs + prestress, which
/// bounds it and preconditions it.
enum class NetworkPart { stiffness, resisting };

/// That part of the backbone's matrix, blocks of 6 with rotations and 3 without. The
/// translations of particle `held` are held: their rows and columns are zero but for a 1 on the
/// diagonal, so with a zero load they stay at zero (the three rigid translations removed, as in
/// the factor's numbering).
NetworkBlocks network_blocks(const Network& network, std::uint32_t held, NetworkPart part = NetworkPart::stiffness);

}  // namespace granmod::dem::detail
