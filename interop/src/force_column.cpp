#include "granmod/interop/force_column.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "granmod/base/errors.hpp"
#include "granmod/io/read_file.hpp"

namespace granmod::interop {
namespace {

struct Row {
  std::size_t line;
  std::vector<std::string> cells;
};

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

// RFC 4180 for CSV: a field in double quotes may hold commas, and "" inside it is a quote.
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false, was_quoted = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted) {
      if (c == '"' && k + 1 < line.size() && line[k + 1] == '"') {
        cell.push_back('"');
        ++k;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell.push_back(c);
      }
    } else if (c == '"') {
      quoted = was_quoted = true;
    } else if (c == ',') {
      cells.push_back(was_quoted ? cell : trim(cell));
      cell.clear();
      was_quoted = false;
    } else {
      cell.push_back(c);
    }
  }
  cells.push_back(was_quoted ? cell : trim(cell));
  return cells;
}

std::vector<std::string> split(const std::string& line, bool comma) {
  if (comma) return split_csv(line);
  std::vector<std::string> cells;
  std::size_t start = line.find_first_not_of(" \t\r");
  while (start != std::string::npos) {
    const auto end = line.find_first_of(" \t\r", start);
    cells.push_back(line.substr(start, end == std::string::npos ? std::string::npos : end - start));
    start = end == std::string::npos ? end : line.find_first_not_of(" \t\r", end);
  }
  return cells;
}

std::optional<double> as_number(const std::string& text) {
  double value = 0.0;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;
  const auto result = std::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end || begin == end || !std::isfinite(value)) return std::nullopt;
  return value;
}

// The last snapshot of a dump local file: its ENTRIES names and its rows, as many as its
// NUMBER OF ENTRIES says.
void read_lammps_dump(std::istream& in, const std::string& path, std::size_t first_line,
                      std::vector<std::string>& names, std::vector<Row>& rows) {
  std::string line;
  std::size_t number = first_line;
  bool in_entries = false, count_next = false;
  long long announced = -1;
  std::size_t announced_at = 0;
  auto check_count = [&] {
    if (in_entries && announced >= 0 && rows.size() != static_cast<std::size_t>(announced)) {
      throw InputError(path + ":" + std::to_string(announced_at) + ": NUMBER OF ENTRIES says " +
                       std::to_string(announced) + ", the snapshot has " + std::to_string(rows.size()) + " rows");
    }
  };
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("ITEM:", 0) == 0) {
      if (line.rfind("ITEM: TIMESTEP", 0) == 0) check_count();
      in_entries = false;
      count_next = line.rfind("ITEM: NUMBER OF ENTRIES", 0) == 0;
      if (line.rfind("ITEM: ENTRIES", 0) == 0) {
        names = split(line.substr(13), false);
        rows.clear();
        in_entries = true;
      }
      continue;
    }
    if (count_next) {
      const auto value = as_number(trim(line));
      if (!value || *value < 0 || *value != std::floor(*value)) {
        throw InputError(path + ":" + std::to_string(number) + ": NUMBER OF ENTRIES is not a whole number: '" +
                         trim(line) + "'");
      }
      announced = static_cast<long long>(*value);
      announced_at = number;
      count_next = false;
      continue;
    }
    if (in_entries && !trim(line).empty()) rows.push_back({number, split(line, false)});
  }
  check_count();
  if (names.empty()) throw InputError(path + ": LAMMPS dump without an 'ITEM: ENTRIES' line");
}

bool whole_numbers_only(const std::vector<Row>& rows, std::size_t index) {
  for (const auto& row : rows) {
    if (index >= row.cells.size()) return false;
    const auto value = as_number(row.cells[index]);
    if (!value || *value != std::floor(*value)) return false;
  }
  return true;
}

bool names_a_force(std::string name) {
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return name.find("force") != std::string::npos || name == "fn" || name == "f_n";
}

