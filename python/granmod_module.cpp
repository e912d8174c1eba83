// `import granmod`: the theory, the force fits and the packing analyses from Python, numpy in
// and out. The module binds the libraries; the documents it returns are the same JSON the
// command line prints (tools/granmod/*_reports), turned into Python objects.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "atomic_file.hpp"
#include "cli_support.hpp"
#include "fit_reports.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/ladder.hpp"
#include "granmod/dem/linear_response.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/prepare.hpp"
#include "granmod/dem/probe.hpp"
#include "granmod/stats/force_laws.hpp"
#include "granmod/stats/force_sample.hpp"
#include "granmod/theory/errors.hpp"
#include "granmod/theory/fluctuation.hpp"
#include "granmod/theory/prediction.hpp"
#include "pack_run.hpp"
#include "preparation_pressure.hpp"
#include "probe_reports.hpp"

namespace py = pybind11;
using namespace granmod;

namespace {

// A JSON document as Python objects (dicts keep the document's key order).
py::object to_python(const nlohmann::ordered_json& document) {
  return py::module_::import("json").attr("loads")(document.dump());
}

// Runs `f` and re-raises granmod's InvalidArgument as ValueError("name: message").
template <class F>
auto with_name(const std::string& name, F&& f) {
  try {
    return f();
  } catch (const InvalidArgument& error) {
    throw py::value_error(name + ": " + error.what());
  }
}

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

theory::ForceAverage force_average(const py::object& forces) {
  if (py::isinstance<py::float_>(forces) || py::isinstance<py::int_>(forces)) {
    const double factor = forces.cast<double>();
    return with_name("forces", [&] { return theory::ForceAverage::from_factor("factor:" + format_number(factor), factor); });
  }
  const std::string text = py::str(forces);
  if (text == "exponential") return theory::ForceAverage::exponential();
  if (text == "uniform") return theory::ForceAverage::uniform();
  auto number_after = [&](std::size_t prefix) {
    std::size_t used = 0;
    double value = NAN;
    try {
      value = std::stod(text.substr(prefix), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text.size() - prefix) {
      throw py::value_error("forces: '" + text.substr(prefix) + "' is not a number");
    }
    return value;
  };
  if (text.rfind("gamma:", 0) == 0) {
    const double shape = number_after(6);
    return with_name("forces", [&] { return theory::ForceAverage::gamma(shape); });
  }
  if (text.rfind("factor:", 0) == 0) {
    const double factor = number_after(7);
    return with_name("forces", [&] { return theory::ForceAverage::from_factor(text, factor); });
  }
  throw py::value_error("forces: must be exponential, uniform, gamma:K (K > 0), factor:S (0 < S <= 1) or a number S; got '" +
                        text + "'");
}

// SPEC 2-4 over broadcast arrays of Z, phi, p0 (and x0): the columns of `granmod predict
// --format csv`, each an array of the broadcast shape, and the warnings per point.
py::dict predict(const py::object& z, const py::object& phi, const py::object& p0, double shear_modulus, double poisson,
                 double diameter, const py::object& rattler_fraction, const py::object& forces,
                 const std::string& bulk_bracket, bool extrapolate) {
  const py::module_ numpy = py::module_::import("numpy");
  const bool excludes_rattlers = !rattler_fraction.is_none();
  const py::tuple broadcast = numpy.attr("broadcast_arrays")(
      numpy.attr("asarray")(z, "float64"), numpy.attr("asarray")(phi, "float64"), numpy.attr("asarray")(p0, "float64"),
      numpy.attr("asarray")(excludes_rattlers ? rattler_fraction : py::float_(0.0), "float64"));
  std::array<DoubleArray, 4> inputs;
  for (std::size_t k = 0; k < 4; ++k) inputs[k] = DoubleArray::ensure(numpy.attr("ascontiguousarray")(broadcast[k]));
  const std::vector<py::ssize_t> shape(inputs[0].shape(), inputs[0].shape() + inputs[0].ndim());

  if (bulk_bracket != "corrected" && bulk_bracket != "printed") {
    throw py::value_error("bulk_bracket: must be corrected or printed, got '" + bulk_bracket + "'");
  }
  theory::PredictionRequest request;
  with_name("shear_modulus", [&] { return theory::Material(shear_modulus, 0.2, 1.0); });
  with_name("poisson", [&] { return theory::Material(1.0, poisson, 1.0); });
  with_name("diameter", [&] { return theory::Material(1.0, 0.2, diameter); });
  request.material = theory::Material(shear_modulus, poisson, diameter);
  request.forces = force_average(forces);
  request.bulk_bracket = bulk_bracket == "printed" ? theory::BulkBracket::printed : theory::BulkBracket::corrected;
  request.extrapolation = extrapolate ? theory::Extrapolation::allow : theory::Extrapolation::refuse;

  static const char* const columns[] = {"Z", "phi", "p0_Pa", "P_mean_N", "K_N_N_per_m", "K_T_N_per_m",
                                        "bulk_average_strain_Pa", "shear_average_strain_Pa", "bulk_fluctuation_Pa",
                                        "shear_fluctuation_Pa", "bulk_average_strain_normalised",
                                        "shear_average_strain_normalised", "bulk_fluctuation_normalised",
                                        "shear_fluctuation_normalised", "bulk_fluctuation_over_average_strain",
                                        "shear_fluctuation_over_average_strain"};
  constexpr std::size_t column_count = std::size(columns);
  std::vector<py::array_t<double>> out;
  for (std::size_t c = 0; c < column_count; ++c) out.emplace_back(shape);
  std::vector<double*> data;
  for (auto& a : out) data.push_back(a.mutable_data());
  py::list warnings;
  const double* zs = inputs[0].data();
  const double* phis = inputs[1].data();
  const double* pressures = inputs[2].data();
  const double* rattlers = inputs[3].data();
  for (py::ssize_t i = 0; i < inputs[0].size(); ++i) {
    const double zi = zs[i];
    if (!extrapolate && (zi < theory::fluctuation_z_min - 1e-9 || zi > theory::fluctuation_z_max + 1e-9)) {
      throw py::value_error("z: " + format_number(zi) +
                            " is outside [4, 22/3], the range the pair-fluctuation polynomials were fitted on; "
                            "pass extrapolate=True to use them there");
    }
    request.packing = with_name(excludes_rattlers ? "rattler_fraction" : "z", [&] {
      return excludes_rattlers ? theory::PackingState::excluding_rattlers(zi, phis[i], rattlers[i])
                               : theory::PackingState::counting_every_particle(zi, phis[i]);
    });
    request.pressure = pressures[i];
    const theory::Prediction p = with_name("p0", [&] { return theory::predict(request); });
    const double values[column_count] = {zi,
                                         phis[i],
                                         pressures[i],
                                         p.mean_normal_force,
                                         p.normal_stiffness,
                                         p.tangential_stiffness,
                                         p.average_strain.bulk,
                                         p.average_strain.shear,
                                         p.fluctuation.bulk,
                                         p.fluctuation.shear,
                                         p.normalised.average_strain.bulk,
                                         p.normalised.average_strain.shear,
                                         p.normalised.fluctuation.bulk,
                                         p.normalised.fluctuation.shear,
                                         p.normalised.fluctuation_over_average_strain.bulk,
                                         p.normalised.fluctuation_over_average_strain.shear};
    for (std::size_t c = 0; c < column_count; ++c) data[c][i] = values[c];
    warnings.append(py::cast(p.warnings));
  }
  py::dict result;
  for (std::size_t c = 0; c < column_count; ++c) result[columns[c]] = out[c];
  result["warnings"] = warnings;
  return result;
}

// `granmod fit-forces --format json` for an array of contact forces.
py::object fit_forces(const DoubleArray& forces, const std::vector<std::string>& models, double tail_min,
                      std::size_t bootstrap, std::uint64_t seed) {
  std::vector<stats::Family> families;
  for (const auto& name : models) families.push_back(with_name("models", [&] { return stats::parse_family(name); }));
  if (families.empty()) throw py::value_error("models: name at least one of exponential, gamma, weibull, lognormal, mueth");
  if (!(tail_min >= 0)) throw py::value_error("tail_min: must be >= 0, got " + format_number(tail_min));
  const std::vector<double> values(forces.data(), forces.data() + forces.size());
  stats::BootstrapOptions options;
  options.replicas = bootstrap;
  options.seed = seed;
  std::optional<stats::ForceSample> sample;
  with_name("forces", [&] { sample.emplace(values); return 0; });
  if (sample->size() < 2 || sample->degenerate()) {
    throw py::value_error("forces: " + std::to_string(sample->size()) +
                          " positive force(s), all equal; fitting needs at least two different forces");
  }
  cli::ForceFitReport report;
  {
    py::gil_scoped_release release;
    report = cli::fit_force_sample(*sample, values, families, options, tail_min);
  }
  nlohmann::ordered_json document = cli::force_fit_json(*sample, report);
  document["parameters"] = {{"models", models}, {"tail_min", tail_min}, {"bootstrap", bootstrap}, {"seed", seed},
                            {"ci_level", options.level}, {"granmod_version", GRANMOD_VERSION}};
  return to_python(document);
}

// A packing in memory: the scene (particles, cell, material, contact parameters and springs)
// and what made it. Python sees the particle arrays as numpy views of this storage, so edits
// in place reach the analyses and write_packing without a copy.
struct Packing {
  dem::PackingData data;
  std::string source;  // the file it was read from; empty when built from arrays
};

// Library errors named after the thing they concern (a file or an argument).
dem::Scene validated_copy(const Packing& packing) {
  const std::string name = packing.source.empty() ? std::string("packing") : packing.source;
  try {
    dem::validate_scene(packing.data.scene);
  } catch (const InvalidArgument& error) {
    throw py::value_error(name + ": " + error.what());
  }
  return packing.data.scene;
}

std::shared_ptr<Packing> read_packing(const py::object& path) {
  auto packing = std::make_shared<Packing>();
  packing->source = py::str(py::module_::import("os").attr("fspath")(path));
  try {
    packing->data = dem::read_packing(packing->source);  // its messages name the file
  } catch (const InvalidArgument& error) {
    throw py::value_error(error.what());
  }
  return packing;
}

// What the analyses take: a Packing, or the path of a packing file. The scene to analyse is a
// copy, so Python may go on editing while the GIL is released.
struct SceneToAnalyse {
  dem::Scene scene;
  std::string source;  // the file; empty for a packing built in Python
  std::string name() const { return source.empty() ? "packing" : source; }
  nlohmann::ordered_json file() const { return source.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(source); }
};

SceneToAnalyse scene_to_analyse(const py::object& packing) {
  if (py::isinstance<Packing>(packing)) {
    const Packing& p = packing.cast<const Packing&>();
    return {validated_copy(p), p.source};
  }
  const auto loaded = read_packing(packing);
  return {std::move(loaded->data.scene), loaded->source};
}

// The contacts of a scene as measured under the law its friction implies, indexed like the
// scene's own particles (the engine keeps its own, spatial, order; the ids map it back).
std::vector<dem::ContactRecord> measured_contacts(const dem::Scene& scene) {
  dem::MeasuredScene measured = dem::measure_scene(scene);
  std::unordered_map<std::uint64_t, std::uint32_t> index_of_id;
  for (std::size_t i = 0; i < scene.particles.id.size(); ++i) index_of_id[scene.particles.id[i]] = static_cast<std::uint32_t>(i);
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

dem::Cell cell_from(const py::object& lattice) {
  const auto a = DoubleArray::ensure(lattice);
  if (!a || a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3) {
    throw py::value_error("lattice: must be a 3x3 array whose columns are the cell vectors (m)");
  }
  dem::Mat3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.m[r][c] = a.at(r, c);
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
    p.id = column_from<std::uint64_t>("id", ids, n);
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
    const auto first = column_from<std::int64_t>("springs['first']", s["first"], std::nullopt);
    const auto second = column_from<std::int64_t>("springs['second']", s["second"], first.size());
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
  std::vector<std::uint32_t> first, second;
  std::vector<double> overlap, normal_force;
  std::vector<dem::Vec3> branch, force, tangential;
  for (const auto& c : contacts) {
    first.push_back(c.first);
    second.push_back(c.second);
    overlap.push_back(c.overlap);
    normal_force.push_back(c.normal_force);
    branch.push_back(c.branch);
    force.push_back(c.force);
    tangential.push_back(c.tangential_force);
  }
  py::dict out;
  out["first"] = column(first);
  out["second"] = column(second);
  out["overlap"] = column(overlap);
  out["normal_force"] = column(normal_force);
  out["branch"] = vectors(branch);
  out["force"] = vectors(force);
  out["tangential_force"] = vectors(tangential);
  return out;
}

py::dict contacts_of(const Packing& packing) {
  const dem::Scene scene = validated_copy(packing);
  return contact_arrays(with_name(packing.source.empty() ? "packing" : packing.source, [&] { return measured_contacts(scene); }));
}

// write_packing(packing, path): the file `granmod` reads, in the packing's own particle order.
void write_packing(const Packing& packing, const py::object& path) {
  const std::string file = py::str(py::module_::import("os").attr("fspath")(path));
  try {
    cli::require_writable_file("path", file);
  } catch (const cli::UsageError& error) {
    throw py::value_error(error.what());
  }
  const dem::Scene scene = validated_copy(packing);
  const auto contacts = with_name(packing.source.empty() ? "packing" : packing.source, [&] { return measured_contacts(scene); });
  dem::write_packing(file, scene, contacts, packing.data.provenance_json);
}

dem::LinearSolver linear_solver(const std::string& name) {
  if (name == "auto") return dem::LinearSolver::automatic;
  if (name == "cholmod-minres") return dem::LinearSolver::cholmod_minres;
  if (name == "ldlt") return dem::LinearSolver::ldlt;
  if (name == "cg") return dem::LinearSolver::conjugate_gradient;
  throw py::value_error("solver: must be auto, cholmod-minres, ldlt or cg, got '" + name + "'");
}

int thread_count(int threads) {
  if (threads < 1 || threads > 1024) throw py::value_error("threads: must be in [1, 1024], got " + std::to_string(threads));
  return threads;
}

// `granmod probe FILE --linear --format json`.
py::object linear_response(const py::object& packing, const std::string& solver, int threads) {
  dem::LinearResponseOptions options;
  options.solver = linear_solver(solver);
  options.threads = thread_count(threads);
  const SceneToAnalyse input = scene_to_analyse(packing);
  dem::LinearResponse r;
  {
    py::gil_scoped_release release;
    r = with_name(input.name(), [&] { return dem::linear_response(input.scene, options); });
  }
  nlohmann::ordered_json document = cli::linear_response_json(r);
  document["rotations"] = options.rotations;
  document["parameters"] = {{"file", input.file()}, {"threads", options.threads}, {"granmod_version", GRANMOD_VERSION}};
  return to_python(document);
}

dem::ProbeOptions probe_options(const std::optional<double>& strain, double tolerance, int threads, bool central,
                                double max_steps) {
  dem::ProbeOptions options;
  if (strain) {
    if (*strain == 0 || !(std::abs(*strain) < 0.1)) {
      throw py::value_error("strain: must be non-zero with |E| < 0.1, got " + format_number(*strain));
    }
    options.strain = strain;
  }
  if (!(tolerance > 0 && tolerance < 1)) throw py::value_error("tolerance: must be in (0, 1), got " + format_number(tolerance));
  if (!(max_steps >= 1 && max_steps <= 1e15)) throw py::value_error("max_steps: must be in [1, 1e15], got " + format_number(max_steps));
  options.unbalanced_tolerance = tolerance;
  options.threads = thread_count(threads);
  options.central_difference = central;
  options.max_steps_per_stage = static_cast<std::uint64_t>(max_steps);
  return options;
}

// `granmod probe FILE --mode volume|shear|tensor --format json`.
py::object probe(const py::object& packing, const std::string& mode, const std::optional<double>& strain,
                 double tolerance, int threads, bool central, double max_steps) {
  if (mode != "volume" && mode != "shear" && mode != "tensor") {
    throw py::value_error("mode: must be volume, shear or tensor, got '" + mode + "'");
  }
  dem::ProbeOptions options = probe_options(strain, tolerance, threads, central, max_steps);
  options.mode = mode == "shear" ? dem::ProbeMode::shear : dem::ProbeMode::volume;
  const SceneToAnalyse input = scene_to_analyse(packing);
  nlohmann::ordered_json document;
  std::string friction;
  {
    py::gil_scoped_release release;
    if (mode == "tensor") {
      const auto t = with_name(input.name(), [&] { return dem::run_tensor_probe(input.scene, options); });
      document = cli::tensor_probe_json(t);
      document["mode"] = "tensor";
    } else {
      const auto result = with_name(input.name(), [&] { return dem::run_probe(input.scene, options); });
      document = cli::probe_json(result);
      friction = result.friction_model;
    }
  }
  document["parameters"] = {{"file", input.file()}, {"tolerance", options.unbalanced_tolerance},
                            {"threads", options.threads}, {"central_difference", options.central_difference},
                            {"granmod_version", GRANMOD_VERSION}};
  if (!friction.empty()) document["parameters"]["friction"] = friction;
  return to_python(document);
}

// `granmod probe FILE --ladder --format json`. `progress`, if given, is called with a dict
// (rung, index, count, elapsed_seconds) before each rung.
py::object ladder(const py::object& packing, const std::string& solver, double tolerance, int threads, double max_steps,
                  const py::object& progress) {
  dem::LadderOptions options;
  options.probe = probe_options(std::nullopt, tolerance, threads, false, max_steps);
  options.linear.solver = linear_solver(solver);
  options.linear.threads = options.probe.threads;
  const SceneToAnalyse input = scene_to_analyse(packing);
  constexpr int rung_count = 7;  // theory x2, the three networks, linear response, nonlinear
  int rung_index = 0;
  const auto start = std::chrono::steady_clock::now();
  if (!progress.is_none()) {
    options.on_rung = [&](const std::string& model) {
      const py::gil_scoped_acquire acquire;
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      progress(py::dict(py::arg("rung") = model, py::arg("index") = rung_index++, py::arg("count") = rung_count,
                        py::arg("elapsed_seconds") = elapsed));
    };
  }
  dem::Ladder result;
  {
    py::gil_scoped_release release;
    result = with_name(input.name(), [&] { return dem::run_ladder(input.scene, options); });
  }
  nlohmann::ordered_json document = cli::ladder_json(result, input.scene.particles.size());
  document["parameters"] = {{"file", input.file()}, {"tolerance", options.probe.unbalanced_tolerance},
                            {"threads", options.probe.threads}, {"granmod_version", GRANMOD_VERSION}};
  return to_python(document);
}

double in_open_interval(const char* name, double value, double low, double high) {
  if (!(value > low && value < high)) {
    throw py::value_error(std::string(name) + ": must be in (" + format_number(low) + ", " + format_number(high) +
                          "), got " + format_number(value));
  }
  return value;
}

// `granmod pack --out OUT --format json`: the same checks, the same file, the same summary.
// `progress`, if given, is called with a dict at each of the preparation's progress reports.
py::object pack(const std::string& out, std::size_t n, double p0, double mu_prep, std::uint64_t seed, int threads,
                double phi0, double pressure_tolerance, double deviatoric_tolerance, double unbalanced_tolerance,
                double max_steps, const py::object& progress) {
  dem::PreparationOptions options;
  if (n < dem::smallest_packing || n > 100'000'000) {
    throw py::value_error("n: must be in [" + std::to_string(dem::smallest_packing) + ", 1e8], got " + std::to_string(n));
  }
  options.particles = n;
  if (!cli::accepted_pressure(p0)) {
    throw py::value_error("p0: must be in " + cli::pressure_range() + " Pa, got " + format_number(p0));
  }
  options.pressure = p0;
  if (!(mu_prep >= 0) || !std::isfinite(mu_prep)) throw py::value_error("mu_prep: must be >= 0, got " + format_number(mu_prep));
  options.preparation_friction = mu_prep;
  options.seed = seed;
  options.threads = thread_count(threads);
  options.initial_solid_fraction = in_open_interval("phi0", phi0, 0.0, 0.45);
  options.tolerances.pressure = in_open_interval("pressure_tolerance", pressure_tolerance, 0.0, 1.0);
  options.tolerances.deviatoric = in_open_interval("deviatoric_tolerance", deviatoric_tolerance, 0.0, 1.0);
  options.tolerances.unbalanced = in_open_interval("unbalanced_tolerance", unbalanced_tolerance, 0.0, 1.0);
  if (!(max_steps >= 1 && max_steps <= 1e15)) throw py::value_error("max_steps: must be in [1, 1e15], got " + format_number(max_steps));
  options.max_steps = static_cast<std::uint64_t>(max_steps);
  try {
    cli::require_writable_file("out", out);
  } catch (const cli::UsageError& error) {
    throw py::value_error(error.what());
  }
  std::function<void(const dem::PreparationProgress&)> report;
  if (!progress.is_none()) {
    report = [&progress](const dem::PreparationProgress& p) {
      const py::gil_scoped_acquire acquire;
      progress(py::dict(py::arg("stage") = p.stage, py::arg("outer_iteration") = p.outer_iteration,
                        py::arg("pressure") = p.pressure, py::arg("solid_fraction") = p.solid_fraction,
                        py::arg("coordination") = p.coordination,
                        py::arg("unbalanced_force_ratio") = p.unbalanced_force_ratio, py::arg("steps") = p.steps,
                        py::arg("steps_per_second") = p.steps_per_second));
    };
  }
  nlohmann::ordered_json summary;
  {
    py::gil_scoped_release release;
    summary = with_name("pack", [&] { return cli::make_packing(options, out, report); });
  }
  return to_python(summary);
}

// predict, fit_forces and pack: the theory, the force fits and the preparation.
void bind_theory_and_pack(py::module_& m) {
  m.def("predict", &predict, py::arg("z"), py::arg("phi") = 0.64, py::arg("p0") = 1e5, py::kw_only(),
        py::arg("shear_modulus") = 29e9, py::arg("poisson") = 0.2, py::arg("diameter") = 2e-4,
        py::arg("rattler_fraction") = py::none(), py::arg("forces") = "exponential",
        py::arg("bulk_bracket") = "corrected", py::arg("extrapolate") = false,
        "Predicted moduli (SPEC 2-4) for Z, phi, p0 (Pa): scalars or arrays, broadcast like numpy.\n"
        "Returns a dict of arrays named like the columns of `granmod predict --format csv`, plus\n"
        "'warnings' (a list per point). rattler_fraction (x0, scalar or array): z is then Z*.\n"
        "forces: 'exponential', 'uniform', 'gamma:K', 'factor:S' or a stiffness factor S (a number,\n"
        "such as fit_forces(...)['stiffness_factor']['sample']). Raises ValueError on bad input.");
  m.def("pack", &pack, py::arg("out"), py::kw_only(), py::arg("n") = 1000, py::arg("p0") = 1e5, py::arg("mu_prep"),
        py::arg("seed") = 1, py::arg("threads") = 1, py::arg("phi0") = 0.3, py::arg("pressure_tolerance") = 1e-3,
        py::arg("deviatoric_tolerance") = 1e-3, py::arg("unbalanced_tolerance") = 1e-4, py::arg("max_steps") = 2e7,
        py::arg("progress") = py::none(),
        "Makes a packing (`granmod pack`): n spheres of the paper's glass compressed to p0 (Pa) with\n"
        "preparation friction mu_prep, written to `out`; returns the summary of `granmod pack --format json`\n"
        "(summary['converged'] says whether every tolerance was met). progress: a callable taking a dict\n"
        "(stage, steps, pressure, coordination, ...) at each progress report.");
  m.def("fit_forces", &fit_forces, py::arg("forces"), py::kw_only(),
        py::arg("models") = std::vector<std::string>{"exponential", "gamma", "weibull", "lognormal", "mueth"},
        py::arg("tail_min") = 1.0, py::arg("bootstrap") = 100, py::arg("seed") = 1,
        "Fits force-law families to an array of contact forces (any unit; fits are of f = P / mean):\n"
        "the content of `granmod fit-forces --format json` as Python objects.");
}

// The Packing class: numpy views of a packing in memory.
void bind_packing(py::module_& m) {
  py::class_<Packing, std::shared_ptr<Packing>>(m, "Packing", R"(A packing: spheres in a periodic cell, with material, contact parameters and springs. SI units.

Packing(position, radius, lattice, *, velocity=None, angular_velocity=None, id=None,
        shear_modulus=29e9, poisson=0.2, density=2500.0, friction=0.0, springs=None, provenance=None)
builds one from arrays: position (N, 3) m, radius (N,) m, lattice 3x3 m whose columns are the cell
vectors; velocity, angular_velocity (N, 3) (zero if None); id (N,) distinct integers (0..N-1 if None);
springs: None (no tangential springs) or a dict of 'first', 'second' (particle indices) and
'tangential_force' (M, 3) N. read_packing(path) reads one from a file.

position, velocity, angular_velocity, radius and id are numpy views of the packing's own storage:
edits in place (p.position[:, 0] += 1e-9) reach write_packing and the analyses, which check the
packing before use and raise ValueError naming what is wrong. Assigning an array of the same shape
copies into that storage (views taken before stay valid); the particle count is fixed.)")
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
          "position", [](py::object self) { return vector_view(self.cast<Packing&>().data.scene.particles.position, self); },
          [](Packing& p, const py::object& v) { assign_vectors("position", p.data.scene.particles.position, v); },
          "(N, 3) float64 view, m")
      .def_property(
          "velocity", [](py::object self) { return vector_view(self.cast<Packing&>().data.scene.particles.velocity, self); },
          [](Packing& p, const py::object& v) { assign_vectors("velocity", p.data.scene.particles.velocity, v); },
          "(N, 3) float64 view, m/s")
      .def_property(
          "angular_velocity", [](py::object self) { return vector_view(self.cast<Packing&>().data.scene.particles.angular_velocity, self); },
          [](Packing& p, const py::object& v) { assign_vectors("angular_velocity", p.data.scene.particles.angular_velocity, v); },
          "(N, 3) float64 view, rad/s")
      .def_property(
          "radius", [](py::object self) { return column_view(self.cast<Packing&>().data.scene.particles.radius, self); },
          [](Packing& p, const py::object& v) { assign_column<double>("radius", p.data.scene.particles.radius, v); },
          "(N,) float64 view, m")
      .def_property(
          "id", [](py::object self) { return column_view(self.cast<Packing&>().data.scene.particles.id, self); },
          [](Packing& p, const py::object& v) { assign_column<std::uint64_t>("id", p.data.scene.particles.id, v); },
          "(N,) uint64 view: each particle's stable identity")
      .def_property(
          "lattice", [](const Packing& p) { return lattice_of(p.data.scene.cell); },
          [](Packing& p, const py::object& lattice) { p.data.scene.cell = cell_from(lattice); },
          "3x3 array (a copy), columns are the cell vectors, m; assign a new one to change the cell")
      .def_property_readonly("volume", [](const Packing& p) { return p.data.scene.cell.volume(); }, "cell volume, m^3")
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
          [](const Packing& p) { return py::module_::import("json").attr("loads")(p.data.provenance_json.empty() ? "{}" : p.data.provenance_json); },
          "dict: what made the packing (command, parameters, seed, measures)")
      .def_property_readonly("source", [](const Packing& p) { return p.source.empty() ? py::object(py::none()) : py::object(py::str(p.source)); },
                             "the file it was read from, or None")
      .def("contacts", &contacts_of,
           "The contacts as measured under the packing's law, as a dict of arrays: first, second (particle\n"
           "indices), overlap m, normal_force N, branch (M, 3) m, force (M, 3) N on `second`, tangential_force.")
      .def("copy", [](const Packing& p) { return std::make_shared<Packing>(p); }, "An independent copy.")
      .def("write", &write_packing, py::arg("path"), "write_packing(self, path).");

}

// Packing files and the analyses of a packing.
void bind_files_and_analyses(py::module_& m) {
  m.def("read_packing", &read_packing, py::arg("path"),
        "Reads a granmod packing file (str or path-like) into a Packing. Raises ValueError naming the file.");
  m.def("write_packing", &write_packing, py::arg("packing"), py::arg("path"),
        "Writes a Packing as a granmod packing file (atomically), in the packing's own particle order,\n"
        "with its contacts measured under its law; every granmod command reads it.");

  m.def("linear_response", &linear_response, py::arg("packing"), py::kw_only(), py::arg("solver") = "auto",
        py::arg("threads") = 1,
        "The exact linear response of a Packing or packing file: `granmod probe FILE --linear --format json`.");
  m.def("probe", &probe, py::arg("packing"), py::kw_only(), py::arg("mode") = "volume", py::arg("strain") = py::none(),
        py::arg("tolerance") = 1e-4, py::arg("threads") = 1, py::arg("central") = false, py::arg("max_steps") = 2e6,
        "A strain probe of a Packing or packing file: `granmod probe FILE --mode MODE --format json`.");
  m.def("ladder", &ladder, py::arg("packing"), py::kw_only(), py::arg("solver") = "auto", py::arg("tolerance") = 1e-4,
        py::arg("threads") = 1, py::arg("max_steps") = 2e6, py::arg("progress") = py::none(),
        "The ladder of models on a Packing or packing file: `granmod probe FILE --ladder --format json`.\n"
        "progress: a callable taking a dict (rung, index, count, elapsed_seconds) before each rung.");
}

}  // namespace

PYBIND11_MODULE(granmod, m) {
  m.doc() = "granmod: elasticity of granular sphere packings (theory, force fits, packing analyses). SI units.";
  m.attr("__version__") = GRANMOD_VERSION;
  bind_theory_and_pack(m);
  bind_packing(m);  // before the functions that take or return a Packing, for their signatures
  bind_files_and_analyses(m);
}
