#pragma once
// Errors raised by granmod's libraries. Each names the offending value and its allowed range;
// the command-line layer turns them into exit status 2 and one line on stderr.
#include <functional>
#include <stdexcept>
#include <string>

namespace granmod {

/// An argument outside its allowed range (or NaN, or infinite).
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Bad input, in words that already name the option or the file (and line) and the allowed
/// range: the command line exits with status 2 on it, the Python module raises ValueError.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs `action`; an InvalidArgument it throws becomes an InputError of `prefix` and its message
/// (`prefix` names where the value came from: "--p0: ", "FILE: ").
void as_input_error(const std::function<void()>& action, const std::string& prefix = "");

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
