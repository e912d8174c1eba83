// LAMMPS text dumps: `dump custom` snapshots of particles and `dump local` lists of contacts.
#include <algorithm>
#include <array>
#include <map>
#include <numbers>
#include <set>

#include "granmod/base/errors.hpp"
#include "granmod/interop/lammps.hpp"
#include "lammps_box.hpp"
#include "text_lines.hpp"

namespace granmod::interop {
namespace {

using detail::TextFile;

// One snapshot's place in the file: the ITEM lines read, the rows not yet.
struct Frame {
  long long timestep = 0;
  std::string units;           // ITEM: UNITS, when dump_modify units yes wrote it
  std::size_t units_line = 0;  // 0-based
  std::size_t count = 0;
  std::size_t box_line = 0;  // the ITEM: BOX BOUNDS line
  std::vector<std::string> columns;
  std::size_t first_row = 0;
};

bool starts(const std::string& line, const std::string& prefix) { return line.rfind(prefix, 0) == 0; }

std::vector<std::string> after(const std::string& line, const std::string& prefix) {
  std::vector<std::string> words;
  std::string word;
  for (std::size_t k = prefix.size(); k <= line.size(); ++k) {
    const char c = k < line.size() ? line[k] : ' ';
    if (c == ' ' || c == '\t') {
      if (!word.empty()) words.push_back(word);
      word.clear();
    } else {
      word.push_back(c);
    }
  }
  return words;
}

// `count_item` is "NUMBER OF ATOMS" or "NUMBER OF ENTRIES", `rows_item` "ATOMS" or "ENTRIES".
std::vector<Frame> scan_frames(const TextFile& f, const std::string& count_item, const std::string& rows_item,
                               const std::string& kind) {
  std::vector<Frame> frames;
  std::size_t i = 0;
  auto skip_blank = [&] {
    while (i < f.lines.size() && f.lines[i].find_first_not_of(" \t") == std::string::npos) ++i;
  };
  auto value_line = [&](const std::string& item) -> std::size_t {
    if (i + 1 >= f.lines.size()) f.fail(i, "ITEM: " + item + " without its value");
    return i + 1;
  };
  while (true) {
    skip_blank();
    if (i >= f.lines.size()) break;
    if (!starts(f.lines[i], "ITEM:")) f.fail(i, "expected an 'ITEM:' line (a LAMMPS " + kind + " file in text)");
    Frame frame;
    std::size_t v = 0;
    bool has_timestep = false;
    bool counted = false;
    while (i < f.lines.size() && starts(f.lines[i], "ITEM:")) {
      const std::string& line = f.lines[i];
      if (starts(line, "ITEM: TIMESTEP")) {
        v = value_line("TIMESTEP");
        frame.timestep = f.whole(v, f.lines[v].substr(0, f.lines[v].find_first_of(" \t")), "timestep");
        has_timestep = true;
        i = v + 1;
      } else if (starts(line, "ITEM: UNITS")) {
        v = value_line("UNITS");
        const auto w = f.words(v);
        frame.units = w.empty() ? "" : w[0];
        frame.units_line = v;
        i = v + 1;
      } else if (starts(line, "ITEM: TIME")) {
        i = value_line("TIME") + 1;
      } else if (starts(line, "ITEM: " + count_item)) {
        v = value_line(count_item);
        const long long n = f.whole(v, f.lines[v].substr(0, f.lines[v].find_first_of(" \t")), count_item);
        if (n < 0) f.fail(v, count_item + ": must be >= 0");
        frame.count = static_cast<std::size_t>(n);
        counted = true;
        i = v + 1;
      } else if (starts(line, "ITEM: BOX BOUNDS")) {
        frame.box_line = i;
        if (i + 3 >= f.lines.size()) f.fail(i, "ITEM: BOX BOUNDS without its three lines");
        i += 4;
      } else if (starts(line, "ITEM: " + rows_item)) {
        if (!counted) f.fail(i, "ITEM: " + rows_item + " before ITEM: " + count_item);
        frame.columns = after(line, "ITEM: " + rows_item);
        frame.first_row = i + 1;
        i = frame.first_row + frame.count;
        if (i > f.lines.size()) {
          f.fail(frame.first_row - 1, "the file ends before the " + std::to_string(frame.count) + " rows that " +
                                          count_item + " announced (" +
                                          std::to_string(f.lines.size() - frame.first_row) + " there)");
        }
        break;
      } else if (starts(line, "ITEM: NUMBER OF")) {
        f.fail(i, "'" + line + "': not a " + kind + " file (it has ITEM: " + count_item + ")");
      } else {
        f.fail(i, "unknown item '" + line + "'");
      }
    }
    if (!has_timestep) f.fail(i - 1, "snapshot without ITEM: TIMESTEP");
    if (frame.first_row == 0)
      f.fail(i < f.lines.size() ? i : f.lines.size() - 1, "snapshot without ITEM: " + rows_item);
    frames.push_back(std::move(frame));
  }
  if (frames.empty()) f.fail("empty file (a LAMMPS " + kind + " starts with ITEM: TIMESTEP)");
  return frames;
}

const Frame& choose_frame(const TextFile& f, const std::vector<Frame>& frames, std::optional<long long> timestep) {
  if (!timestep) return frames.back();
  for (const auto& frame : frames) {
    if (frame.timestep == *timestep) return frame;
  }
  f.fail("no snapshot at timestep " + std::to_string(*timestep) + " (the file has " + std::to_string(frames.size()) +
         ", from timestep " + std::to_string(frames.front().timestep) + " to " +
         std::to_string(frames.back().timestep) + ")");
}

detail::Box read_box(const TextFile& f, const Frame& frame, double length) {
  if (frame.box_line == 0)
    f.fail("snapshot at timestep " + std::to_string(frame.timestep) + " without ITEM: BOX BOUNDS");
  const std::size_t at = frame.box_line;
  const auto words = after(f.lines[at], "ITEM: BOX BOUNDS");
  std::vector<std::string> flags;
  bool tilted = false, general = false;
  for (const auto& w : words) {
    if (w == "xy" || w == "xz" || w == "yz") {
      tilted = true;
    } else if (w == "abc" || w == "origin") {
      general = true;
    } else {
      flags.push_back(w);
    }
  }
  if (flags.size() != 3 || flags[0] != "pp" || flags[1] != "pp" || flags[2] != "pp") {
    std::string said;
    for (const auto& w : flags) said += (said.empty() ? "" : " ") + w;
    f.fail(at, "box: granmod's cell is periodic in x, y and z (pp pp pp), the dump says '" + said + "'");
  }
  double v[3][4] = {};
  const std::size_t per_line = general ? 4 : (tilted ? 3 : 2);
  for (int k = 0; k < 3; ++k) {
    const auto w = f.words(at + 1 + k);
    if (w.size() != per_line) {
      f.fail(at + 1 + k, "box: " + std::to_string(per_line) + " numbers expected, got " + std::to_string(w.size()));
    }
    for (std::size_t j = 0; j < per_line; ++j) v[k][j] = f.real(at + 1 + k, w[j], "box bound") * length;
  }
  if (general) {
    return detail::general_box({v[0][0], v[0][1], v[0][2]}, {v[1][0], v[1][1], v[1][2]}, {v[2][0], v[2][1], v[2][2]},
                               {v[0][3], v[1][3], v[2][3]});
  }
  double xy = tilted ? v[0][2] : 0.0, xz = tilted ? v[1][2] : 0.0, yz = tilted ? v[2][2] : 0.0;
  // A tilted box's dump gives the bounds of its bounding box (LAMMPS Howto triclinic).
  const double xlo = v[0][0] - std::min({0.0, xy, xz, xy + xz}), xhi = v[0][1] - std::max({0.0, xy, xz, xy + xz});
  const double ylo = v[1][0] - std::min(0.0, yz), yhi = v[1][1] - std::max(0.0, yz);
  return detail::restricted_box(xlo, xhi, ylo, yhi, v[2][0], v[2][1], xy, xz, yz);
}

int column(const std::vector<std::string>& columns, const std::string& name) {
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (columns[k] == name) return static_cast<int>(k);
  }
  return -1;
}

std::string listed(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : " ") + w;
  return out;
}

}  // namespace

