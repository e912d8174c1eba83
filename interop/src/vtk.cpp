#include "granmod/interop/vtk.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "granmod/base/errors.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/stats/coordination.hpp"

namespace granmod::interop {
namespace {

// Shortest text that reads back to the same double, so a file read back gives the same numbers.
std::string exact(double value) { return format_number(value); }

// Base64 (RFC 4648, padded): what a VTK XML DataArray of format "binary" holds.
std::string base64(const std::string& bytes) {
  static const char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t k = 0; k < bytes.size(); k += 3) {
    const std::size_t left = bytes.size() - k;
    std::uint32_t word = std::uint32_t(static_cast<unsigned char>(bytes[k])) << 16;
    if (left > 1) word |= std::uint32_t(static_cast<unsigned char>(bytes[k + 1])) << 8;
    if (left > 2) word |= std::uint32_t(static_cast<unsigned char>(bytes[k + 2]));
    out += alphabet[(word >> 18) & 63];
    out += alphabet[(word >> 12) & 63];
    out += left > 1 ? alphabet[(word >> 6) & 63] : '=';
    out += left > 2 ? alphabet[word & 63] : '=';
  }
  return out;
}

class PolyData {
 public:
  PolyData(std::size_t points, std::size_t vertices, std::size_t lines, VtkEncoding encoding) : encoding_(encoding) {
    out_ << "<?xml version=\"1.0\"?>\n"
         << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\""
         << (std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian")
         << "\" header_type=\"UInt64\">\n"
         << "<PolyData>\n<Piece NumberOfPoints=\"" << points << "\" NumberOfVerts=\"" << vertices
         << "\" NumberOfLines=\"" << lines << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  }
  void points(const std::vector<dem::Vec3>& x) {
    out_ << "<Points>\n";
    vectors("Points", x);
    out_ << "</Points>\n";
  }
  // Cells of `size` consecutive points each (1: vertices, 2: lines), or the given connectivity.
  void cells(const char* kind, const std::vector<std::size_t>& connectivity, std::size_t size) {
    out_ << "<" << kind << ">\n";
    array("Int64", "connectivity", 1, std::vector<std::int64_t>(connectivity.begin(), connectivity.end()), 16);
    std::vector<std::int64_t> offsets;
    for (std::size_t k = 1; k <= connectivity.size() / size; ++k)
      offsets.push_back(static_cast<std::int64_t>(k * size));
    array("Int64", "offsets", 1, offsets, 16);
    out_ << "</" << kind << ">\n";
  }
  void begin(const char* data) { out_ << "<" << data << ">\n"; }
  void end(const char* data) { out_ << "</" << data << ">\n"; }
  void scalars(const std::string& name, std::size_t count, const std::function<double(std::size_t)>& value) {
    std::vector<double> values(count);
    for (std::size_t k = 0; k < count; ++k) values[k] = value(k);
    array("Float64", name, 1, values, 8);
  }
  void integers(const std::string& name, std::size_t count, const std::function<long long(std::size_t)>& value) {
    std::vector<std::int64_t> values(count);
    for (std::size_t k = 0; k < count; ++k) values[k] = value(k);
    array("Int64", name, 1, values, 16);
  }
  void vectors(const std::string& name, const std::vector<dem::Vec3>& v) {
    std::vector<double> values;
    values.reserve(3 * v.size());
    for (const auto& x : v) values.insert(values.end(), {x.x, x.y, x.z});
    array("Float64", name, 3, values, 3);
  }
  std::string finish() {
    out_ << "</Piece>\n</PolyData>\n</VTKFile>\n";
    return out_.str();
  }

 private:
  // One DataArray: ASCII (`per_line` values a line, doubles exact), or base64 of the byte count
  // (UInt64, the header_type) followed by the values' bytes.
  template <class T>
  void array(const char* type, const std::string& name, int components, const std::vector<T>& values,
             std::size_t per_line) {
    out_ << "<DataArray type=\"" << type << "\" Name=\"" << name << "\"";
    if (components > 1) out_ << " NumberOfComponents=\"" << components << "\"";
    if (encoding_ == VtkEncoding::binary) {
      const std::uint64_t size = values.size() * sizeof(T);
      std::string bytes(sizeof size + size, '\0');
      std::memcpy(bytes.data(), &size, sizeof size);
      if (size > 0) std::memcpy(bytes.data() + sizeof size, values.data(), size);
      out_ << " format=\"binary\">\n" << base64(bytes) << "\n</DataArray>\n";
      return;
    }
    out_ << " format=\"ascii\">\n";
    for (std::size_t k = 0; k < values.size(); ++k) {
      if constexpr (std::is_floating_point_v<T>) {
        out_ << exact(values[k]);
      } else {
        out_ << values[k];
      }
      out_ << ((k + 1) % per_line == 0 ? '\n' : ' ');
    }
    if (values.size() % per_line != 0 || values.empty()) out_ << '\n';
    out_ << "</DataArray>\n";
  }

  VtkEncoding encoding_;
  std::ostringstream out_;
};

std::vector<std::size_t> consecutive(std::size_t count) {
  std::vector<std::size_t> c(count);
  for (std::size_t k = 0; k < count; ++k) c[k] = k;
  return c;
}

std::string particles_file(const VtkState& s) {
  const dem::Scene& scene = s.state->scene;
  const auto& p = scene.particles;
  const auto& contacts = s.state->contacts;
  const std::size_t n = p.size();
  std::vector<dem::Vec3> centre(n), force(n);
  for (std::size_t i = 0; i < n; ++i) centre[i] = scene.cell.wrap(p.position[i]);
  std::vector<stats::ContactPair> pairs;
  for (const auto& c : contacts) {
    force[c.second] += c.force;
    force[c.first] -= c.force;
    pairs.push_back({c.first, c.second, c.normal_force});
  }
  stats::CoordinationOptions options;
  options.friction =
      scene.contact.friction > 0 ? stats::ContactFriction::frictional : stats::ContactFriction::frictionless;
  const auto coordination = stats::coordination(n, pairs, options);
  std::vector<long long> carrying(n, 0);
  for (const auto& c : contacts) {
    if (c.normal_force > 0) ++carrying[c.first], ++carrying[c.second];
  }
  PolyData vtp(n, n, 0, s.encoding);
  vtp.points(centre);
  vtp.cells("Verts", consecutive(n), 1);
  vtp.begin("PointData Scalars=\"radius\" Vectors=\"force\"");
  vtp.integers("id", n, [&](std::size_t i) { return static_cast<long long>(p.id[i]); });
  vtp.scalars("radius", n, [&](std::size_t i) { return p.radius[i]; });
  vtp.vectors("velocity", p.velocity);
  vtp.vectors("angular_velocity", p.angular_velocity);
  vtp.vectors("force", force);
  vtp.integers("coordination", n, [&](std::size_t i) { return carrying[i]; });
  vtp.integers("rattler", n, [&](std::size_t i) { return coordination.is_rattler[i] ? 1 : 0; });
  if (!s.displacement.empty()) vtp.vectors("displacement", s.displacement);
  if (!s.non_affine_displacement.empty()) vtp.vectors("non_affine_displacement", s.non_affine_displacement);
  for (const auto& more : s.more) {
    if (more.values.size() != n)
      throw std::invalid_argument("vtk: point vectors '" + more.name + "' of the wrong length");
    vtp.vectors(more.name, more.values);
  }
  vtp.end("PointData");
  return vtp.finish();
}

std::string contacts_file(const VtkState& s) {
  const dem::Scene& scene = s.state->scene;
  const auto& contacts = s.state->contacts;
  const std::size_t m = contacts.size();
  std::vector<dem::Vec3> ends;
  ends.reserve(2 * m);
  for (const auto& c : contacts) {
    const dem::Vec3 start = scene.cell.wrap(scene.particles.position[c.first]);
    ends.push_back(start);
    ends.push_back(start + c.branch);
  }
  std::vector<dem::Vec3> tangential(m), force(m);
  for (std::size_t k = 0; k < m; ++k) tangential[k] = contacts[k].tangential_force, force[k] = contacts[k].force;
  PolyData vtp(2 * m, 0, m, s.encoding);
  vtp.points(ends);
  vtp.cells("Lines", consecutive(2 * m), 2);
  vtp.begin("CellData Scalars=\"normal_force\"");
  vtp.scalars("normal_force", m, [&](std::size_t k) { return contacts[k].normal_force; });
  vtp.vectors("tangential_force", tangential);
  vtp.scalars("tangential_force_magnitude", m, [&](std::size_t k) { return norm(tangential[k]); });
  vtp.vectors("force", force);
  vtp.scalars("overlap", m, [&](std::size_t k) { return contacts[k].overlap; });
  const auto& id = scene.particles.id;
  vtp.integers("first_id", m, [&](std::size_t k) { return static_cast<long long>(id[contacts[k].first]); });
  vtp.integers("second_id", m, [&](std::size_t k) { return static_cast<long long>(id[contacts[k].second]); });
  vtp.end("CellData");
  return vtp.finish();
}

std::string cell_file(const dem::Cell& cell, VtkEncoding encoding) {
  std::vector<dem::Vec3> corners;
  for (int k = 0; k < 8; ++k)
    corners.push_back(cell.to_cartesian({double(k & 1), double((k >> 1) & 1), double(k >> 2)}));
  // Corners k and k ^ bit differ along one lattice vector: the 12 edges.
  std::vector<std::size_t> edges;
  for (std::size_t k = 0; k < 8; ++k) {
    for (std::size_t bit = 1; bit < 8; bit <<= 1) {
      if (!(k & bit)) edges.insert(edges.end(), {k, k | bit});
    }
  }
  PolyData vtp(8, 0, 12, encoding);
  vtp.points(corners);
  vtp.cells("Lines", edges, 2);
  return vtp.finish();
}

}  // namespace

std::vector<std::string> add_vtk_state(io::FileSet& set, const VtkState& s) {
  const std::vector<std::string> names{s.name + "_particles.vtp", s.name + "_contacts.vtp", s.name + "_cell.vtp"};
  set.add(names[0], particles_file(s));
  set.add(names[1], contacts_file(s));
  set.add(names[2], cell_file(s.state->scene.cell, s.encoding));
  return names;
}

Displacements displacements(const dem::Scene& from, const dem::Scene& to) {
  const auto& a = from.particles;
  const auto& b = to.particles;
  if (a.size() != b.size()) throw std::invalid_argument("displacements: the states have different particle counts");
  const dem::Mat3 affine = to.cell.lattice() * from.cell.inverse_lattice();
  Displacements d;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a.id[i] != b.id[i]) throw std::invalid_argument("displacements: the states list their particles differently");
    d.total.push_back(to.cell.minimum_image(b.position[i] - a.position[i]));
    d.non_affine.push_back(to.cell.minimum_image(b.position[i] - affine * a.position[i]));
  }
  return d;
}

void add_vtk_collection(io::FileSet& set, const std::string& name, const std::vector<std::vector<std::string>>& steps) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
      << "<Collection>\n";
  for (std::size_t k = 0; k < steps.size(); ++k) {
    for (std::size_t part = 0; part < steps[k].size(); ++part) {
      out << "<DataSet timestep=\"" << k << "\" part=\"" << part << "\" file=\"" << steps[k][part] << "\"/>\n";
    }
  }
  out << "</Collection>\n</VTKFile>\n";
  set.add(name, out.str());
}

}  // namespace granmod::interop
