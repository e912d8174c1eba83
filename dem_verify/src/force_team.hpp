#pragma once
// The engine's force team (engine.hpp): how its threads share a force evaluation
// (thread_layout.hpp), how each announces its progress to the others (spin_barrier.hpp), and
// what the rebalance reads, each thread's share of the pairs and the time it spent. Private:
// the engine holds it by pointer, so that its users need not know how the threads work.
#include <cstdint>
#include <memory>
#include <vector>

#include "spin_barrier.hpp"
#include "thread_layout.hpp"

namespace granmod::dem {

struct ForceTeam {
  ThreadLayout layout;
  std::unique_ptr<ProgressCounters> handoffs_ready;  // contact loops past layout.handoff_ready_pair
  std::vector<std::uint64_t> loops;                  // contact loops thread t ran on the team
  // Each thread's share of the pairs, and the seconds each spent working since the last
  // rebalance: in its contact loops, and in `advance` also in its kicks, drifts and sums.
  std::vector<double> pair_share, busy_seconds;
  int evaluations_since_rebalance = 0;
  // The wall time the latest layout cost to make, and what uneven shares have cost the team
  // since (the slowest thread's busy time over the mean): a rebalance re-partitions once the
  // second exceeds the first.
  double partition_seconds = 0.0, unbalanced_seconds = 0.0;
};

}  // namespace granmod::dem
