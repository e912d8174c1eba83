#pragma once
// Readers of what LAMMPS (and LIGGGHTS, which writes the same formats) writes: data files,
// `dump custom` snapshots and `dump local` contact lists. Every error is a
// granmod::InvalidArgument "FILE:LINE: field: what", thrown before anything is returned.
#include <optional>
#include <string>
#include <vector>

#include "granmod/interop/imported.hpp"

namespace granmod::interop {

/// A data file of atom_style sphere (`id type diameter density x y z [ix iy iz]`, LIGGGHTS'
/// granular the same), orthogonal, restricted triclinic (xy xz yz) or general triclinic box
/// (avec bvec cvec, abc origin). Velocities (`id vx vy vz wx wy wz`) are read when present;
/// other sections are skipped.
ImportedParticles read_lammps_data(const std::string& path, UnitsChoice units = {});

/// A `dump custom` file (text): `id`, a position (x y z, xu yu zu, xs ys zs or xsu ysu zsu),
/// `radius` or `diameter`, and where present vx vy vz, omegax omegay omegaz and mass. The
/// snapshot at `timestep`, or the last one. The box must be periodic (pp) in x, y and z.
/// `diameter` (> 0, in the file's length unit) is every sphere's for a dump without a radius
/// or diameter column (`dump atom`, or custom without one); refused for a dump that has one.
ImportedParticles read_lammps_dump(const std::string& path, UnitsChoice units = {},
                                   std::optional<long long> timestep = std::nullopt,
                                   std::optional<double> diameter = std::nullopt);

/// A `dump local` file of contacts. `columns` names the dump's columns in role order: patom1,
/// patom2 and optionally force, p1, p2, p3 (2 or 6 names). Empty: by position, after an
/// `index` column if there is one: 2 columns are the ids, 6 the ids and then force p1 p2 p3.
/// The snapshot at `timestep`, or the last one.
ImportedContacts read_lammps_contacts(const std::string& path, const std::vector<std::string>& columns = {},
                                      UnitsChoice units = {}, std::optional<long long> timestep = std::nullopt);

}  // namespace granmod::interop
