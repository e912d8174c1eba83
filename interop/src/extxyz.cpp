#include "granmod/interop/extxyz.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "granmod/base/errors.hpp"
#include "lammps_box.hpp"
#include "text_lines.hpp"

namespace granmod::interop {
namespace {

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

// The comment line's key=value pairs (keys lower-cased), values unquoted; a bare key is "T".
std::map<std::string, std::string> comment_pairs(const detail::TextFile& f, std::size_t line) {
  std::map<std::string, std::string> pairs;
  const std::string& text = f.lines[line];
  std::size_t at = 0;
  auto skip_blanks = [&] {
    while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) ++at;
  };
  for (skip_blanks(); at < text.size(); skip_blanks()) {
    const std::size_t start = at;
    while (at < text.size() && text[at] != '=' && !std::isspace(static_cast<unsigned char>(text[at]))) ++at;
    const std::string key = lower(text.substr(start, at - start));
    if (at >= text.size() || text[at] != '=') {
      pairs[key] = "T";
      continue;
    }
    ++at;  // '='
    std::string value;
    if (at < text.size() && (text[at] == '"' || text[at] == '\'')) {
      const char quote = text[at++];
      const auto end = text.find(quote, at);
      if (end == std::string::npos) f.fail(line, "the value of " + key + " has no closing quote");
      value = text.substr(at, end - at);
      at = end + 1;
    } else {
      const std::size_t begin = at;
      while (at < text.size() && !std::isspace(static_cast<unsigned char>(text[at]))) ++at;
      value = text.substr(begin, at - begin);
    }
    pairs[key] = value;
  }
  return pairs;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  return parts;
}

std::vector<std::string> blank_separated(const std::string& text) {
  std::vector<std::string> words;
  std::istringstream in(text);
  for (std::string word; in >> word;) words.push_back(word);
  return words;
}

// Where each named column starts (Properties=name:type:count:...), and the line's word count.
struct Columns {
  std::map<std::string, std::pair<std::size_t, std::size_t>> at;  // lower-cased name: first word, count
  std::size_t words = 0;
  std::optional<std::size_t> find(std::initializer_list<const char*> names, std::size_t count) const {
    for (const char* name : names) {
      if (const auto it = at.find(name); it != at.end() && it->second.second == count) return it->second.first;
    }
    return std::nullopt;
  }
};

Columns property_columns(const detail::TextFile& f, std::size_t line, const std::string& properties) {
  const auto parts = split(properties, ':');
  if (parts.size() % 3 != 0 || parts.empty()) {
    f.fail(line, "Properties: name:type:count triples expected, got '" + properties + "'");
  }
  Columns columns;
  for (std::size_t k = 0; k < parts.size(); k += 3) {
    const std::string& type = parts[k + 1];
    if (type != "S" && type != "R" && type != "I" && type != "L") {
      f.fail(line, "Properties: the type of '" + parts[k] + "' is '" + type + "', not S, R, I or L");
    }
    const long long count = detail::is_number(parts[k + 2]) ? f.whole(line, parts[k + 2], "Properties count") : 0;
    if (count < 1 || count > 9) f.fail(line, "Properties: the count of '" + parts[k] + "' must be in [1, 9]");
    columns.at[lower(parts[k])] = {columns.words, static_cast<std::size_t>(count)};
    columns.words += static_cast<std::size_t>(count);
  }
  return columns;
}

// The last frame: frames are a count line, a comment line, count lines.
struct XyzFrame {
  std::size_t first_line;  // its count line
  std::size_t particles;
};

XyzFrame last_frame(const detail::TextFile& f) {
  std::optional<XyzFrame> last;
  std::size_t i = 0;
  while (i < f.lines.size()) {
    const auto w = blank_separated(f.lines[i]);
    if (w.empty()) {
      ++i;
      continue;
    }
    if (w.size() != 1 || !detail::is_number(w[0])) f.fail(i, "a frame starts with its particle count");
    const long long n = f.whole(i, w[0], "particle count");
    if (n < 1) f.fail(i, "the particle count must be at least 1");
    if (i + 2 + static_cast<std::size_t>(n) > f.lines.size()) {  // the comment line, then n particles
      f.fail(i, "the frame announces " + w[0] + " particles; the file ends after " +
                    std::to_string(f.lines.size() > i + 2 ? f.lines.size() - i - 2 : 0));
    }
    last = XyzFrame{i, static_cast<std::size_t>(n)};
    i += 2 + last->particles;
  }
  if (!last) f.fail("no frame: an extended XYZ file starts with a particle count");
  return *last;
}

detail::Box frame_box(const detail::TextFile& f, std::size_t line, const std::map<std::string, std::string>& pairs,
                      double length) {
  const auto lattice = pairs.find("lattice");
  if (lattice == pairs.end())
    f.fail(line, "no Lattice=\"ax ay az bx by bz cx cy cz\": granmod needs the periodic cell");
  if (const auto pbc = pairs.find("pbc"); pbc != pairs.end()) {
    // "T T T" as ASE writes it; "True", "1" as others do.
    const auto flags = blank_separated(lower(pbc->second));
    const bool periodic = flags.size() == 3 && std::all_of(flags.begin(), flags.end(), [](const std::string& flag) {
                            return flag == "t" || flag == "true" || flag == "1";
                          });
    if (!periodic)
      f.fail(line, "pbc=\"" + pbc->second + "\": granmod's cells are periodic in all three directions (pbc=\"T T T\")");
  }
  const auto numbers = blank_separated(lattice->second);
  if (numbers.size() != 9) f.fail(line, "Lattice: 9 numbers (a, b, c as rows), got " + std::to_string(numbers.size()));
  dem::Vec3 vectors[3], origin{};
  for (int v = 0; v < 3; ++v) {
    vectors[v] =
        length * dem::Vec3{f.real(line, numbers[3 * v], "Lattice"), f.real(line, numbers[3 * v + 1], "Lattice"),
                           f.real(line, numbers[3 * v + 2], "Lattice")};
  }
  if (const auto o = pairs.find("origin"); o != pairs.end()) {
    const auto words = blank_separated(o->second);
    if (words.size() != 3) f.fail(line, "Origin: 3 numbers, got " + std::to_string(words.size()));
    origin = length * dem::Vec3{f.real(line, words[0], "Origin"), f.real(line, words[1], "Origin"),
                                f.real(line, words[2], "Origin")};
  }
  return detail::general_box(vectors[0], vectors[1], vectors[2], origin);
}

}  // namespace

