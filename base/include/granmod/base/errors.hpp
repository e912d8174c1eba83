#pragma once
// Errors raised by granmod's libraries. Each names the offending value and its allowed range;
// the command-line layer turns them into exit status 2 and one line on stderr.
#include <stdexcept>
#include <string>

namespace granmod {

/// An argument outside its allowed range (or NaN, or infinite).
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Throws InvalidArgument unless `value` is finite and `low < value < high` (open interval).
void require_in_open_interval(const std::string& name, double value, double low, double high,
                              const std::string& range_text);
/// Throws InvalidArgument unless `value` is finite and strictly positive.
void require_positive(const std::string& name, double value);
/// Throws InvalidArgument unless `value` is finite.
void require_finite(const std::string& name, double value);

/// Shortest round-trip text of a double ("0.1", "1e+300", "nan").
std::string format_number(double value);

}  // namespace granmod
