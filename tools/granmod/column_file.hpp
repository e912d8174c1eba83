#pragma once
// Reads one numeric column from a text table (CSV or whitespace-separated, with a header line)
// or from a LAMMPS `dump local` file (the last snapshot). Errors are UsageErrors naming the file
// and line.
#include <string>
#include <vector>

namespace granmod::cli {

struct ColumnData {
  std::string column;       // the column's name as the file spells it
  std::string file_format;  // "csv", "whitespace" or "lammps-dump-local"
  std::vector<double> values;
};

/// `column`: a header name, or a 1-based index; empty means the first column whose first data
/// cell is a number. Negative values are refused (they are forces).
ColumnData read_force_column(const std::string& path, const std::string& column);

}  // namespace granmod::cli