std::string extxyz_text(const dem::Scene& scene, const std::vector<int>& coordination) {
  const auto& p = scene.particles;
  const dem::Mat3& h = scene.cell.lattice();
  // format_number: the shortest text that reads back as the same double.
  std::string out = std::to_string(p.size()) + "\nLattice=\"";
  for (int v = 0; v < 3; ++v)
    for (int k = 0; k < 3; ++k) out += format_number(h.m[k][v]) + (v == 2 && k == 2 ? "\"" : " ");
  out += " Properties=species:S:1:pos:R:3:radius:R:1:id:I:1:velo:R:3:angular_velocity:R:3";
  if (!coordination.empty()) out += ":coordination:I:1";
  out += " Origin=\"0 0 0\" pbc=\"T T T\" units=si shear_modulus=" +
         format_number(scene.material.elastic.shear_modulus()) +
         " poisson=" + format_number(scene.material.elastic.poisson_ratio()) +
         " density=" + format_number(scene.material.density) + " friction=" + format_number(scene.contact.friction) +
         "\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const dem::Vec3 &x = p.position[i], &v = p.velocity[i], &w = p.angular_velocity[i];
    out += "X " + format_number(x.x) + " " + format_number(x.y) + " " + format_number(x.z) + " " +
           format_number(p.radius[i]) + " " + std::to_string(p.id[i]) + " " + format_number(v.x) + " " +
           format_number(v.y) + " " + format_number(v.z) + " " + format_number(w.x) + " " + format_number(w.y) + " " +
           format_number(w.z);
    if (!coordination.empty()) out += " " + std::to_string(coordination[i]);
    out += "\n";
  }
  return out;
}

