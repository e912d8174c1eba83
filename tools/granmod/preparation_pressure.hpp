#pragma once
// The range of p0 that `pack` and `sweep` accept, for the CLI's spheres (PreparationOptions'
// defaults): one bound from the library, shown rounded down so that the value shown is one the
// user can pass.
#include <string>

#include "cli_support.hpp"
#include "granmod/dem/prepare.hpp"

namespace granmod::cli {

inline double largest_cli_pressure() { return dem::largest_preparation_pressure(dem::PreparationOptions{}); }
inline bool accepted_pressure(double pressure) { return pressure > 0 && pressure <= largest_cli_pressure(); }
/// "(0, 4.128e+07]"
inline std::string pressure_range() { return "(0, " + rounded_down(largest_cli_pressure(), 4) + "]"; }

}  // namespace granmod::cli
