// The portable draws (base/portable_random.hpp) against libstdc++'s own distributions, whose
// arithmetic they write out: the same numbers from the same engine state, for ranges and counts
// of every size, so that the packings and bootstraps made before them are made again; and the
// wide product against the compiler's 128-bit arithmetic.
#include <catch2/catch.hpp>
#include <cstdint>
#include <random>

#include "granmod/base/portable_random.hpp"

using namespace granmod;

TEST_CASE("portable draws: uniform doubles are libstdc++'s uniform_real_distribution", "[random]") {
  for (std::uint64_t seed : {1ull, 2ull, 12345ull}) {
    for (const auto& [low, high] : {std::pair{0.0, 1.0}, {0.0, 1.1278e-3}, {-0.5, 0.5}, {3.0, 7.0}}) {
      std::mt19937_64 ours(seed), theirs(seed);
      std::uniform_real_distribution<double> reference(low, high);
      for (int k = 0; k < 20000; ++k) {
        const double a = random::uniform(ours, low, high), b = reference(theirs);
        REQUIRE(a == b);
        REQUIRE((a >= low && a < high));
      }
    }
  }
  // The draw that rounds to 1 is kept below it.
  CHECK(random::canonical(~std::uint64_t{0}) < 1.0);
  CHECK(random::canonical(0) == 0.0);
}

TEST_CASE("portable draws: whole numbers below a count are libstdc++'s uniform_int_distribution", "[random]") {
  for (std::uint64_t count : {1ull, 2ull, 3ull, 7ull, 1000ull, 608472ull, (1ull << 63) + 12345ull, ~0ull}) {
    std::mt19937_64 ours(7), theirs(7);
    std::uniform_int_distribution<std::uint64_t> reference(0, count - 1);
    for (int k = 0; k < 20000; ++k) {
      const std::uint64_t a = random::below(ours, count);
      REQUIRE(a == reference(theirs));
      REQUIRE(a < count);
    }
    // The two engines drew as many numbers (a rejection drew again in both).
    CHECK(ours() == theirs());
  }
}

TEST_CASE("portable draws: the wide product is the 128-bit product", "[random]") {
  std::mt19937_64 engine(3);
  for (int k = 0; k < 100000; ++k) {
    const std::uint64_t a = engine(), b = k % 2 ? engine() : engine() >> 40;
    __extension__ using wide = unsigned __int128;
    const wide exact = wide(a) * b;
    const auto product = random::multiply_wide(a, b);
    REQUIRE(product.high == std::uint64_t(exact >> 64));
    REQUIRE(product.low == std::uint64_t(exact));
  }
}
