#pragma once
// Shared pieces of the command-line layer: strict number parsing, value lists and ranges,
// usage errors (exit status 2, one line), and table/CSV rendering.
#include <chrono>
#include <functional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/io/read_file.hpp"

namespace granmod::cli {

/// Bad command-line input (granmod::InputError, which the libraries below raise too): main
/// prints "granmod <command>: <what>" and exits with status 2.
using UsageError = granmod::InputError;

/// A finite number: decimal or scientific ("1e5", "0.64") or a fraction "A/B" ("22/3").
/// Throws UsageError naming `option` for anything else (words, NaN, inf, trailing junk).
double parse_number(const std::string& option, const std::string& text);

/// Comma-separated items, each a number or an inclusive range "A:B:STEP" (STEP > 0, B >= A;
/// B is included when a whole number of steps lands on it within 1e-9 of a step).
std::vector<double> parse_value_list(const std::string& option, const std::string& text);

/// 2^53: every whole number up to it is an exact double, so it bounds counts and seeds read as numbers.
inline constexpr double largest_exact_whole = 9007199254740992.0;

/// A whole number in [low, high], or UsageError naming `option` and the range.
std::size_t parse_whole_number(const std::string& option, const std::string& text, double low, double high);
/// A whole number >= 0 whose range someone else checks (the library's option validation), or
/// UsageError naming `option`.
std::size_t parse_count(const std::string& option, const std::string& text);
/// A random seed: a whole number in [0, 2^53], or UsageError naming `option`.
std::size_t parse_seed(const std::string& option, const std::string& text);

/// A thread count in [1, limits::largest_thread_count (1024)], capped at the machine's processors with a warning on
/// stderr (more threads than processors only wait for each other; results do not depend on the count).
int parse_thread_count(const std::string& option, const std::string& text);

/// A number in the open interval (low, high); `range_text` is how the error states it.
double parse_in_open_interval(const std::string& option, const std::string& text, double low, double high,
                              const std::string& range_text);

/// One of `choices`, or UsageError listing them.
std::string parse_choice(const std::string& option, const std::string& text, const std::vector<std::string>& choices);

/// The whole text file `path`, or a UsageError "PREFIXPATH: why" (io::read_input_file).
using io::read_input_file;

/// Runs `action`; a granmod::InvalidArgument it throws becomes a UsageError prefixed by `option`.
void with_option(const std::string& option, const std::function<void()>& action);
/// as_input_error (granmod/base/errors.hpp): a granmod::InvalidArgument becomes a UsageError with
/// a prefix (none for errors that already name their input, such as a packing file's path).
using granmod::as_input_error;

/// Shortest text that reads back to the same double (for CSV and JSON-like exactness).
std::string exact(double value);
/// `digits` significant digits, for tables meant for people.
std::string rounded(double value, int digits = 5);
/// `digits` significant digits of a positive value, rounded towards zero: an upper bound shown
/// this way is one the user can pass.
std::string rounded_down(double value, int digits);

/// Wall seconds since `start` on the steady clock.
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// Rows of text cells under named columns.
class Table {
 public:
  explicit Table(std::vector<std::string> columns);
  void add_row(std::vector<std::string> cells);
  /// Right-aligned columns separated by two spaces, header first.
  void write_aligned(std::ostream& out) const;
  /// RFC 4180 CSV: header line, cells quoted where they hold a comma, quote or newline.
  void write_csv(std::ostream& out) const;

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace granmod::cli
