// The Python module's Packing: numpy views of a packing in memory, built from arrays or read
// from a file, and written back.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <cmath>

#include <algorithm>
#include <cstring>
#include <optional>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/io/writable.hpp"

#include "module_support.hpp"

namespace granmod::python {

// Library errors named after the thing they concern (a file or an argument).
std::string writable_path(const std::string& name, const py::object& path, bool folder) {
  const std::string text = path_text(path);
  try {
    folder ? io::require_writable_folder(name, text) : io::require_writable_file(name, text);
  } catch (const granmod::InputError& error) {
    throw py::value_error(error.what());
  }
  return text;
}

dem::Scene validated_copy(const Packing& packing) {
  const std::string name = packing.name();
  try {
    dem::validate_scene(packing.data.scene);
    dem::require_simulable(packing.data.scene);
  } catch (const InvalidArgument& error) {
    throw py::value_error(name + ": " + error.what());
  }
  return packing.data.scene;
}

namespace {

std::shared_ptr<Packing> read_packing(const py::object& path) {
  auto packing = std::make_shared<Packing>();
  packing->source = path_text(path);
  require_existing_path("path", packing->source);
  try {
    packing->data = dem::read_packing(packing->source);  // its messages name the file
  } catch (const InvalidArgument& error) {
    throw py::value_error(error.what());
  }
  return packing;
}

}  // namespace

SceneToAnalyse scene_to_analyse(const py::object& packing) {
  if (py::isinstance<Packing>(packing)) {
    const Packing& p = packing.cast<const Packing&>();
    return {validated_copy(p), p.source};
  }
  const auto loaded = read_packing(packing);
  return {std::move(loaded->data.scene), loaded->source};
}

namespace {

// The contacts of a scene as measured under the law its friction implies, indexed like the
// scene's own particles (the engine keeps its own, spatial, order; the ids map it back).
std::vector<dem::ContactRecord> measured_contacts(const dem::Scene& scene) {
  dem::MeasuredScene measured = dem::measure_scene(scene);
  std::unordered_map<std::uint64_t, std::uint32_t> index_of_id;
  for (std::size_t i = 0; i < scene.particles.id.size(); ++i)
    index_of_id[scene.particles.id[i]] = static_cast<std::uint32_t>(i);
  const std::vector<std::uint64_t>& engine_ids = measured.scene.particles.id;
  for (auto& c : measured.contacts) {
    c.first = index_of_id.at(engine_ids[c.first]);
    c.second = index_of_id.at(engine_ids[c.second]);
  }
  return std::move(measured.contacts);
}

py::array_t<double> vectors(const std::vector<dem::Vec3>& v) {
  py::array_t<double> out({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i) {
    m(static_cast<py::ssize_t>(i), 0) = v[i].x;
    m(static_cast<py::ssize_t>(i), 1) = v[i].y;
    m(static_cast<py::ssize_t>(i), 2) = v[i].z;
  }
  return out;
}

template <class T>
py::array_t<T> column(const std::vector<T>& values) {
  return py::array_t<T>(static_cast<py::ssize_t>(values.size()), values.data());
}

// An (N, 3) float64 view of a vector of Vec3 (three packed doubles each), kept alive by `owner`.
py::array vector_view(std::vector<dem::Vec3>& values, const py::handle& owner) {
  static_assert(sizeof(dem::Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<dem::Vec3>);
  const auto n = static_cast<py::ssize_t>(values.size());
  return py::array_t<double>({n, py::ssize_t{3}}, {py::ssize_t{sizeof(dem::Vec3)}, py::ssize_t{sizeof(double)}},
                             reinterpret_cast<double*>(values.data()), owner);
}

template <class T>
py::array column_view(std::vector<T>& values, const py::handle& owner) {
  return py::array_t<T>({static_cast<py::ssize_t>(values.size())}, {py::ssize_t{sizeof(T)}}, values.data(), owner);
}

std::vector<dem::Vec3> vectors_from(const char* name, const py::object& array, std::size_t rows) {
  const auto a = DoubleArray::ensure(array);
  if (!a || a.ndim() != 2 || a.shape(1) != 3 || static_cast<std::size_t>(a.shape(0)) != rows) {
    throw py::value_error(std::string(name) + ": must be an array of shape (" + std::to_string(rows) + ", 3)");
  }
  std::vector<dem::Vec3> out(rows);
  std::memcpy(static_cast<void*>(out.data()), a.data(), rows * sizeof(dem::Vec3));
  return out;
}

template <class T>
std::vector<T> column_from(const char* name, const py::object& array, std::optional<std::size_t> rows) {
  const auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!a || a.ndim() != 1 || (rows && static_cast<std::size_t>(a.shape(0)) != *rows)) {
    throw py::value_error(std::string(name) + ": must be a one-dimensional array" +
                          (rows ? " of length " + std::to_string(*rows) : std::string()));
  }
  return std::vector<T>(a.data(), a.data() + a.shape(0));
}

// A column of whole numbers in [low, high], whatever numeric dtype holds it: 1.7 or -1 is
// refused, never cast to 1 or 2^64 - 1.
template <class T>
std::vector<T> whole_column_from(const char* name, const py::object& array, std::optional<std::size_t> rows, double low,
                                 double high) {
  std::vector<T> out;
  for (const double value : column_from<double>(name, array, rows)) {
    if (!(value == std::floor(value) && value >= low && value <= high)) {
      throw py::value_error(std::string(name) + ": entry " + std::to_string(out.size()) + " is " +
                            format_number(value) + ", not a whole number in [" + format_number(low) + ", " +
                            format_number(high) + "]");
    }
    out.push_back(static_cast<T>(value));
  }
  return out;
}

// Assignments copy into the existing storage, so views handed out before stay valid.
void assign_vectors(const char* name, std::vector<dem::Vec3>& into, const py::object& value) {
  const auto values = vectors_from(name, value, into.size());
  std::copy(values.begin(), values.end(), into.begin());
}

template <class T>
void assign_column(const char* name, std::vector<T>& into, const py::object& value) {
  const auto values = column_from<T>(name, value, into.size());
  std::copy(values.begin(), values.end(), into.begin());
}

// ASE's Cell (atoms.cell) holds the cell vectors as rows, and says so by its type: it is taken
// transposed, where a plain array is the columns' convention.
bool is_ase_cell(const py::object& lattice) {
  const std::string module = py::str(py::type::of(lattice).attr("__module__"));
  return module == "ase.cell" || module.rfind("ase.", 0) == 0;
}

dem::Cell cell_from(const py::object& lattice) {
  const auto a = DoubleArray::ensure(lattice);
  if (!a || a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3) {
    throw py::value_error("lattice: must be a 3x3 array whose columns are the cell vectors (m)");
  }
  const bool rows_are_vectors = is_ase_cell(lattice);
  dem::Mat3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.m[r][c] = rows_are_vectors ? a.at(c, r) : a.at(r, c);
  return with_name("lattice", [&] { return dem::Cell(m); });
}

py::array_t<double> lattice_of(const dem::Cell& cell) {
  py::array_t<double> lattice({py::ssize_t{3}, py::ssize_t{3}});
  auto l = lattice.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < 3; ++r)
    for (py::ssize_t c = 0; c < 3; ++c) l(r, c) = cell.lattice().m[r][c];
  return lattice;
}

std::string json_text(const py::object& value) {
  if (value.is_none()) return "{}";
  if (!py::isinstance<py::dict>(value)) throw py::value_error("provenance: must be a dict (a JSON object) or None");
  return py::str(py::module_::import("json").attr("dumps")(value));
}

// Packing(position, radius, lattice, ...): a packing built from arrays.
std::shared_ptr<Packing> packing_from_arrays(const py::object& position, const py::object& radius,
                                             const py::object& lattice, const py::object& velocity,
                                             const py::object& angular_velocity, const py::object& ids,
                                             double shear_modulus, double poisson, double density, double friction,
                                             const py::object& springs, const py::object& provenance) {
  auto packing = std::make_shared<Packing>();
  dem::Scene& scene = packing->data.scene;
  dem::Particles& p = scene.particles;
  p.radius = column_from<double>("radius", radius, std::nullopt);
  const std::size_t n = p.radius.size();
  p.position = vectors_from("position", position, n);
  p.velocity = velocity.is_none() ? std::vector<dem::Vec3>(n) : vectors_from("velocity", velocity, n);
  p.angular_velocity =
      angular_velocity.is_none() ? std::vector<dem::Vec3>(n) : vectors_from("angular_velocity", angular_velocity, n);
  if (ids.is_none()) {
    p.id.resize(n);
    for (std::size_t i = 0; i < n; ++i) p.id[i] = i;
  } else {
    p.id = whole_column_from<std::uint64_t>("id", ids, n, 0, 9007199254740992.0);  // ids exact in a double
  }
  scene.cell = cell_from(lattice);
  with_name("shear_modulus", [&] { return theory::Material(shear_modulus, 0.2, 1.0); });
  with_name("poisson", [&] { return theory::Material(1.0, poisson, 1.0); });
  scene.material.elastic = theory::Material(shear_modulus, poisson, 1.0);
  scene.material.density = density;
  scene.contact.friction = friction;
  if (!springs.is_none()) {
    const py::dict s = springs.cast<py::dict>();
    for (const char* key : {"first", "second", "tangential_force"}) {
      if (!s.contains(key)) throw py::value_error(std::string("springs: needs '") + key + "'");
    }
    const double last = static_cast<double>(n) - 1;
    const auto first = whole_column_from<std::int64_t>("springs['first']", s["first"], std::nullopt, 0, last);
    const auto second = whole_column_from<std::int64_t>("springs['second']", s["second"], first.size(), 0, last);
    const auto force = vectors_from("springs['tangential_force']", s["tangential_force"], first.size());
    for (std::size_t c = 0; c < first.size(); ++c) {
      for (const std::int64_t index : {first[c], second[c]}) {
        if (index < 0 || static_cast<std::uint64_t>(index) >= n) {
          throw py::value_error("springs: contact " + std::to_string(c) + " names particle " + std::to_string(index) +
                                ", the particles are 0.." + std::to_string(n == 0 ? 0 : n - 1));
        }
      }
      scene.history.push_back({static_cast<std::uint32_t>(first[c]), static_cast<std::uint32_t>(second[c]), force[c]});
    }
  }
  packing->data.provenance_json = json_text(provenance);
  validated_copy(*packing);
  return packing;
}

py::dict contact_arrays(const std::vector<dem::ContactRecord>& contacts) {
  const dem::ContactColumns c(contacts);
  py::dict out;
  out["first"] = column(c.first);
  out["second"] = column(c.second);
  out["overlap"] = column(c.overlap);
  out["normal_force"] = column(c.normal_force);
  out["branch"] = vectors(c.branch);
  out["force"] = vectors(c.force);
  out["tangential_force"] = vectors(c.tangential_force);
  return out;
}

py::dict contacts_of(const Packing& packing) {
  const dem::Scene scene = validated_copy(packing);
  return contact_arrays(with_name(packing.name(), [&] { return measured_contacts(scene); }));
}

// write_packing(packing, path): the file `granmod` reads, in the packing's own particle order.
void write_packing(const Packing& packing, const py::object& path) {
  const std::string file = writable_path("path", path);
  const dem::Scene scene = validated_copy(packing);
  const auto contacts = with_name(packing.name(), [&] { return measured_contacts(scene); });
  dem::write_packing(file, scene, contacts, packing.data.provenance_json);
}

using PackingClass = py::class_<Packing, std::shared_ptr<Packing>>;

// The Packing's cell, material, contact parameters, springs, contacts and what it can do.
void bind_packing_state(PackingClass& packing);
void bind_pickling(PackingClass& packing);

}  // namespace

// The Packing class (numpy views of a packing in memory).
void bind_packing(py::module_& m) {
  PackingClass packing(
      m, "Packing", R"(A packing: spheres in a periodic cell, with material, contact parameters and springs. SI units.

Packing(position, radius, lattice, *, velocity=None, angular_velocity=None, id=None,
        shear_modulus=29e9, poisson=0.2, density=2500.0, friction=0.0, springs=None, provenance=None)
builds one from arrays: position (N, 3) m, radius (N,) m, lattice 3x3 m whose columns are the cell
vectors (an ase.cell.Cell, whose rows are, is taken as ASE means it); velocity, angular_velocity (N, 3) (zero if None); id (N,) distinct integers (0..N-1 if None);
springs: None (no tangential springs) or a dict of 'first', 'second' (particle indices) and
'tangential_force' (M, 3) N. read_packing(path) reads one from a file.

position, velocity, angular_velocity, radius and id are numpy views of the packing's own storage:
edits in place (p.position[:, 0] += 1e-9) reach write_packing and the analyses, which check the
packing before use and raise ValueError naming what is wrong. Assigning an array of the same shape
copies into that storage (views taken before stay valid); the particle count is fixed.)");
  packing
      .def(py::init(&packing_from_arrays), py::arg("position"), py::arg("radius"), py::arg("lattice"), py::kw_only(),
           py::arg("velocity") = py::none(), py::arg("angular_velocity") = py::none(), py::arg("id") = py::none(),
           py::arg("shear_modulus") = 29e9, py::arg("poisson") = 0.2, py::arg("density") = 2500.0,
           py::arg("friction") = 0.0, py::arg("springs") = py::none(), py::arg("provenance") = py::none())
      .def("__len__", [](const Packing& p) { return p.data.scene.particles.size(); })
      .def("__repr__",
           [](const Packing& p) {
             return "<granmod.Packing: " + std::to_string(p.data.scene.particles.size()) + " spheres, volume " +
                    format_number(p.data.scene.cell.volume()) + " m^3, friction " +
                    format_number(p.data.scene.contact.friction) +
                    (p.source.empty() ? std::string(">") : ", from " + p.source + ">");
           })
      .def_property(
          "position",
          [](py::object self) { return vector_view(self.cast<Packing&>().data.scene.particles.position, self); },
          [](Packing& p, const py::object& v) { assign_vectors("position", p.data.scene.particles.position, v); },
          "(N, 3) float64 view, m")
      .def_property(
          "velocity",
          [](py::object self) { return vector_view(self.cast<Packing&>().data.scene.particles.velocity, self); },
          [](Packing& p, const py::object& v) { assign_vectors("velocity", p.data.scene.particles.velocity, v); },
          "(N, 3) float64 view, m/s")
      .def_property(
          "angular_velocity",
          [](py::object self) {
            return vector_view(self.cast<Packing&>().data.scene.particles.angular_velocity, self);
          },
          [](Packing& p, const py::object& v) {
            assign_vectors("angular_velocity", p.data.scene.particles.angular_velocity, v);
          },
          "(N, 3) float64 view, rad/s")
      .def_property(
          "radius",
          [](py::object self) { return column_view(self.cast<Packing&>().data.scene.particles.radius, self); },
          [](Packing& p, const py::object& v) { assign_column<double>("radius", p.data.scene.particles.radius, v); },
          "(N,) float64 view, m")
      .def_property(
          "id", [](py::object self) { return column_view(self.cast<Packing&>().data.scene.particles.id, self); },
          [](Packing& p, const py::object& v) { assign_column<std::uint64_t>("id", p.data.scene.particles.id, v); },
          "(N,) uint64 view: each particle's stable identity");
  bind_packing_state(packing);
  bind_pickling(packing);
}

namespace {

// Pickling: the packing file's text and the source (pickle, multiprocessing, joblib). Its
// contacts are the springs as held (the file's measured columns zero), so that every number,
// the springs' included, comes back exact.
void bind_pickling(PackingClass& packing) {
  packing.def(py::pickle(
      [](const Packing& p) {
        const dem::Scene scene = validated_copy(p);
        std::vector<dem::ContactRecord> springs;
        for (const auto& h : scene.history)
          springs.push_back({h.first, h.second, {}, 0.0, 0.0, {}, h.tangential_force});
        return py::make_tuple(dem::packing_text(scene, springs, p.data.provenance_json), p.source);
      },
      [](const py::tuple& state) {
        auto restored = std::make_shared<Packing>();
        restored->source = state[1].cast<std::string>();
        try {
          restored->data = dem::parse_packing(state[0].cast<std::string>(), "pickled packing");
        } catch (const InvalidArgument& error) {
          throw py::value_error(error.what());
        }
        return restored;
      }));
}

void bind_packing_state(PackingClass& packing) {
  packing
      .def_property(
          "lattice", [](const Packing& p) { return lattice_of(p.data.scene.cell); },
          [](Packing& p, const py::object& lattice) { p.data.scene.cell = cell_from(lattice); },
          "3x3 array (a copy), columns are the cell vectors, m; assign a new one to change the cell")
      .def_property_readonly(
          "volume", [](const Packing& p) { return p.data.scene.cell.volume(); }, "cell volume, m^3")
      .def_property_readonly(
          "material",
          [](const Packing& p) {
            return py::dict(py::arg("shear_modulus") = p.data.scene.material.elastic.shear_modulus(),
                            py::arg("poisson") = p.data.scene.material.elastic.poisson_ratio(),
                            py::arg("density") = p.data.scene.material.density);
          },
          "dict: shear_modulus Pa, poisson, density kg/m^3")
      .def_property(
          "friction", [](const Packing& p) { return p.data.scene.contact.friction; },
          [](Packing& p, double friction) {
            dem::ContactParameters contact = p.data.scene.contact;
            contact.friction = friction;
            try {
              dem::validate_contact_parameters(contact);  // its message names the friction
            } catch (const InvalidArgument& error) {
              throw py::value_error(error.what());
            }
            p.data.scene.contact = contact;
          },
          "Coulomb friction coefficient of the contacts (0: frictionless Hertz), in [0, 100]")
      .def_property_readonly(
          "springs",
          [](const Packing& p) {
            std::vector<std::uint32_t> first, second;
            std::vector<dem::Vec3> force;
            for (const auto& h : p.data.scene.history) {
              first.push_back(h.first);
              second.push_back(h.second);
              force.push_back(h.tangential_force);
            }
            return py::dict(py::arg("first") = column(first), py::arg("second") = column(second),
                            py::arg("tangential_force") = vectors(force));
          },
          "dict of arrays (copies): the tangential springs the packing carries, by particle index")
      .def_property_readonly(
          "provenance",
          [](const Packing& p) {
            return py::module_::import("json").attr("loads")(p.data.provenance_json.empty() ? "{}"
                                                                                            : p.data.provenance_json);
          },
          "dict: what made the packing (command, parameters, seed, measures)")
      .def_property_readonly(
          "source",
          [](const Packing& p) { return p.source.empty() ? py::object(py::none()) : py::object(py::str(p.source)); },
          "the file it was read from, or None")
      .def("contacts", &contacts_of,
           "The contacts as measured under the packing's law, as a dict of arrays: first, second (particle\n"
           "indices), overlap m, normal_force N, branch (M, 3) m, force (M, 3) N on `second`, tangential_force.")
      .def(
          "copy", [](const Packing& p) { return std::make_shared<Packing>(p); }, "An independent copy.")
      .def("write", &write_packing, py::arg("path"), "write_packing(self, path).");
}

}  // namespace

// read_packing and write_packing: packing files.
void bind_packing_files(py::module_& m) {
  m.def("read_packing", &read_packing, py::arg("path"),
        "Reads a granmod packing file (str or path-like) into a Packing. Raises ValueError naming the file.");
  m.def("write_packing", &write_packing, py::arg("packing"), py::arg("path"),
        "Writes a Packing as a granmod packing file (atomically), in the packing's own particle order,\n"
        "with its contacts measured under its law; every granmod command reads it.");
}

}  // namespace granmod::python
