// The spinning barrier of the engine's thread team: nobody passes before all arrive, and what
// each wrote before it is what the others read after it.
#include <catch2/catch.hpp>
#include <vector>

#include <omp.h>

#include "granmod/dem/spin_barrier.hpp"

using granmod::dem::SpinBarrier;

TEST_CASE("the spinning barrier holds every thread until all arrive and shows their writes", "[dem][threads]") {
  // Two threads spin; with more threads than a 2-core machine has cores they yield instead.
  for (int threads : {2, 3, 8}) {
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
          barrier.arrive_and_wait();
          for (int seen : round_of) mismatches += seen != r;
          barrier.arrive_and_wait();  // nobody starts the next round while another still reads
        }
      }
    }
    REQUIRE(team == threads);
    CHECK(mismatches == 0);
  }
}
