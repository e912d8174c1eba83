#include "lammps_box.hpp"

#include <algorithm>
#include <cmath>

#include "granmod/base/errors.hpp"
#include "granmod/interop/lammps.hpp"

namespace granmod::interop {

UnitScale unit_scale(LammpsUnits units) {
  // LAMMPS `units` (3d): cgs g, cm, s; micro pg, um, us; nano ag, nm, ns.
  switch (units) {
    case LammpsUnits::si:
      return {1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
    case LammpsUnits::cgs:
      return {1e-2, 1e-2, 1.0, 1e-3, 1e3, 1e-5};
    case LammpsUnits::micro:
      return {1e-6, 1.0, 1e6, 1e-15, 1e3, 1e-9};
    case LammpsUnits::nano:
      return {1e-9, 1.0, 1e9, 1e-21, 1e6, 1e-12};
  }
  throw InvalidArgument("unknown unit style");
}

LammpsUnits parse_lammps_units(const std::string& name, const std::string& where) {
  if (name == "si") return LammpsUnits::si;
  if (name == "cgs") return LammpsUnits::cgs;
  if (name == "micro") return LammpsUnits::micro;
  if (name == "nano") return LammpsUnits::nano;
  throw InvalidArgument(where + ": unit style '" + name +
                        "' is not one granmod converts (si, cgs, micro or nano; lj, real, metal and electron "
                        "have no granular meaning here: write the packing in si)");
}

std::string to_string(LammpsUnits units) {
  switch (units) {
    case LammpsUnits::si:
      return "si";
    case LammpsUnits::cgs:
      return "cgs";
    case LammpsUnits::micro:
      return "micro";
    case LammpsUnits::nano:
      return "nano";
  }
  return "?";
}

}  // namespace granmod::interop

namespace granmod::interop::detail {

Box restricted_box(double xlo, double xhi, double ylo, double yhi, double zlo, double zhi, double xy, double xz,
                   double yz) {
  Box box{};
  box.lattice.m[0][0] = xhi - xlo;
  box.lattice.m[0][1] = xy;
  box.lattice.m[1][1] = yhi - ylo;
  box.lattice.m[0][2] = xz;
  box.lattice.m[1][2] = yz;
  box.lattice.m[2][2] = zhi - zlo;
  box.origin = {xlo, ylo, zlo};
  return box;
}

Box general_box(const dem::Vec3& a, const dem::Vec3& b, const dem::Vec3& c, const dem::Vec3& origin) {
  Box box{};
  for (int k = 0; k < 3; ++k) {
    box.lattice.m[k][0] = a[k];
    box.lattice.m[k][1] = b[k];
    box.lattice.m[k][2] = c[k];
  }
  box.origin = origin;
  return box;
}

LammpsUnits resolve_units(const TextFile& file, std::size_t line_index, const UnitsChoice& choice,
                          const std::string& file_says) {
  std::optional<LammpsUnits> from_file;
  if (!file_says.empty()) {
    try {
      from_file = parse_lammps_units(file_says, "units");
    } catch (const InvalidArgument& error) {
      file.fail(line_index, error.what());
    }
  }
  if (choice.given && from_file && *choice.given != *from_file) {
    file.fail(line_index,
              "the file says units " + to_string(*from_file) + ", --units says " + to_string(*choice.given));
  }
  if (choice.given) return *choice.given;
  return from_file.value_or(LammpsUnits::si);
}

ImportedParticles finish_import(const TextFile& file, ImportedParticles imported, const Box& box) {
  const double volume = determinant(box.lattice);
  if (!(volume > 0) || !std::isfinite(volume)) {
    file.fail("box: its volume must be positive and finite, got " + format_number(volume) + " m^3");
  }
  imported.cell = dem::Cell(box.lattice);
  auto& p = imported.particles;
  if (p.size() == 0) file.fail("no particles");
  double largest_diameter = 0.0;
  for (double r : p.radius) largest_diameter = std::max(largest_diameter, 2 * r);
  const dem::Vec3 faces = imported.cell.face_distances();
  const double thinnest = std::min({faces.x, faces.y, faces.z});
  if (thinnest < 2 * largest_diameter) {
    file.fail("box: " + format_number(thinnest) + " m across, thinner than two diameters of its largest particle (" +
              format_number(2 * largest_diameter) + " m): a periodic packing needs more");
  }
  // Positions already inside the cell are kept to the bit (a round trip through a file is exact).
  for (auto& x : p.position) {
    const dem::Vec3 shifted = x - box.origin;
    const dem::Vec3 s = imported.cell.to_fractional(shifted);
    const bool inside = s.x >= 0 && s.x < 1 && s.y >= 0 && s.y < 1 && s.z >= 0 && s.z < 1;
    x = inside ? shifted : imported.cell.wrap(shifted);
  }
  return imported;
}

}  // namespace granmod::interop::detail
