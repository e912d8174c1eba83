#pragma once
// Reads one numeric column from a text table (CSV or whitespace-separated, with a header line)
// or from a LAMMPS `dump local` file (the last snapshot). Errors are granmod::InputError naming
// the file and line (and --column for a column it does not hold).
#include <string>
#include <vector>

namespace granmod::interop {

struct ColumnData {
  std::string column;       // the column's name as the file spells it
  std::string file_format;  // "csv", "whitespace" or "lammps-dump-local"
  std::vector<double> values;
};

/// `column`: a header name, or a 1-based index. Empty means: the first column whose name holds
/// "force" (any case) or is fn, f_n or p; in a dump local of the layout `granmod import
/// --contacts` reads ([index] patom1 patom2 force p1 p2 p3), the force; else the first numeric
/// column not made of whole numbers only (ids). In a dump local a column of whole numbers only
/// is refused even when named. Negative values are refused (they are forces).
ColumnData read_force_column(const std::string& path, const std::string& column);

}  // namespace granmod::interop
