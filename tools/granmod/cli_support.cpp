#include "cli_support.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <thread>

#include "granmod/base/errors.hpp"
#include "granmod/base/limits.hpp"

namespace granmod::cli {

namespace {

bool parse_plain_number(const std::string& text, double& value) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;  // from_chars refuses a leading '+'
  const auto result = std::from_chars(begin, end, value, std::chars_format::general);
  return result.ec == std::errc() && result.ptr == end && begin != end;
}

std::string quoted(const std::string& text) { return "'" + text + "'"; }

}  // namespace

double parse_number(const std::string& option, const std::string& text) {
  double value = 0.0;
  const auto slash = text.find('/');
  bool ok = false;
  if (slash == std::string::npos) {
    ok = parse_plain_number(text, value);
  } else {
    double numerator = 0.0;
    double denominator = 0.0;
    ok = parse_plain_number(text.substr(0, slash), numerator) &&
         parse_plain_number(text.substr(slash + 1), denominator) && denominator != 0.0;
    value = ok ? numerator / denominator : 0.0;
  }
  if (!ok) {
    throw UsageError(option + ": expected a number (like 0.64, 1e5 or 22/3), got " + quoted(text));
  }
  if (!std::isfinite(value)) {
    throw UsageError(option + ": expected a finite number, got " + quoted(text));
  }
  return value;
}

std::vector<double> parse_value_list(const std::string& option, const std::string& text) {
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    std::vector<std::string> parts;
    std::size_t part_start = 0;
    while (true) {
      const auto colon = item.find(':', part_start);
      parts.push_back(item.substr(part_start, colon == std::string::npos ? std::string::npos : colon - part_start));
      if (colon == std::string::npos) break;
      part_start = colon + 1;
    }
    if (parts.size() == 1) {
      values.push_back(parse_number(option, parts[0]));
    } else if (parts.size() == 3) {
      const double first = parse_number(option, parts[0]);
      const double last = parse_number(option, parts[1]);
      const double step = parse_number(option, parts[2]);
      if (!(step > 0.0) || last < first) {
        throw UsageError(option + ": range " + quoted(item) + " must be A:B:STEP with STEP > 0 and B >= A");
      }
      const double steps = std::floor((last - first) / step + 1e-9);
      if (steps > 1e6) {
        throw UsageError(option + ": range " + quoted(item) + " has more than 1e6 points");
      }
      for (double k = 0; k <= steps; k += 1.0) values.push_back(first + k * step);
    } else {
      throw UsageError(option + ": expected a number, a list A,B,C or a range A:B:STEP, got " + quoted(item));
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return values;
}

int parse_thread_count(const std::string& option, const std::string& text) {
  const auto threads =
      static_cast<unsigned>(parse_whole_number(option, text, 1, static_cast<double>(limits::largest_thread_count)));
  const unsigned processors = std::max(1u, std::thread::hardware_concurrency());
  if (threads <= processors) return static_cast<int>(threads);
  std::cerr << "granmod: " << option << " " << threads << " is more than this machine's " << processors
            << " processors: using " << processors << " (results do not depend on the count)\n";
  return static_cast<int>(processors);
}

std::size_t parse_whole_number(const std::string& option, const std::string& text, double low, double high) {
  const double value = parse_number(option, text);
  if (value != std::floor(value) || value < low || value > high) {
    throw UsageError(option + ": must be a whole number in [" + exact(low) + ", " + exact(high) + "], got " +
                     quoted(text));
  }
  return static_cast<std::size_t>(value);
}

std::size_t parse_count(const std::string& option, const std::string& text) {
  const double value = parse_number(option, text);
  if (value != std::floor(value) || value < 0 || value > largest_exact_whole) {
    throw UsageError(option + ": must be a whole number, got " + quoted(text));
  }
  return static_cast<std::size_t>(value);
}

std::size_t parse_seed(const std::string& option, const std::string& text) {
  return parse_whole_number(option, text, 0, largest_exact_whole);
}

double parse_in_open_interval(const std::string& option, const std::string& text, double low, double high,
                              const std::string& range_text) {
  const double value = parse_number(option, text);
  if (!(value > low && value < high)) throw UsageError(option + ": must be in " + range_text + ", got " + quoted(text));
  return value;
}

std::string parse_choice(const std::string& option, const std::string& text, const std::vector<std::string>& choices) {
  if (std::find(choices.begin(), choices.end(), text) != choices.end()) return text;
  std::string allowed;
  for (const auto& choice : choices) allowed += (allowed.empty() ? "" : ", ") + choice;
  throw UsageError(option + ": must be one of " + allowed + "; got " + quoted(text));
}

void with_option(const std::string& option, const std::function<void()>& action) {
  as_input_error(action, option + ": ");
}

std::string exact(double value) { return granmod::format_number(value); }

std::string rounded(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

std::string rounded_down(double value, int digits) {
  const double unit = std::pow(10.0, std::floor(std::log10(value)) - (digits - 1));
  return rounded(std::floor(value / unit) * unit, digits);
}

Table::Table(std::vector<std::string> columns) : columns_(std::move(columns)) {}

void Table::add_row(std::vector<std::string> cells) {
  cells.resize(columns_.size());
  rows_.push_back(std::move(cells));
}

void Table::write_aligned(std::ostream& out) const {
  std::vector<std::size_t> widths(columns_.size());
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    widths[c] = columns_[c].size();
    for (const auto& row : rows_) widths[c] = std::max(widths[c], row[c].size());
  }
  auto write_line = [&](const std::vector<std::string>& cells) {
    for (std::size_t c = 0; c < cells.size(); ++c) {
      out << (c == 0 ? "" : "  ") << std::string(widths[c] - cells[c].size(), ' ') << cells[c];
    }
    out << '\n';
  };
  write_line(columns_);
  for (const auto& row : rows_) write_line(row);
}

void Table::write_csv(std::ostream& out) const {
  auto write_cell = [&](const std::string& cell) {
    if (cell.find_first_of(",\"\n") == std::string::npos) {
      out << cell;
      return;
    }
    out << '"';
    for (char ch : cell) out << (ch == '"' ? "\"\"" : std::string(1, ch));
    out << '"';
  };
  auto write_line = [&](const std::vector<std::string>& cells) {
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c != 0) out << ',';
      write_cell(cells[c]);
    }
    out << '\n';
  };
  write_line(columns_);
  for (const auto& row : rows_) write_line(row);
}

}  // namespace granmod::cli
