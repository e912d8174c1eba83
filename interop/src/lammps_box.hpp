#pragma once
// LAMMPS's boxes as granmod cells, the unit styles, and the checks every reader of particles
// shares (private to the readers).
#include <string>
#include <vector>

#include "granmod/interop/imported.hpp"
#include "text_lines.hpp"

namespace granmod::interop::detail {

/// A periodic box: the lattice vectors (columns) and the corner the cell starts from.
struct Box {
  dem::Mat3 lattice;
  dem::Vec3 origin;
};

/// Restricted triclinic (LAMMPS's own frame): a = (lx, 0, 0), b = (xy, ly, 0), c = (xz, yz, lz).
Box restricted_box(double xlo, double xhi, double ylo, double yhi, double zlo, double zhi, double xy, double xz,
                   double yz);
/// General triclinic: the edge vectors and the origin as given.
Box general_box(const dem::Vec3& a, const dem::Vec3& b, const dem::Vec3& c, const dem::Vec3& origin);

/// The unit style to convert from (the user's, else the file's, else si); `file_says` empty
/// when the file says nothing. Fails on a contradiction or a style granmod cannot convert.
LammpsUnits resolve_units(const TextFile& file, std::size_t line_index, const UnitsChoice& choice,
                          const std::string& file_says);

/// Wraps the positions into the cell (origin at 0; those inside kept as they are), checks that the box is at least two
/// diameters across, and returns the finished import.
ImportedParticles finish_import(const TextFile& file, ImportedParticles imported, const Box& box);

}  // namespace granmod::interop::detail
