#pragma once
// A preparation's options (dem/preparation_options.hpp) on the command line: their flags, their
// defaults as text, and their errors as usage errors. `pack` and `sweep` use it; the Python
// module's pack() validates the same options under their own names.
#include <functional>
#include <string>

#include "granmod/dem/preparation_options.hpp"

namespace granmod::workflows {

/// "--" and the option's name with '-' for '_' ("mu_prep" -> "--mu-prep").
std::string preparation_flag(const std::string& option);

/// dem::validate_preparation_options; an option out of range is a InputError naming the flag
/// `flag_of` gives for it ("--p0: must be in (0, 4.128e+07] Pa (...), got 1e+09").
void validate_preparation(const dem::PreparationOptions& options,
                          const std::function<std::string(const std::string&)>& flag_of = preparation_flag);

/// The p0 the command line's spheres (PreparationOptions' defaults) accept: "(0, 4.128e+07]".
std::string pressure_range();

}  // namespace granmod::workflows
