#include "granmod/base/errors.hpp"

#include <charconv>
#include <cmath>

namespace granmod {

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

void require_finite(const std::string& name, double value) {
  if (!std::isfinite(value)) {
    throw InvalidArgument(name + " must be a finite number, got " + format_number(value));
  }
}

void require_positive(const std::string& name, double value) {
  require_finite(name, value);
  if (!(value > 0.0)) {
    throw InvalidArgument(name + " must be > 0, got " + format_number(value));
  }
}

void require_in_open_interval(const std::string& name, double value, double low, double high,
                              const std::string& range_text) {
  require_finite(name, value);
  if (!(value > low && value < high)) {
    throw InvalidArgument(name + " must be in " + range_text + ", got " + format_number(value));
  }
}

void as_input_error(const std::function<void()>& action, const std::string& prefix) {
  try {
    action();
  } catch (const InvalidArgument& error) {
    throw InputError(prefix + error.what());
  }
}

}  // namespace granmod