namespace {

// Where a dump's positions are: x y z, xu yu zu (unwrapped), or scaled (xs ys zs, xsu ysu zsu).
struct PositionColumns {
  int index[3] = {-1, -1, -1};
  bool scaled = false;
};

PositionColumns position_columns(const TextFile& f, const std::vector<std::string>& cols, std::size_t header) {
  PositionColumns found;
  for (const auto& names : std::vector<std::array<std::string, 3>>{
           {"x", "y", "z"}, {"xu", "yu", "zu"}, {"xs", "ys", "zs"}, {"xsu", "ysu", "zsu"}}) {
    if (column(cols, names[0]) < 0) continue;
    for (int k = 0; k < 3; ++k) {
      found.index[k] = column(cols, names[k]);
      if (found.index[k] < 0) f.fail(header, "column '" + names[0] + "' without '" + names[k] + "'");
    }
    found.scaled = names[0][1] == 's';
    return found;
  }
  f.fail(header, "no position columns (x y z, xu yu zu, xs ys zs or xsu ysu zsu)");
}

// A dump gives its spheres' sizes in a radius or diameter column (`named`, empty for none), or
// the caller gives one diameter for all: exactly one of the two.
void check_size_columns(const TextFile& f, std::size_t header, const std::vector<std::string>& cols,
                        const std::string& named, const std::optional<double>& given_diameter) {
  if (named.empty() && !given_diameter) {
    f.fail(header, "no 'radius' or 'diameter' column (the columns are: " + listed(cols) +
                       "); give every sphere's diameter (import --diameter D)");
  }
  if (!named.empty() && given_diameter) {
    f.fail(header, "has a '" + named + "' column: a diameter given beside it is refused");
  }
  if (given_diameter && !(*given_diameter > 0 && std::isfinite(*given_diameter))) {
    throw InvalidArgument("diameter: must be > 0, got " + format_number(*given_diameter));
  }
}

}  // namespace

