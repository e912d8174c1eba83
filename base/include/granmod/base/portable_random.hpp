#pragma once
// Random numbers whose values the C++ standard does not leave to the library. std::mt19937_64
// and std::seed_seq are specified to the bit; std::uniform_real_distribution and
// std::uniform_int_distribution are not (libc++ and MSVC draw other numbers from the same
// seed). These turn the engine's raw output into numbers by written-out arithmetic, the very
// arithmetic libstdc++ 12 uses, so that a seed gives the same packing and the same bootstrap
// with any standard library, and the same as granmod gave with GCC's distributions.
#include <cmath>
#include <cstdint>
#include <random>

namespace granmod::random {

/// A double in [0, 1): the 64-bit draw over 2^64, rounded to the nearest double, and the largest
/// double below 1 where that rounds to 1 (libstdc++'s generate_canonical<double, 53> on one
/// 64-bit draw).
inline double canonical(std::uint64_t bits) {
  const double value = static_cast<double>(bits) / 0x1.0p64;
  return value >= 1.0 ? std::nextafter(1.0, 0.0) : value;
}

/// A double in [low, high): canonical * (high - low) + low (libstdc++'s uniform_real_distribution).
inline double uniform(std::mt19937_64& engine, double low, double high) {
  return canonical(engine()) * (high - low) + low;
}

/// The 128-bit product of two 64-bit numbers, as its high and low halves (in 32-bit pieces:
/// no compiler extension).
struct WideProduct {
  std::uint64_t high, low;
};
inline WideProduct multiply_wide(std::uint64_t a, std::uint64_t b) {
  const std::uint64_t a_low = a & 0xffffffffu, a_high = a >> 32, b_low = b & 0xffffffffu, b_high = b >> 32;
  const std::uint64_t low_low = a_low * b_low, high_low = a_high * b_low, low_high = a_low * b_high;
  const std::uint64_t cross = (low_low >> 32) + (high_low & 0xffffffffu) + low_high;
  return {a_high * b_high + (high_low >> 32) + (cross >> 32), (cross << 32) | (low_low & 0xffffffffu)};
}

/// A whole number in [0, count), count >= 1, without bias: Lemire's nearly divisionless method
/// on the 128-bit product of a draw and the count, its high half (libstdc++'s
/// uniform_int_distribution for a 64-bit engine).
inline std::uint64_t below(std::mt19937_64& engine, std::uint64_t count) {
  WideProduct product = multiply_wide(engine(), count);
  if (product.low < count) {
    const std::uint64_t threshold = (0 - count) % count;  // 2^64 mod count
    while (product.low < threshold) product = multiply_wide(engine(), count);
  }
  return product.high;
}

/// A double in [0, 1) from the top 53 bits of a 64-bit draw (the size distributions' draw,
/// dem/sizes.hpp).
inline double unit_interval(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

}  // namespace granmod::random
