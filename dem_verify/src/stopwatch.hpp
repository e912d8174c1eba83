#pragma once
// The wall clock of the timings reported beside results (stage seconds, the ladder's rungs).
#include <chrono>

namespace granmod::dem {

using Clock = std::chrono::steady_clock;

/// Seconds of wall time since `start`.
inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace granmod::dem
