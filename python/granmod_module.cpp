// `import granmod`: the theory, the force fits and the packing analyses from Python, numpy in
// and out. The module binds the libraries; the documents it returns are the same JSON the
// command line prints (tools/granmod/*_reports), turned into Python objects.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "atomic_file.hpp"
#include "cli_support.hpp"
#include "fit_reports.hpp"
#include "granmod/dem/engine.hpp"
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

dem::PackingData load(const std::string& path) {
  try {
    return dem::read_packing(path);  // its messages name the file
  } catch (const InvalidArgument& error) {
    throw py::value_error(error.what());
  }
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

// A packing file as numpy arrays: particles, the contacts as measured under the file's law,
// the cell (lattice vectors as columns), material and contact parameters.
py::dict read_packing(const std::string& path) {
  const dem::PackingData data = load(path);
  const dem::Scene& scene = data.scene;
  std::vector<dem::ContactRecord> contacts;
  if (scene.contact.friction > 0) {
    contacts = dem::Engine<dem::HertzMindlinCoulomb>(scene, {}).contacts();
  } else {
    contacts = dem::Engine<dem::FrictionlessHertz>(scene, {}).contacts();
  }
  py::dict particles;
  particles["id"] = py::array_t<std::uint64_t>(static_cast<py::ssize_t>(scene.particles.id.size()), scene.particles.id.data());
  particles["position"] = vectors(scene.particles.position);
  particles["velocity"] = vectors(scene.particles.velocity);
  particles["angular_velocity"] = vectors(scene.particles.angular_velocity);
  particles["radius"] = py::array_t<double>(static_cast<py::ssize_t>(scene.particles.radius.size()), scene.particles.radius.data());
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
  const auto count = static_cast<py::ssize_t>(contacts.size());
  py::dict contact_arrays;
  contact_arrays["first"] = py::array_t<std::uint32_t>(count, first.data());
  contact_arrays["second"] = py::array_t<std::uint32_t>(count, second.data());
  contact_arrays["overlap"] = py::array_t<double>(count, overlap.data());
  contact_arrays["normal_force"] = py::array_t<double>(count, normal_force.data());
  contact_arrays["branch"] = vectors(branch);
  contact_arrays["force"] = vectors(force);
  contact_arrays["tangential_force"] = vectors(tangential);
  py::array_t<double> lattice({py::ssize_t{3}, py::ssize_t{3}});
  auto l = lattice.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < 3; ++r)
    for (py::ssize_t c = 0; c < 3; ++c) l(r, c) = scene.cell.lattice().m[r][c];
  py::dict result;
  result["particles"] = particles;
  result["contacts"] = contact_arrays;
  result["lattice"] = lattice;
  result["volume"] = scene.cell.volume();
  result["material"] = py::dict(py::arg("shear_modulus") = scene.material.elastic.shear_modulus(),
                                py::arg("poisson") = scene.material.elastic.poisson_ratio(),
                                py::arg("diameter") = scene.material.elastic.diameter(),
                                py::arg("density") = scene.material.density);
  result["friction"] = scene.contact.friction;
  result["provenance"] = data.provenance_json.empty() ? py::object(py::none())
                                                      : py::module_::import("json").attr("loads")(data.provenance_json);
  return result;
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
py::object linear_response(const std::string& path, const std::string& solver, int threads) {
  dem::LinearResponseOptions options;
  options.solver = linear_solver(solver);
  options.threads = thread_count(threads);
  const dem::PackingData data = load(path);
  dem::LinearResponse r;
  {
    py::gil_scoped_release release;
    r = with_name(path, [&] { return dem::linear_response(data.scene, options); });
  }
  nlohmann::ordered_json document = cli::linear_response_json(r);
  document["rotations"] = options.rotations;
  document["parameters"] = {{"file", path}, {"threads", options.threads}, {"granmod_version", GRANMOD_VERSION}};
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
py::object probe(const std::string& path, const std::string& mode, const std::optional<double>& strain, double tolerance,
                 int threads, bool central, double max_steps) {
  if (mode != "volume" && mode != "shear" && mode != "tensor") {
    throw py::value_error("mode: must be volume, shear or tensor, got '" + mode + "'");
  }
  dem::ProbeOptions options = probe_options(strain, tolerance, threads, central, max_steps);
  options.mode = mode == "shear" ? dem::ProbeMode::shear : dem::ProbeMode::volume;
  const dem::PackingData data = load(path);
  nlohmann::ordered_json document;
  std::string friction;
  {
    py::gil_scoped_release release;
    if (mode == "tensor") {
      const auto t = with_name(path, [&] { return dem::run_tensor_probe(data.scene, options); });
      document = cli::tensor_probe_json(t);
      document["mode"] = "tensor";
    } else {
      const auto result = with_name(path, [&] { return dem::run_probe(data.scene, options); });
      document = cli::probe_json(result);
      friction = result.friction_model;
    }
  }
  document["parameters"] = {{"file", path}, {"tolerance", options.unbalanced_tolerance}, {"threads", options.threads},
                            {"central_difference", options.central_difference}, {"granmod_version", GRANMOD_VERSION}};
  if (!friction.empty()) document["parameters"]["friction"] = friction;
  return to_python(document);
}

// `granmod probe FILE --ladder --format json`.
py::object ladder(const std::string& path, const std::string& solver, double tolerance, int threads, double max_steps) {
  dem::LadderOptions options;
  options.probe = probe_options(std::nullopt, tolerance, threads, false, max_steps);
  options.linear.solver = linear_solver(solver);
  options.linear.threads = options.probe.threads;
  const dem::PackingData data = load(path);
  dem::Ladder result;
  {
    py::gil_scoped_release release;
    result = with_name(path, [&] { return dem::run_ladder(data.scene, options); });
  }
  nlohmann::ordered_json document = cli::ladder_json(result, data.scene.particles.size());
  document["parameters"] = {{"file", path}, {"tolerance", options.probe.unbalanced_tolerance},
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

}  // namespace

PYBIND11_MODULE(granmod, m) {
  m.doc() = "granmod: elasticity of granular sphere packings (theory, force fits, packing analyses). SI units.";
  m.attr("__version__") = GRANMOD_VERSION;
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
  m.def("read_packing", &read_packing, py::arg("path"),
        "A granmod packing file as numpy arrays: particles (id, position (N, 3) m, velocity, angular_velocity,\n"
        "radius), contacts as measured under the file's law (first, second, overlap m, normal_force N,\n"
        "branch, force, tangential_force), lattice (3x3, columns are the cell vectors, m), volume,\n"
        "material, friction, provenance.");
  m.def("linear_response", &linear_response, py::arg("path"), py::kw_only(), py::arg("solver") = "auto",
        py::arg("threads") = 1,
        "The exact linear response of a packing file: `granmod probe PATH --linear --format json`.");
  m.def("probe", &probe, py::arg("path"), py::kw_only(), py::arg("mode") = "volume", py::arg("strain") = py::none(),
        py::arg("tolerance") = 1e-4, py::arg("threads") = 1, py::arg("central") = false, py::arg("max_steps") = 2e6,
        "A strain probe of a packing file: `granmod probe PATH --mode MODE --format json`.");
  m.def("ladder", &ladder, py::arg("path"), py::kw_only(), py::arg("solver") = "auto", py::arg("tolerance") = 1e-4,
        py::arg("threads") = 1, py::arg("max_steps") = 2e6,
        "The ladder of models on a packing file: `granmod probe PATH --ladder --format json`.");
}
