// The spinning barrier and the progress counters of the engine's thread team: nobody passes
// before the others arrive (or publish), and what they wrote before is what is read after.
#include <catch2/catch.hpp>
#include <cstdint>
#include <vector>

#include <omp.h>

#include "spin_barrier.hpp"  // private to the engine (dem_verify/src)

using granmod::dem::ProgressCounters;
using granmod::dem::SpinBarrier;

namespace {

// A team of `threads` runs 2000 rounds: in round r each thread t writes r into round_of[t] and
// calls check(t, r, round_of, barrier), which returns how many of the values it then read were
// not the ones it must see. Returns the sum over threads and rounds. Two threads spin; with
// more threads than a 2-core machine has cores the waits yield instead.
template <class Check>
int mismatches_in_rounds(int threads, Check check) {
  constexpr int rounds = 2000;
  std::vector<int> round_of(static_cast<std::size_t>(threads), 0);
  SpinBarrier barrier(static_cast<unsigned>(threads), static_cast<unsigned>(omp_get_num_procs()));
  int mismatches = 0, team = 0;
#pragma omp parallel num_threads(threads) reduction(+ : mismatches)
  {
    if (omp_get_num_threads() == threads) {
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      if (t == 0) team = threads;
      for (int r = 1; r <= rounds; ++r) {
        round_of[t] = r;
        mismatches += check(t, r, round_of, barrier);
      }
    }
  }
  REQUIRE(team == threads);
  return mismatches;
}

}  // namespace

TEST_CASE("the spinning barrier holds every thread until all arrive and shows their writes", "[dem][threads]") {
  for (int threads : {2, 3, 8}) {
    CHECK(mismatches_in_rounds(threads, [](std::size_t, int r, const std::vector<int>& round_of, SpinBarrier& barrier) {
            barrier.arrive_and_wait();
            int mismatches = 0;
            for (int seen : round_of) mismatches += seen != r;
            barrier.arrive_and_wait();  // nobody starts the next round while another still reads
            return mismatches;
          }) == 0);
  }
}

TEST_CASE("a progress counter holds its waiter until the count is published and shows the writes before it",
          "[dem][threads]") {
  // Thread u writes round r, then publishes r; every later thread waits for r and reads it.
  // The writers do not wait for the readers, so a reader that passes too early sees an older round.
  for (int threads : {2, 3, 8}) {
    ProgressCounters published(static_cast<unsigned>(threads), static_cast<unsigned>(omp_get_num_procs()));
    CHECK(mismatches_in_rounds(threads,
                               [&](std::size_t t, int r, const std::vector<int>& round_of, SpinBarrier& barrier) {
                                 published.publish(static_cast<unsigned>(t), static_cast<std::uint64_t>(r));
                                 int mismatches = 0;
                                 for (std::size_t u = 0; u < t; ++u) {
                                   published.wait_for(static_cast<unsigned>(u), static_cast<std::uint64_t>(r));
                                   mismatches += round_of[u] != r;
                                 }
                                 barrier.arrive_and_wait();  // nobody writes the next round while another still reads
                                 return mismatches;
                               }) == 0);
  }
}
