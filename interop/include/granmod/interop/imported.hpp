#pragma once
// What a reader of another code's files returns: particles and a periodic cell in SI, and
// (from a contact dump) the contacts with the forces that code measured.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "granmod/dem/cell.hpp"
#include "granmod/dem/scene.hpp"

namespace granmod::interop {

/// LAMMPS unit styles a granular run may use (`units` command); lj, real, metal and electron
/// have no granular meaning granmod could convert.
enum class LammpsUnits { si, cgs, micro, nano };

/// Factors that take a LAMMPS quantity in `units` to SI.
struct UnitScale {
  double length;            // m
  double velocity;          // m/s
  double angular_velocity;  // rad/s
  double mass;              // kg
  double density;           // kg/m^3
  double force;             // N
};
UnitScale unit_scale(LammpsUnits units);
/// "si", "cgs", "micro" or "nano"; anything else throws granmod::InvalidArgument naming `where`
/// and listing them.
LammpsUnits parse_lammps_units(const std::string& name, const std::string& where);
std::string to_string(LammpsUnits units);

/// The unit style to convert from: what the user says, else what the file says (a data file's
/// title "units = si", a dump's ITEM: UNITS), else si. A user's style that contradicts the
/// file's is an error.
struct UnitsChoice {
  std::optional<LammpsUnits> given;
};

/// Particles and cell as read, in SI: positions relative to the cell's origin and wrapped into
/// it, the file's own particle ids kept.
struct ImportedParticles {
  dem::Cell cell = dem::Cell::cube(1.0);
  dem::Particles particles;
  std::vector<double> density;  // kg/m^3 per particle where the file gives density or mass; else empty
  std::string format;           // "LAMMPS data file", "LAMMPS dump", "text table"
  std::string units = "si";     // the unit style the numbers were converted from
  std::optional<long long> timestep;
  bool has_velocities = false;
  bool has_angular_velocities = false;
  std::size_t atom_types = 0;  // distinct types in the file (0: the format has none)
};

/// One contact of a LAMMPS `dump local` (compute property/local patom1 patom2, and optionally
/// compute pair/local force p1 p2 p3).
struct ImportedContact {
  std::uint64_t first_id;
  std::uint64_t second_id;
  std::optional<double> normal_force;            // N, the `force` column (normal, compression positive)
  std::optional<dem::Vec3> tangential_on_first;  // N, p1 p2 p3: the tangential force on first by second
  std::size_t line;                              // 1-based, for messages
};

struct ImportedContacts {
  std::string path;
  std::vector<ImportedContact> contacts;
  bool has_forces = false;
  std::optional<long long> timestep;
  std::vector<std::string> columns;  // the dump's columns used, in role order
};

}  // namespace granmod::interop
