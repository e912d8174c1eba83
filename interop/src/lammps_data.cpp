// LAMMPS data files (read_data / write_data format), atom_style sphere.
#include <algorithm>
#include <array>
#include <cctype>
#include <map>
#include <numbers>
#include <set>

#include "granmod/interop/lammps.hpp"
#include "lammps_box.hpp"
#include "text_lines.hpp"

namespace granmod::interop {
namespace {

using detail::TextFile;

const std::set<std::string>& known_sections() {
  static const std::set<std::string> names{"Atoms",
                                           "Velocities",
                                           "Masses",
                                           "Ellipsoids",
                                           "Lines",
                                           "Triangles",
                                           "Bodies",
                                           "Bonds",
                                           "Angles",
                                           "Dihedrals",
                                           "Impropers",
                                           "Pair Coeffs",
                                           "PairIJ Coeffs",
                                           "Bond Coeffs",
                                           "Angle Coeffs",
                                           "Dihedral Coeffs",
                                           "Improper Coeffs",
                                           "BondBond Coeffs",
                                           "BondAngle Coeffs",
                                           "MiddleBondTorsion Coeffs",
                                           "AngleAngle Coeffs",
                                           "EndBondTorsion Coeffs",
                                           "AngleTorsion Coeffs",
                                           "AngleAngleTorsion Coeffs",
                                           "BondBond13 Coeffs",
                                           "Atom Type Labels",
                                           "Bond Type Labels",
                                           "Angle Type Labels",
                                           "Dihedral Type Labels",
                                           "Improper Type Labels"};
  return names;
}

std::string joined(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : " ") + w;
  return out;
}

// Newer LAMMPS writes "..., units = si" in a data file's title line.
std::string units_in_title(const std::string& title) {
  const auto at = title.find("units");
  if (at == std::string::npos) return {};
  auto k = title.find_first_not_of(" \t", at + 5);
  if (k == std::string::npos || title[k] != '=') return {};
  k = title.find_first_not_of(" \t", k + 1);
  if (k == std::string::npos) return {};
  std::string style;
  while (k < title.size() && std::isalpha(static_cast<unsigned char>(title[k]))) style.push_back(title[k++]);
  return style;
}

struct Header {
  long long atoms = -1;
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0, zlo = 0, zhi = 0, xy = 0, xz = 0, yz = 0;
  bool x = false, y = false, z = false;
  bool general = false;
  dem::Vec3 a{}, b{}, c{}, origin{};
  int general_parts = 0;
};

// Header lines: counts and the box, up to the first section.
std::size_t read_header(const TextFile& f, Header& h) {
  std::size_t i = 1;
  for (; i < f.lines.size(); ++i) {
    const auto w = f.words(i);
    if (w.empty()) continue;
    if (!detail::is_number(w[0])) break;  // a section
    const std::string tail = joined({w.begin() + 1, w.end()});
    auto number = [&](std::size_t k, const std::string& field) { return f.real(i, w[k], field); };
    if (tail == "atoms") {
      h.atoms = f.whole(i, w[0], "atoms");
      if (h.atoms < 1) f.fail(i, "atoms: must be >= 1, got " + w[0]);
    } else if (w.size() == 4 && w[2] == "xlo" && w[3] == "xhi") {
      h.xlo = number(0, "xlo"), h.xhi = number(1, "xhi"), h.x = true;
    } else if (w.size() == 4 && w[2] == "ylo" && w[3] == "yhi") {
      h.ylo = number(0, "ylo"), h.yhi = number(1, "yhi"), h.y = true;
    } else if (w.size() == 4 && w[2] == "zlo" && w[3] == "zhi") {
      h.zlo = number(0, "zlo"), h.zhi = number(1, "zhi"), h.z = true;
    } else if (w.size() == 6 && tail.ends_with("xy xz yz")) {
      h.xy = number(0, "xy"), h.xz = number(1, "xz"), h.yz = number(2, "yz");
    } else if (w.size() == 4 && (w[3] == "avec" || w[3] == "bvec" || w[3] == "cvec")) {
      dem::Vec3& v = w[3] == "avec" ? h.a : (w[3] == "bvec" ? h.b : h.c);
      v = {number(0, w[3]), number(1, w[3]), number(2, w[3])};
      h.general = true, ++h.general_parts;
    } else if (w.size() == 5 && w[3] == "abc" && w[4] == "origin") {
      h.origin = {number(0, "origin"), number(1, "origin"), number(2, "origin")};
      h.general = true, ++h.general_parts;
    } else if (tail == "ellipsoids" || tail == "lines" || tail == "triangles" || tail == "bodies") {
      if (f.whole(i, w[0], tail) != 0) f.fail(i, tail + ": granmod reads spheres only");
    } else if (tail == "bonds" || tail == "angles" || tail == "dihedrals" || tail == "impropers" ||
               tail == "atom types" || tail.ends_with(" types") || tail.starts_with("extra ")) {
      f.whole(i, w[0], tail);  // topology granmod has no use for: its sections are skipped
    } else {
      f.fail(i, "unknown header line '" + f.lines[i] + "'");
    }
  }
  if (h.atoms < 0) f.fail("no 'N atoms' line in the header");
  if (h.general) {
    if (h.general_parts != 4) f.fail("general triclinic box: avec, bvec, cvec and abc origin are all needed");
  } else if (!(h.x && h.y && h.z)) {
    f.fail("the header lacks one of the xlo xhi, ylo yhi, zlo zhi lines");
  }
  return i;
}

struct AtomRow {
  std::uint64_t id;
  long long type;
  double diameter, density;
  dem::Vec3 x;
};

void check_atom_style(const TextFile& f, std::size_t line) {
  const std::string style = f.comment(line);
  if (style.empty()) return;
  const std::string first = style.substr(0, style.find_first_of(" \t"));
  if (first != "sphere" && first != "granular") {
    f.fail(line, "Atoms: atom style '" + style +
                     "' is not one granmod reads (sphere, or LIGGGHTS' granular: id type diameter density x y z)");
  }
}

// One row of Atoms (atom_style sphere: id type diameter density x y z [ix iy iz]), in SI.
AtomRow read_atom_row(const TextFile& f, std::size_t line, const UnitScale& scale) {
  const auto r = f.words(line);
  if (r.size() != 7 && r.size() != 10) {
    f.fail(line, "Atoms: " + std::to_string(r.size()) +
                     " columns; atom_style sphere has 7 or 10 (id type diameter density x y z [ix iy iz])");
  }
  AtomRow a{};
  const long long id = f.whole(line, r[0], "atom id");
  if (id < 1) f.fail(line, "atom id: must be >= 1, got " + r[0]);
  a.id = static_cast<std::uint64_t>(id);
  a.type = f.whole(line, r[1], "atom type");
  a.diameter = f.real(line, r[2], "diameter") * scale.length;
  if (!(a.diameter > 0)) f.fail(line, "diameter: must be > 0 (granmod's particles are spheres), got " + r[2]);
  a.density = f.real(line, r[3], "density") * scale.density;
  if (!(a.density > 0)) f.fail(line, "density: must be > 0, got " + r[3]);
  a.x = {f.real(line, r[4], "x") * scale.length, f.real(line, r[5], "y") * scale.length,
         f.real(line, r[6], "z") * scale.length};
  if (r.size() == 10) {
    for (int k = 7; k < 10; ++k) f.whole(line, r[k], "image flag");
  }
  return a;
}

struct VelocityRow {
  std::size_t line;
  long long id;
  std::array<double, 6> v;
};

// One row of Velocities (id vx vy vz wx wy wz), in the file's units.
VelocityRow read_velocity_row(const TextFile& f, std::size_t line) {
  const auto r = f.words(line);
  if (r.size() != 7) {
    f.fail(line,
           "Velocities: " + std::to_string(r.size()) + " columns; atom_style sphere has 7 (id vx vy vz wx wy wz)");
  }
  VelocityRow row{line, f.whole(line, r[0], "atom id"), {}};
  for (int k = 0; k < 6; ++k) row.v[k] = f.real(line, r[k + 1], k < 3 ? "velocity" : "angular velocity");
  return row;
}

// The Velocities rows onto the particles of Atoms (matched by id, each once, every atom given).
void set_velocities(const TextFile& f, std::size_t section, const std::vector<VelocityRow>& velocity,
                    const std::map<std::uint64_t, std::size_t>& index_of, const UnitScale& scale, dem::Particles& p) {
  if (velocity.size() != p.size()) {
    f.fail(section,
           "Velocities: " + std::to_string(velocity.size()) + " rows for " + std::to_string(p.size()) + " atoms");
  }
  std::vector<bool> seen(p.size(), false);
  for (const auto& row : velocity) {
    const auto it = row.id < 1 ? index_of.end() : index_of.find(static_cast<std::uint64_t>(row.id));
    if (it == index_of.end()) f.fail(row.line, "Velocities: atom id " + std::to_string(row.id) + " is not in Atoms");
    if (seen[it->second]) f.fail(row.line, "Velocities: atom id " + std::to_string(row.id) + " given twice");
    seen[it->second] = true;
    const auto& v = row.v;
    p.velocity[it->second] = {v[0] * scale.velocity, v[1] * scale.velocity, v[2] * scale.velocity};
    p.angular_velocity[it->second] = {v[3] * scale.angular_velocity, v[4] * scale.angular_velocity,
                                      v[5] * scale.angular_velocity};
  }
}

}  // namespace

