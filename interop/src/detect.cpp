#include "granmod/interop/detect.hpp"

#include <cctype>
#include <cerrno>
#include <cstring>
#include <sstream>

#include "granmod/base/errors.hpp"
#include "granmod/interop/extxyz.hpp"
#include "granmod/interop/lammps.hpp"
#include "granmod/interop/text_table.hpp"
#include "granmod/io/read_file.hpp"

namespace granmod::interop {

std::string to_string(ParticleFormat format) {
  switch (format) {
    case ParticleFormat::lammps_data:
      return "lammps-data";
    case ParticleFormat::lammps_dump:
      return "lammps-dump";
    case ParticleFormat::extxyz:
      return "extxyz";
    case ParticleFormat::table:
      break;
  }
  return "table";
}

std::optional<ParticleFormat> parse_particle_format(const std::string& name) {
  if (name == "auto") return std::nullopt;
  for (auto format :
       {ParticleFormat::lammps_data, ParticleFormat::lammps_dump, ParticleFormat::table, ParticleFormat::extxyz}) {
    if (name == to_string(format)) return format;
  }
  throw InvalidArgument("format: auto, lammps-data, lammps-dump, table or extxyz, got '" + name + "'");
}

namespace {

// A count alone on the first line, then a comment line naming the cell or the columns.
bool is_extxyz(const std::string& head) {
  std::istringstream in(head);
  std::string count, comment, rest;
  if (!std::getline(in, count) || !std::getline(in, comment)) return false;
  std::istringstream words(count);
  long long n = 0;
  if (!(words >> n) || (words >> rest) || n < 1) return false;
  for (auto& c : comment) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return comment.find("lattice=") != std::string::npos || comment.find("properties=") != std::string::npos;
}

}  // namespace

ParticleFormat detect_format(const std::string& path) {
  std::string head;
  try {
    head = io::read_text_head(path, 1 << 16);
  } catch (const std::runtime_error& error) {
    throw InvalidArgument(error.what());
  }
  if (head.find_first_not_of(" \t\r\n") == std::string::npos) throw InvalidArgument(path + ": the file is empty");
  if (is_extxyz(head)) return ParticleFormat::extxyz;
  std::istringstream in(head);
  std::string line;
  for (int k = 0; k < 50 && std::getline(in, line); ++k) {
    if (line.rfind("ITEM:", 0) == 0) return ParticleFormat::lammps_dump;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (k == 0 && (line.find("LAMMPS") != std::string::npos || line.find("LIGGGHTS") != std::string::npos)) {
      return ParticleFormat::lammps_data;
    }
    if (line.find(" atoms") != std::string::npos || line.find("xlo xhi") != std::string::npos) {
      return ParticleFormat::lammps_data;
    }
  }
  return ParticleFormat::table;
}

ImportedParticles read_particles(const std::string& path, const ReadRequest& request) {
  const ParticleFormat format = request.format ? *request.format : detect_format(path);
  if (format == ParticleFormat::table) {
    if (!request.cell) {
      throw InvalidArgument("cell: a table needs the periodic cell, 3 edge lengths or 9 numbers (a, b, c), m");
    }
    const double length = unit_scale(request.units.given.value_or(LammpsUnits::si)).length;
    ImportedParticles imported = read_text_table(path, lattice_from_numbers(*request.cell), request.origin, length);
    if (request.units.given) imported.units = to_string(*request.units.given);
    return imported;
  }
  if (request.cell) throw InvalidArgument("cell: only for a table (LAMMPS files carry their box)");
  if (format == ParticleFormat::extxyz) {
    if (request.timestep)
      throw InvalidArgument("timestep: only for a LAMMPS dump (an extended XYZ file's last frame is read)");
    return read_extxyz(path, request.units, request.diameter);
  }
  if (request.diameter && format != ParticleFormat::lammps_dump)
    throw InvalidArgument(
        "diameter: only for a LAMMPS dump or an extended XYZ file without a radius column (this file has its radii)");
  if (format == ParticleFormat::lammps_data) {
    if (request.timestep) throw InvalidArgument("timestep: a data file has one state");
    return read_lammps_data(path, request.units);
  }
  return read_lammps_dump(path, request.units, request.timestep, request.diameter);
}

}  // namespace granmod::interop
