#include "granmod/workflows/preparation_flags.hpp"

#include <algorithm>

#include "granmod/base/errors.hpp"

namespace granmod::workflows {

std::string preparation_flag(const std::string& option) {
  std::string flag = "--" + option;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

void validate_preparation(const dem::PreparationOptions& options,
                          const std::function<std::string(const std::string&)>& flag_of) {
  try {
    dem::validate_preparation_options(options);
  } catch (const dem::PreparationOptionError& error) {
    throw InputError(flag_of(error.option) + ": " + error.requirement + ", got " + error.value);
  }
}

std::string pressure_range() { return dem::preparation_pressure_range(dem::PreparationOptions{}); }

}  // namespace granmod::workflows
