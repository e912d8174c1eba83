#include "preparation_cli.hpp"

#include <algorithm>

#include "cli_support.hpp"

namespace granmod::cli {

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
    throw UsageError(flag_of(error.option) + ": " + error.requirement + ", got " + error.value);
  }
}

std::string pressure_range() { return dem::preparation_pressure_range(dem::PreparationOptions{}); }

}  // namespace granmod::cli
