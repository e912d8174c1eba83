#pragma once
// Which of the formats interop reads a file is, from its first lines, and reading a file by its
// format: what `granmod import` and the Python module's import_packing share.
#include <optional>
#include <string>
#include <vector>

#include "granmod/interop/imported.hpp"

namespace granmod::interop {

/// The files of particles interop reads: a LAMMPS data file, a LAMMPS dump custom, a table,
/// extended XYZ.
enum class ParticleFormat { lammps_data, lammps_dump, table, extxyz };
/// "lammps-data", "lammps-dump", "table" or "extxyz", as the command line and Python name them.
std::string to_string(ParticleFormat format);
/// "auto" gives none (the file tells: detect_format), the three names their format; anything
/// else throws granmod::InvalidArgument "format: auto, lammps-data, lammps-dump, table or extxyz,
/// got 'X'".
std::optional<ParticleFormat> parse_particle_format(const std::string& name);

/// lammps_dump (a line starting with ITEM:), extxyz (a count line, then a line with Lattice= or
/// Properties=), lammps_data (a LAMMPS or LIGGGHTS title, an "N atoms" or "xlo xhi" header line
/// among the first 50) or table. Throws
/// granmod::InvalidArgument when the file cannot be read.
ParticleFormat detect_format(const std::string& path);

struct ReadRequest {
  std::optional<ParticleFormat> format;  // none: detect_format
  UnitsChoice units;
  std::optional<long long> timestep;        // dumps only
  std::optional<std::vector<double>> cell;  // tables only: 3 edge lengths or 9 numbers (a, b, c)
  dem::Vec3 origin{};                       // tables only: the cell's corner
  std::optional<double>
      diameter;  // dumps, extended XYZ without a radius column: every sphere's (the file's length unit)
};

/// The particles of `path` read as `request.format` says (auto: detect_format). Throws
/// granmod::InvalidArgument for a request that does not fit the format (a table without its
/// cell, a cell or a timestep for a data file) and whatever the reader refuses.
ImportedParticles read_particles(const std::string& path, const ReadRequest& request);

}  // namespace granmod::interop