ImportedParticles read_lammps_dump(const std::string& path, UnitsChoice units, std::optional<long long> timestep,
                                   std::optional<double> given_diameter) {
  const TextFile f = TextFile::read(path);
  const auto frames = scan_frames(f, "NUMBER OF ATOMS", "ATOMS", "dump custom");
  const Frame& frame = choose_frame(f, frames, timestep);
  const LammpsUnits style = detail::resolve_units(f, frame.units_line, units, frame.units);
  const UnitScale scale = unit_scale(style);
  const detail::Box box = read_box(f, frame, scale.length);
  const auto& cols = frame.columns;
  const std::size_t header = frame.first_row - 1;

  const int id = column(cols, "id");
  if (id < 0) f.fail(header, "no 'id' column (the columns are: " + listed(cols) + ")");
  const PositionColumns positions = position_columns(f, cols, header);
  const int* position = positions.index;
  const bool scaled = positions.scaled;
  const int radius = column(cols, "radius"), diameter = column(cols, "diameter");
  check_size_columns(f, header, cols, radius >= 0 ? "radius" : diameter >= 0 ? "diameter" : "", given_diameter);
  const int velocity[3] = {column(cols, "vx"), column(cols, "vy"), column(cols, "vz")};
  const int omega[3] = {column(cols, "omegax"), column(cols, "omegay"), column(cols, "omegaz")};
  const int mass = column(cols, "mass"), type = column(cols, "type");
  const bool has_velocity = velocity[0] >= 0 && velocity[1] >= 0 && velocity[2] >= 0;
  const bool has_omega = omega[0] >= 0 && omega[1] >= 0 && omega[2] >= 0;

  ImportedParticles out;
  out.format = "LAMMPS dump";
  out.units = to_string(style);
  out.timestep = frame.timestep;
  out.has_velocities = has_velocity;
  out.has_angular_velocities = has_omega;
  auto& p = out.particles;
  p.resize(frame.count);
  std::map<std::uint64_t, std::size_t> line_of;
  std::set<long long> types;
  for (std::size_t k = 0; k < frame.count; ++k) {
    const std::size_t line = frame.first_row + k;
    const auto w = f.words(line);
    if (w.size() != cols.size()) {
      f.fail(line, std::to_string(w.size()) + " values for " + std::to_string(cols.size()) + " columns");
    }
    const long long given = f.whole(line, w[id], "id");
    if (given < 1) f.fail(line, "id: must be >= 1, got " + w[id]);
    p.id[k] = static_cast<std::uint64_t>(given);
    if (const auto [it, fresh] = line_of.emplace(p.id[k], line); !fresh) {
      f.fail(line, "id " + w[id] + " given twice (first on line " + std::to_string(it->second + 1) + ")");
    }
    dem::Vec3 x{};
    for (int d = 0; d < 3; ++d) x[d] = f.real(line, w[position[d]], cols[position[d]]);
    p.position[k] = scaled ? box.lattice * x + box.origin : scale.length * x;
    const double r = given_diameter ? *given_diameter / 2
                     : radius >= 0  ? f.real(line, w[radius], "radius")
                                    : f.real(line, w[diameter], "diameter") / 2;
    if (!(r > 0))
      f.fail(line, (radius >= 0 ? "radius" : "diameter") + std::string(": must be > 0, got ") +
                       w[radius >= 0 ? radius : diameter]);
    p.radius[k] = r * scale.length;
    if (has_velocity) {
      for (int d = 0; d < 3; ++d) p.velocity[k][d] = f.real(line, w[velocity[d]], cols[velocity[d]]) * scale.velocity;
    }
    if (has_omega) {
      for (int d = 0; d < 3; ++d) {
        p.angular_velocity[k][d] = f.real(line, w[omega[d]], cols[omega[d]]) * scale.angular_velocity;
      }
    }
    if (mass >= 0) {
      const double m = f.real(line, w[mass], "mass") * scale.mass;
      if (!(m > 0)) f.fail(line, "mass: must be > 0, got " + w[mass]);
      out.density.push_back(m / (4.0 / 3.0 * std::numbers::pi * p.radius[k] * p.radius[k] * p.radius[k]));
    }
    if (type >= 0) types.insert(f.whole(line, w[type], "type"));
  }
  out.atom_types = types.size();
  return detail::finish_import(f, std::move(out), box);
}