std::string extxyz_text(const dem::Scene& scene, const dem::MeasuredScene& state) {
  std::unordered_map<std::uint64_t, int> contacts_of_id;
  for (const auto& c : state.contacts) {
    ++contacts_of_id[state.scene.particles.id[c.first]];
    ++contacts_of_id[state.scene.particles.id[c.second]];
  }
  std::vector<int> coordination;
  for (const std::uint64_t id : scene.particles.id) coordination.push_back(contacts_of_id[id]);
  return extxyz_text(scene, coordination);
}

ImportedParticles read_extxyz(const std::string& path, const UnitsChoice& units,
                              const std::optional<double>& diameter) {
  const auto f = detail::TextFile::read(path);
  const XyzFrame frame = last_frame(f);
  const std::size_t first = frame.first_line, n = frame.particles, comment = first + 1;
  const auto pairs = comment_pairs(f, comment);
  ImportedParticles out;
  out.format = "extended XYZ";
  const auto said = pairs.find("units");
  const LammpsUnits style = detail::resolve_units(f, comment, units, said == pairs.end() ? "" : lower(said->second));
  out.units = to_string(style);
  const UnitScale scale = unit_scale(style);
  const auto properties = pairs.find("properties");
  const Columns columns =
      property_columns(f, comment, properties == pairs.end() ? "species:S:1:pos:R:3" : properties->second);
  const auto position = columns.find({"pos", "positions"}, 3);
  if (!position) f.fail(comment, "Properties: no pos:R:3 column");
  const auto radius = columns.find({"radius", "radii"}, 1);
  if (radius && diameter) f.fail(comment, "diameter: only for a file without a radius column (this one has its radii)");
  if (!radius && !diameter) {
    f.fail(comment, "Properties: no radius:R:1 column; give every sphere's diameter (import --diameter D)");
  }
  const auto id = columns.find({"id"}, 1), velocity = columns.find({"velo", "velocities", "vel"}, 3),
             spin = columns.find({"angular_velocity", "omega"}, 3);
  out.has_velocities = velocity.has_value();
  out.has_angular_velocities = spin.has_value();
  auto& p = out.particles;
  p.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t line = first + 2 + k;
    const auto w = blank_separated(f.lines[line]);
    if (w.size() != columns.words) {
      f.fail(line, std::to_string(w.size()) + " words; Properties announce " + std::to_string(columns.words));
    }
    auto vector_at = [&](std::size_t at, const char* field, double unit) {
      return unit *
             dem::Vec3{f.real(line, w[at], field), f.real(line, w[at + 1], field), f.real(line, w[at + 2], field)};
    };
    p.position[k] = vector_at(*position, "pos", scale.length);
    p.radius[k] = radius ? scale.length * f.real(line, w[*radius], "radius") : scale.length * *diameter / 2;
    if (!(p.radius[k] > 0))
      f.fail(line, "radius: must be > 0, got " + (radius ? w[*radius] : format_number(*diameter / 2)));
    const long long identity = id ? f.whole(line, w[*id], "id") : static_cast<long long>(k + 1);
    if (identity < 0) f.fail(line, "id: must be >= 0, got " + w[*id]);
    p.id[k] = static_cast<std::uint64_t>(identity);
    if (velocity) p.velocity[k] = vector_at(*velocity, "velo", scale.velocity);
    if (spin) p.angular_velocity[k] = vector_at(*spin, "angular_velocity", scale.angular_velocity);
  }
  return detail::finish_import(f, std::move(out), frame_box(f, comment, pairs, scale.length));
}

}  // namespace granmod::interop
