#pragma once
// The limits the command line and the Python module both enforce, written once so that the two
// never disagree. Each is a bound past which a run is a mistake rather than a request.
#include <cstddef>

namespace granmod::limits {

/// Bootstrap replicas of a force fit: a million resolve a 95 % interval's ends to 1e-3 of
/// their spread, and take minutes on 10^4 forces.
inline constexpr std::size_t largest_bootstrap_replicas = 1000000;

/// The smallest p0 a prediction takes (Pa): a micropascal, far below any granular experiment,
/// keeps the arithmetic clear of underflow. The largest is the grains' shear modulus.
inline constexpr double smallest_prediction_pressure = 1e-6;

/// Threads of one run (the force team's layout is built for at most this many).
inline constexpr int largest_thread_count = 1024;

}  // namespace granmod::limits
