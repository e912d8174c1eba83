#pragma once
// Which of the formats interop reads a file is, from its first lines, and reading a file by its
// format: what `granmod import` and the Python module's import_packing share.
#include <optional>
#include <string>
#include <vector>

#include "granmod/interop/imported.hpp"

namespace granmod::interop {

/// "lammps-dump" (a line starting with ITEM:), "lammps-data" (a LAMMPS or LIGGGHTS title, an
/// "N atoms" or "xlo xhi" header line among the first 50) or "table". Throws
/// granmod::InvalidArgument when the file cannot be read.
std::string detect_format(const std::string& path);

struct ReadRequest {
  std::string format = "auto";  // auto, lammps-data, lammps-dump or table
  UnitsChoice units;
  std::optional<long long> timestep;        // dumps only
  std::optional<std::vector<double>> cell;  // tables only: 3 edge lengths or 9 numbers (a, b, c)
  dem::Vec3 origin{};                       // tables only: the cell's corner
};

/// The particles of `path` read as `request.format` says (auto: detect_format). Throws
/// granmod::InvalidArgument for a request that does not fit the format (a table without its
/// cell, a cell or a timestep for a data file) and whatever the reader refuses.
ImportedParticles read_particles(const std::string& path, const ReadRequest& request);

}  // namespace granmod::interop
