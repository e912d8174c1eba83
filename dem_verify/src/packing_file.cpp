#include "granmod/dem/packing_file.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "granmod/base/errors.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/read_file.hpp"

namespace granmod::dem {
namespace {

using nlohmann::ordered_json;

std::vector<double> component(const std::vector<Vec3>& values, int k) {
  std::vector<double> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) out[i] = values[i][k];
  return out;
}

}  // namespace

std::string packing_text(const Scene& scene, const std::vector<ContactRecord>& contacts,
                         const std::string& provenance_json) {
  const auto& p = scene.particles;
  ordered_json lattice = ordered_json::array();
  for (const auto& row : scene.cell.lattice().m) lattice.push_back({row[0], row[1], row[2]});
  const ContactColumns c(contacts);
  ordered_json document = {
      {"format", "granmod-packing"},
      {"version", packing_format_version},
      {"units", "SI: m, m/s, rad/s, N, Pa, kg/m^3"},
      {"cell",
       {{"lattice_rows", lattice},
        {"volume", scene.cell.volume()},
        {"convention",
         "the cell vectors a, b, c are the columns of lattice_rows (ASE's atoms.cell is its transpose)"}}},
      {"material",
       {{"shear_modulus", scene.material.elastic.shear_modulus()},
        {"poisson", scene.material.elastic.poisson_ratio()},
        {"density", scene.material.density}}},
      {"contact_parameters",
       {{"friction", scene.contact.friction},
        {"normal_damping_ratio", scene.contact.normal_damping_ratio},
        {"tangential_damping_ratio", scene.contact.tangential_damping_ratio},
        {"local_damping", scene.contact.local_damping}}},
      {"particles",
       {{"id", p.id},
        {"x", component(p.position, 0)},
        {"y", component(p.position, 1)},
        {"z", component(p.position, 2)},
        {"radius", p.radius},
        {"vx", component(p.velocity, 0)},
        {"vy", component(p.velocity, 1)},
        {"vz", component(p.velocity, 2)},
        {"wx", component(p.angular_velocity, 0)},
        {"wy", component(p.angular_velocity, 1)},
        {"wz", component(p.angular_velocity, 2)}}},
      {"contacts",
       {{"first", c.first},
        {"second", c.second},
        {"branch_x", component(c.branch, 0)},
        {"branch_y", component(c.branch, 1)},
        {"branch_z", component(c.branch, 2)},
        {"overlap", c.overlap},
        {"normal_force", c.normal_force},
        {"force_x", component(c.force, 0)},
        {"force_y", component(c.force, 1)},
        {"force_z", component(c.force, 2)},
        {"tangential_x", component(c.tangential_force, 0)},
        {"tangential_y", component(c.tangential_force, 1)},
        {"tangential_z", component(c.tangential_force, 2)}}},
      {"provenance", provenance_json.empty() ? ordered_json::object() : ordered_json::parse(provenance_json)}};
  return document.dump(1) + "\n";
}

void write_packing(const std::string& path, const Scene& scene, const std::vector<ContactRecord>& contacts,
                   const std::string& provenance_json) {
  io::write_file_atomically(path, packing_text(scene, contacts, provenance_json));
}

void require_simulable(const Scene& scene) {
  try {
    const Engine<FrictionlessHertz> engine(scene, {});  // its first force evaluation checks both
  } catch (const BlowUp& error) {
    throw InvalidArgument(std::string("a state the simulation cannot start from: ") + error.what());
  }
}

namespace {

// The text's JSON document, once it is known to be a packing of this format version.
ordered_json packing_document(const std::string& text, const std::string& path) {
  ordered_json document;
  try {
    document = ordered_json::parse(text);
  } catch (const std::exception& error) {
    throw InvalidArgument(path + ": not a JSON packing file (" + error.what() + ")");
  }
  if (!document.is_object() || !document.contains("format") || document["format"] != "granmod-packing") {
    throw InvalidArgument(path + ": not a granmod packing file (no \"format\": \"granmod-packing\")");
  }
  if (!document.contains("version") || document["version"] != packing_format_version) {
    throw InvalidArgument(path + ": packing format version " +
                          (document.contains("version") ? document["version"].dump() : "missing") +
                          ", this granmod reads " + std::to_string(packing_format_version));
  }
  return document;
}

}  // namespace