// The default column: the first whose header names a force; in a dump local laid out as
// `granmod import --contacts` reads it ([index] patom1 patom2 force p1 p2 p3), its force; else
// the first numeric column that holds a value other than a whole number (ids are whole).
std::size_t default_force_column(const std::vector<std::string>& names, const std::vector<Row>& rows, bool dump_local) {
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (names_a_force(names[c])) return c;
  }
  if (dump_local) {
    const std::size_t first = !names.empty() && names[0] == "index" ? 1 : 0;
    if (names.size() - first == 6) return first + 2;
  }
  for (std::size_t c = 0; c < names.size() && c < rows.front().cells.size(); ++c) {
    if (as_number(rows.front().cells[c]) && !whole_numbers_only(rows, c)) return c;
  }
  return names.size();
}

}  // namespace

ColumnData read_force_column(const std::string& path, const std::string& column) {
  // Standard input too through the bounded reader: a pipe from /dev/zero is refused like the file.
  std::istringstream in(io::read_input_file(path == "-" ? "/dev/stdin" : path));
  ColumnData data;
  std::vector<std::string> names;
  std::vector<Row> rows;
  std::string line;
  std::size_t number = 0;
  bool comma = false;
  // First meaningful line decides the format.
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark
    const std::string text = trim(line);
    if (text.empty() || text.front() == '#') continue;
    if (text.rfind("ITEM:", 0) == 0) {
      data.file_format = "lammps-dump-local";
      // The line read is part of the dump: hand it back with the rest.
      std::stringstream rest;
      rest << line << '\n' << in.rdbuf();
      rest.clear();  // no more lines after it sets failbit
      read_lammps_dump(rest, path, number - 1, names, rows);
      break;
    }
    comma = text.find(',') != std::string::npos;
    data.file_format = comma ? "csv" : "whitespace";
    names = split(text, comma);
    while (std::getline(in, line)) {
      ++number;
      const std::string row_text = trim(line);
      if (row_text.empty() || row_text.front() == '#') continue;
      rows.push_back({number, split(row_text, comma)});
    }
    break;
  }
  if (names.empty()) throw InputError(path + ": no header line (the file is empty)");
  if (rows.empty()) throw InputError(path + ": no data rows after the header");

  const bool dump_local = data.file_format == "lammps-dump-local";
  std::size_t index = names.size();
  if (column.empty()) {
    index = default_force_column(names, rows, dump_local);
    if (index == names.size()) {
      throw InputError(path + ":" + std::to_string(rows.front().line) +
                       ": no column of forces found (no header names a force, and every numeric column holds whole "
                       "numbers only, like ids); name it with --column");
    }
  } else {
    for (std::size_t c = 0; c < names.size(); ++c) {
      if (names[c] == column) index = c;
    }
    if (index == names.size()) {
      const auto position = as_number(column);
      if (!position || *position < 1 || *position > static_cast<double>(names.size()) ||
          *position != std::floor(*position)) {
        std::string known;
        for (const auto& name : names) known += (known.empty() ? "" : ", ") + name;
        throw InputError("--column: no column '" + column + "' in " + path + " (columns: " + known +
                         "; or an index from 1 to " + std::to_string(names.size()) + ")");
      }
      index = static_cast<std::size_t>(*position) - 1;
    }
    if (dump_local && whole_numbers_only(rows, index)) {
      throw InputError("--column: column '" + names[index] + "' of the dump local " + path +
                       " holds whole numbers only, like atom ids, not forces; name the normal-force column");
    }
  }
  data.column = names[index];
  data.values.reserve(rows.size());
  for (const auto& row : rows) {
    const std::string where = path + ":" + std::to_string(row.line) + ": column '" + data.column + "'";
    if (index >= row.cells.size())
      throw InputError(where + ": the row has only " + std::to_string(row.cells.size()) + " cells");
    const auto value = as_number(row.cells[index]);
    if (!value) throw InputError(where + ": '" + row.cells[index] + "' is not a finite number");
    if (*value < 0.0) throw InputError(where + ": negative force " + row.cells[index] + " (forces must be >= 0)");
    data.values.push_back(*value);
  }
  return data;
}

}  // namespace granmod::interop