ImportedContacts read_lammps_contacts(const std::string& path, const std::vector<std::string>& columns,
                                      UnitsChoice units, std::optional<long long> timestep) {
  const TextFile f = TextFile::read(path);
  const auto frames = scan_frames(f, "NUMBER OF ENTRIES", "ENTRIES", "dump local");
  const Frame& frame = choose_frame(f, frames, timestep);
  const UnitScale scale = unit_scale(detail::resolve_units(f, frame.units_line, units, frame.units));
  const std::size_t header = frame.first_row - 1;
  const auto& cols = frame.columns;
  std::vector<int> role;  // patom1 patom2 [force p1 p2 p3]
  if (columns.empty()) {
    const int first = !cols.empty() && cols[0] == "index" ? 1 : 0;
    const std::size_t rest = cols.size() - static_cast<std::size_t>(first);
    if (rest != 2 && rest != 6) {
      f.fail(header, "the columns '" + listed(cols) +
                         "' are not 2 (patom1 patom2) or 6 (patom1 patom2 force p1 p2 p3): name them with "
                         "--contact-columns");
    }
    for (std::size_t k = 0; k < rest; ++k) role.push_back(first + static_cast<int>(k));
  } else {
    if (columns.size() != 2 && columns.size() != 6) {
      throw InvalidArgument("--contact-columns: 2 names (patom1 patom2) or 6 (patom1 patom2 force p1 p2 p3), got " +
                            std::to_string(columns.size()));
    }
    for (const auto& name : columns) {
      const int at = column(cols, name);
      if (at < 0) f.fail(header, "no column '" + name + "' (the columns are: " + listed(cols) + ")");
      role.push_back(at);
    }
  }
  ImportedContacts out;
  out.path = path;
  out.timestep = frame.timestep;
  out.has_forces = role.size() == 6;
  for (const int r : role) out.columns.push_back(cols[static_cast<std::size_t>(r)]);
  for (std::size_t k = 0; k < frame.count; ++k) {
    const std::size_t line = frame.first_row + k;
    const auto w = f.words(line);
    if (w.size() != cols.size()) {
      f.fail(line, std::to_string(w.size()) + " values for " + std::to_string(cols.size()) + " columns");
    }
    ImportedContact c{};
    const long long a = f.whole(line, w[role[0]], "patom1"), b = f.whole(line, w[role[1]], "patom2");
    if (a < 1 || b < 1) f.fail(line, "atom ids must be >= 1");
    if (a == b) f.fail(line, "a contact of atom " + w[role[0]] + " with itself");
    c.first_id = static_cast<std::uint64_t>(a);
    c.second_id = static_cast<std::uint64_t>(b);
    c.line = line + 1;
    if (out.has_forces) {
      c.normal_force = f.real(line, w[role[2]], "force") * scale.force;
      c.tangential_on_first =
          dem::Vec3{f.real(line, w[role[3]], "p1") * scale.force, f.real(line, w[role[4]], "p2") * scale.force,
                    f.real(line, w[role[5]], "p3") * scale.force};
    }
    out.contacts.push_back(c);
  }
  return out;
}

}  // namespace granmod::interop