PackingData read_packing(const std::string& path) {
  std::string text;
  try {
    text = io::read_text_file(path);
  } catch (const std::runtime_error& error) {
    throw InvalidArgument(std::string(error.what()) + " (reading the packing file)");
  }
  return parse_packing(text, path);
}

PackingData parse_packing(const std::string& text, const std::string& path) {
  const ordered_json document = packing_document(text, path);
  try {
    PackingData data;
    Scene& scene = data.scene;
    Mat3 lattice;
    const auto& rows = document.at("cell").at("lattice_rows");
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) lattice.m[r][c] = rows.at(r).at(c).get<double>();
    scene.cell = Cell(lattice);
    const auto& material = document.at("material");
    scene.material.elastic =
        theory::Material(material.at("shear_modulus").get<double>(), material.at("poisson").get<double>(), 1.0);
    scene.material.density = material.at("density").get<double>();
    const auto& contact = document.at("contact_parameters");
    scene.contact.friction = contact.at("friction").get<double>();
    scene.contact.normal_damping_ratio = contact.at("normal_damping_ratio").get<double>();
    scene.contact.tangential_damping_ratio = contact.at("tangential_damping_ratio").get<double>();
    scene.contact.local_damping = contact.value("local_damping", 0.0);
    const auto& particles = document.at("particles");
    const auto x = particles.at("x").get<std::vector<double>>();
    const std::size_t n = x.size();
    if (n == 0) throw InvalidArgument("the packing has no particles");
    auto column = [&](const ordered_json& table, const char* name, std::size_t size) {
      auto values = table.at(name).get<std::vector<double>>();
      if (values.size() != size)
        throw InvalidArgument(std::string("column '") + name + "' has " + std::to_string(values.size()) +
                              " entries, expected " + std::to_string(size));
      return values;
    };
    const auto y = column(particles, "y", n), z = column(particles, "z", n);
    const auto vx = column(particles, "vx", n), vy = column(particles, "vy", n), vz = column(particles, "vz", n);
    const auto wx = column(particles, "wx", n), wy = column(particles, "wy", n), wz = column(particles, "wz", n);
    scene.particles.resize(n);
    scene.particles.radius = column(particles, "radius", n);
    if (particles.contains("id")) {
      scene.particles.id = particles.at("id").get<std::vector<std::uint64_t>>();
      if (scene.particles.id.size() != n) throw InvalidArgument("column 'id' has the wrong length");
    }
    for (std::size_t i = 0; i < n; ++i) {
      scene.particles.position[i] = {x[i], y[i], z[i]};
      scene.particles.velocity[i] = {vx[i], vy[i], vz[i]};
      scene.particles.angular_velocity[i] = {wx[i], wy[i], wz[i]};
    }
    const auto& contacts = document.at("contacts");
    const auto first = contacts.at("first").get<std::vector<double>>();
    const std::size_t m = first.size();
    const auto second = column(contacts, "second", m);
    const auto tx = column(contacts, "tangential_x", m), ty = column(contacts, "tangential_y", m),
               tz = column(contacts, "tangential_z", m);
    // Indices as numbers, so that -1 or 1.5 is named rather than wrapped or truncated.
    auto particle_index = [&](const char* name, std::size_t c, double value) {
      if (!(value >= 0 && value < static_cast<double>(n) && value == std::floor(value))) {
        throw InvalidArgument("contact " + std::to_string(c) + ": '" + name + "' is " + format_number(value) +
                              ", a particle index must be an integer in [0, " + std::to_string(n - 1) + "]");
      }
      return static_cast<std::uint32_t>(value);
    };
    for (std::size_t c = 0; c < m; ++c) {
      scene.history.push_back(
          {particle_index("first", c, first[c]), particle_index("second", c, second[c]), {tx[c], ty[c], tz[c]}});
    }
    validate_scene(scene);
    require_simulable(scene);
    data.provenance_json = document.contains("provenance") ? document["provenance"].dump() : "{}";
    return data;
  } catch (const InvalidArgument& error) {
    throw InvalidArgument(path + ": " + error.what());
  } catch (const std::exception& error) {
    throw InvalidArgument(path + ": malformed packing file (" + error.what() + ")");
  }
}

}  // namespace granmod::dem