namespace {

// The header's box in m: LAMMPS's general triclinic (a, b, c, origin) or restricted one.
detail::Box header_box(const Header& h, double length) {
  return h.general
             ? detail::general_box(length * h.a, length * h.b, length * h.c, length * h.origin)
             : detail::restricted_box(length * h.xlo, length * h.xhi, length * h.ylo, length * h.yhi, length * h.zlo,
                                      length * h.zhi, length * h.xy, length * h.xz, length * h.yz);
}

}  // namespace

ImportedParticles read_lammps_data(const std::string& path, UnitsChoice units) {
  const TextFile f = TextFile::read(path);
  if (f.lines.empty()) f.fail("empty file (a LAMMPS data file starts with a title line)");
  const std::string file_units = units_in_title(f.lines[0]);
  const LammpsUnits style = detail::resolve_units(f, 0, units, file_units);
  const UnitScale scale = unit_scale(style);

  Header h;
  std::size_t i = read_header(f, h);
  std::vector<AtomRow> atoms;
  std::map<std::uint64_t, std::size_t> index_of;  // id -> row
  std::map<std::uint64_t, std::size_t> line_of;
  std::vector<VelocityRow> velocity;
  bool atoms_seen = false, velocities_seen = false;
  std::size_t velocity_section = 0;
  while (i < f.lines.size()) {
    const auto w = f.words(i);
    if (w.empty()) {
      ++i;
      continue;
    }
    const std::string name = joined(w);
    if (!known_sections().count(name)) f.fail(i, "unknown section '" + name + "'");
    const std::size_t section = i;
    std::vector<std::size_t> rows;
    for (++i; i < f.lines.size(); ++i) {
      const auto r = f.words(i);
      if (r.empty()) continue;
      if (!detail::is_number(r[0])) break;
      rows.push_back(i);
    }
    if (name == "Atoms") {
      if (atoms_seen) f.fail(section, "a second Atoms section");
      atoms_seen = true;
      check_atom_style(f, section);
      if (static_cast<long long>(rows.size()) != h.atoms) {
        f.fail(section, "Atoms: " + std::to_string(rows.size()) + " rows, the header says " + std::to_string(h.atoms) +
                            " atoms");
      }
      for (const std::size_t line : rows) {
        const AtomRow a = read_atom_row(f, line, scale);
        if (!index_of.emplace(a.id, atoms.size()).second) {
          f.fail(line, "atom id " + std::to_string(a.id) + " given twice (first on line " +
                           std::to_string(line_of[a.id] + 1) + ")");
        }
        line_of[a.id] = line;
        atoms.push_back(a);
      }
    } else if (name == "Velocities") {
      if (velocities_seen) f.fail(section, "a second Velocities section");
      velocities_seen = true;
      velocity_section = section;
      for (const std::size_t line : rows) {
        velocity.push_back(read_velocity_row(f, line));
      }
    }
  }
  if (!atoms_seen) f.fail("no Atoms section");

  ImportedParticles out;
  out.format = "LAMMPS data file";
  out.units = to_string(style);
  auto& p = out.particles;
  p.resize(atoms.size());
  std::set<long long> types;
  for (std::size_t k = 0; k < atoms.size(); ++k) {
    p.id[k] = atoms[k].id;
    p.radius[k] = atoms[k].diameter / 2;
    p.position[k] = atoms[k].x;
    out.density.push_back(atoms[k].density);
    types.insert(atoms[k].type);
  }
  out.atom_types = types.size();
  if (velocities_seen) {
    set_velocities(f, velocity_section, velocity, index_of, scale, p);
    out.has_velocities = out.has_angular_velocities = true;
  }
  return detail::finish_import(f, std::move(out), header_box(h, scale.length));
}

}  // namespace granmod::interop
