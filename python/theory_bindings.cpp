// The Python module's theory (predict), force fits (fit_forces) and preparation (pack).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/base/limits.hpp"
#include "granmod/dem/materials.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/prepare.hpp"
#include "granmod/io/writable.hpp"
#include "granmod/stats/force_laws.hpp"
#include "granmod/stats/force_sample.hpp"
#include "granmod/theory/fluctuation.hpp"
#include "granmod/theory/prediction.hpp"
#include "granmod/theory/refit.hpp"
#include "granmod/workflows/force_fit_report.hpp"
#include "granmod/workflows/make_packing.hpp"
#include "granmod/workflows/prediction_columns.hpp"
#include "granmod/workflows/refit_file.hpp"
#include "granmod/workflows/scene_request.hpp"
#include "module_support.hpp"

namespace granmod::python {

namespace {

theory::ForceAverage force_average(const py::object& forces) {
  if (py::isinstance<py::float_>(forces) || py::isinstance<py::int_>(forces)) {
    const double factor = forces.cast<double>();
    return with_name("forces",
                     [&] { return theory::ForceAverage::from_factor("factor:" + format_number(factor), factor); });
  }
  const std::string text = py::str(forces);
  return with_name("forces", [&] { return theory::parse_force_average(text); });
}

// A refit of fit-theory (brackets=): four more columns, as predict --brackets gives.
std::optional<theory::RefitTheory> read_brackets(const py::object& brackets) {
  if (brackets.is_none()) return std::nullopt;
  try {
    require_existing_path("brackets", py::str(brackets));
    return workflows::read_refit_file("brackets", py::str(brackets));
  } catch (const granmod::InputError& error) {
    throw py::value_error(error.what());
  }
}

// The command line's range for p0 (predict_command.cpp): a micropascal up to the grains' modulus.
double checked_pressure(double p0, double shear_modulus) {
  if (!(p0 >= limits::smallest_prediction_pressure && p0 < shear_modulus)) {
    throw py::value_error("p0: must be in [" + format_number(limits::smallest_prediction_pressure) + ", " +
                          format_number(shear_modulus) + ") Pa (up to the grains' shear modulus), got " +
                          format_number(p0));
  }
  return p0;
}

// SPEC 2-4 over broadcast arrays of Z, phi, p0 (and x0): the columns of `granmod predict
// --format csv`, each an array of the broadcast shape, and the warnings per point.
// The grains' constants: the preset's where not given (dem/materials.hpp).
theory::Material grain_material(const std::string& material, std::optional<double> shear_modulus,
                                std::optional<double> poisson, double diameter) {
  const auto preset = dem::material_preset(material);
  if (!preset) throw py::value_error("material: must be one of " + dem::material_preset_names() + ", got " + material);
  const double mu = shear_modulus.value_or(preset->material.elastic.shear_modulus());
  const double nu = poisson.value_or(preset->material.elastic.poisson_ratio());
  with_name("shear_modulus", [&] { return theory::Material(mu, 0.2, 1.0); });
  with_name("poisson", [&] { return theory::Material(1.0, nu, 1.0); });
  with_name("diameter", [&] { return theory::Material(1.0, 0.2, diameter); });
  return theory::Material(mu, nu, diameter);
}

py::dict predict(const py::object& z, const py::object& phi, const py::object& p0, const std::string& material,
                 std::optional<double> shear_modulus, std::optional<double> poisson, double diameter,
                 const py::object& rattler_fraction, const py::object& forces, const std::string& bulk_bracket,
                 bool extrapolate, const py::object& brackets, workflows::SceneRequest sizes) {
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
  request.material = grain_material(material, shear_modulus, poisson, diameter);
  if (!sizes.radii && sizes.sizes != "file") sizes.diameter = diameter;
  try {
    request.sizes = workflows::requested_sizes(sizes).moments;  // its messages name the keyword
  } catch (const dem::PreparationOptionError& error) {
    throw py::value_error(error.what());
  }
  request.forces = force_average(forces);
  request.bulk_bracket = bulk_bracket == "printed" ? theory::BulkBracket::printed : theory::BulkBracket::corrected;
  request.extrapolation = extrapolate ? theory::Extrapolation::allow : theory::Extrapolation::refuse;

  const std::optional<theory::RefitTheory> refit = read_brackets(brackets);
  std::vector<std::string> columns(workflows::prediction_columns.begin(), workflows::prediction_columns.end());
  if (refit) columns.insert(columns.end(), workflows::refit_columns.begin(), workflows::refit_columns.end());
  const std::size_t column_count = columns.size();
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
    request.pressure = checked_pressure(pressures[i], request.material.shear_modulus());
    theory::Prediction p = with_name("p0", [&] { return theory::predict(request); });
    const auto values = workflows::prediction_values(zi, phis[i], pressures[i], p);
    for (std::size_t c = 0; c < values.size(); ++c) data[c][i] = values[c];
    if (refit) {
      const workflows::RefitRow row = workflows::refit_row(*refit, zi, pressures[i], p, extrapolate);
      if (row.refused) {
        throw py::value_error("brackets: " + *row.refused +
                              (row.extrapolation_would_help ? "; pass extrapolate=True to use it there" : ""));
      }
      for (std::size_t c = 0; c < row.values.size(); ++c) data[values.size() + c][i] = row.values[c];
    }
    warnings.append(py::cast(p.warnings));
  }
  py::dict result;
  for (std::size_t c = 0; c < column_count; ++c) result[py::str(columns[c])] = out[c];
  result["warnings"] = warnings;
  return result;
}

// `granmod fit-forces --format json` for an array of contact forces.
py::object fit_forces(const DoubleArray& forces, const std::vector<std::string>& models, double tail_min,
                      std::size_t bootstrap, std::uint64_t seed) {
  std::vector<stats::Family> families;
  for (const auto& name : models) {
    families.push_back(with_name("models", [&] { return stats::parse_family(name); }));
    if (std::count(families.begin(), families.end(), families.back()) > 1) {
      throw py::value_error("models: '" + name + "' given twice");
    }
  }
  if (families.empty())
    throw py::value_error("models: name at least one of exponential, gamma, weibull, lognormal, mueth");
  if (!(tail_min >= 0)) throw py::value_error("tail_min: must be >= 0, got " + format_number(tail_min));
  const std::vector<double> values(forces.data(), forces.data() + forces.size());
  if (bootstrap > limits::largest_bootstrap_replicas) {
    throw py::value_error("bootstrap: at most " + std::to_string(limits::largest_bootstrap_replicas) +
                          " replicas, got " + std::to_string(bootstrap));
  }
  stats::BootstrapOptions options;
  options.replicas = bootstrap;
  options.seed = seed;
  std::optional<stats::ForceSample> sample;
  with_name("forces", [&] {
    sample.emplace(values);
    return 0;
  });
  if (sample->size() < 2 || sample->degenerate()) {
    throw py::value_error("forces: " + std::to_string(sample->size()) +
                          " positive force(s), all equal; fitting needs at least two different forces");
  }
  workflows::ForceFitReport report;
  {
    py::gil_scoped_release release;
    report = workflows::fit_force_sample(*sample, values, families, options, tail_min);
  }
  nlohmann::ordered_json document = workflows::force_fit_json(*sample, report);
  document["parameters"] = {{"models", models}, {"tail_min", tail_min},      {"bootstrap", bootstrap},
                            {"seed", seed},     {"ci_level", options.level}, {"granmod_version", GRANMOD_VERSION}};
  return to_python(document);
}

// The preparation's progress reports, given to `progress` as dicts; at each, Ctrl-C (a pending
// KeyboardInterrupt) stops the preparation, which then writes nothing.
std::function<void(const dem::PreparationProgress&)> progress_reports(const py::object& progress) {
  return [progress](const dem::PreparationProgress& p) {
    const py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (progress.is_none()) return;
    progress(py::dict(py::arg("stage") = dem::to_string(p.stage), py::arg("outer_iteration") = p.outer_iteration,
                      py::arg("pressure") = p.pressure, py::arg("solid_fraction") = p.solid_fraction,
                      py::arg("coordination") = p.coordination,
                      py::arg("unbalanced_force_ratio") = p.unbalanced_force_ratio, py::arg("steps") = p.steps,
                      py::arg("steps_per_second") = p.steps_per_second));
  };
}

// `granmod pack`: the same checks and, where `out` is given, the same file. Returns the Packing,
// its provenance the file's (the summary of `pack --format json` under "result").
std::shared_ptr<Packing> pack(const std::optional<std::string>& out, std::optional<std::size_t> n, double p0,
                              double mu_prep, std::uint64_t seed, int threads, double phi0, double pressure_tolerance,
                              double deviatoric_tolerance, double unbalanced_tolerance, double max_steps,
                              const py::object& progress, const workflows::SceneRequest& scene,
                              const py::object& start) {
  dem::PreparationOptions options;
  options.particles = n.value_or(options.particles);
  try {
    workflows::apply_scene_request(scene, options, n.has_value());  // its messages name the keyword
  } catch (const dem::PreparationOptionError& error) {
    throw py::value_error(error.what());
  }
  if (!start.is_none()) {  // `pack --from`: the start's particles, sizes and springs
    if (!py::isinstance<Packing>(start))
      throw py::value_error("start: must be a Packing (read_packing(path) for a file)");
    if (scene.sizes != "identical" || scene.radii || scene.diameter)
      throw py::value_error("start: the packing's own sizes are used; sizes, diameter and radii do not go with it");
    const Packing& from = start.cast<const Packing&>();
    options.start = validated_copy(from);
    if (n && *n != options.start->particles.size())
      throw py::value_error("n: the start has " + std::to_string(options.start->particles.size()) + " spheres");
    options.particles = options.start->particles.size();
    options.start_source = from.source.empty() ? "a Packing (Python)" : from.source;
  }
  options.pressure = p0;
  options.preparation_friction = mu_prep;
  options.seed = seed;
  options.threads = thread_count(threads);
  options.initial_solid_fraction = phi0;
  options.tolerances.pressure = pressure_tolerance;
  options.tolerances.deviatoric = deviatoric_tolerance;
  options.tolerances.unbalanced = unbalanced_tolerance;
  if (!(max_steps >= 1 && max_steps <= 1e15 && max_steps == std::floor(max_steps)))
    throw py::value_error("max_steps: must be a whole number in [1, 1e15], got " + format_number(max_steps));
  options.max_steps = static_cast<std::uint64_t>(max_steps);
  try {
    dem::validate_preparation_options(options);  // its messages name the keyword
    if (out) io::require_writable_file("out", *out);
  } catch (const dem::PreparationOptionError& error) {
    throw py::value_error(error.what());
  } catch (const granmod::InputError& error) {
    throw py::value_error(error.what());
  }
  const auto report = progress_reports(progress);
  auto packing = std::make_shared<Packing>();
  {
    py::gil_scoped_release release;
    const auto made = with_name("pack", [&] { return workflows::make_packing(options, out.value_or(""), report); });
    // The file's text, so that the Packing holds the file's numbers and order.
    packing->data = dem::parse_packing(made.file_text, "pack");
  }
  packing->source = out.value_or("");
  return packing;
}

}  // namespace

// predict, fit_forces and pack: the theory, the force fits and the preparation.
void bind_theory_and_pack(py::module_& m) {
  m.def(
      "predict",
      [](const py::object& z, const py::object& phi, const py::object& p0, const std::string& material,
         std::optional<double> shear_modulus, std::optional<double> poisson, double diameter,
         const py::object& rattler_fraction, const py::object& forces, const std::string& bulk_bracket,
         bool extrapolate, const py::object& brackets, const std::string& sizes, std::optional<double> size_ratio,
         std::optional<double> large_fraction, std::optional<double> size_width, std::optional<double> size_truncation,
         std::optional<std::vector<double>> radii) {
        workflows::SceneRequest scene;
        scene.sizes = sizes;
        scene.size_ratio = size_ratio;
        scene.large_fraction = large_fraction;
        scene.size_width = size_width;
        scene.size_truncation = size_truncation;
        scene.radii = std::move(radii);
        return predict(z, phi, p0, material, shear_modulus, poisson, diameter, rattler_fraction, forces, bulk_bracket,
                       extrapolate, brackets, std::move(scene));
      },
      py::arg("z"), py::arg("phi") = 0.64, py::arg("p0") = 1e5, py::kw_only(), py::arg("material") = "glass",
      py::arg("shear_modulus") = py::none(), py::arg("poisson") = py::none(), py::arg("diameter") = 2e-4,
      py::arg("rattler_fraction") = py::none(), py::arg("forces") = "exponential",
      py::arg("bulk_bracket") = "corrected", py::arg("extrapolate") = false, py::arg("brackets") = py::none(),
      py::arg("sizes") = "identical", py::arg("size_ratio") = py::none(), py::arg("large_fraction") = py::none(),
      py::arg("size_width") = py::none(), py::arg("size_truncation") = py::none(), py::arg("radii") = py::none(),
      "Predicted moduli (SPEC 2-4) for Z, phi, p0 (Pa): scalars or arrays, broadcast like numpy.\n"
      "material: 'glass' (the paper's), 'steel' or 'quartz'; shear_modulus (Pa) and poisson override it.\n"
      "Returns a dict of arrays named like the columns of `granmod predict --format csv`, plus\n"
      "'warnings' (a list per point). rattler_fraction (x0, scalar or array): z is then Z*.\n"
      "forces: 'exponential', 'uniform', 'gamma:K', 'factor:S' or a stiffness factor S (a number,\n"
      "such as fit_forces(...)['stiffness_factor']['sample']). brackets: a refit file of\n"
      "`granmod fit-theory --out` (path): adds bulk_refit_Pa, shear_iso_refit_Pa and their normalised\n"
      "values, refused outside its data unless extrapolate. sizes ('two', 'uniform', 'lognormal',\n"
      "'file' with radii in m) with size_ratio, large_fraction, size_width, size_truncation as for\n"
      "pack: unequal spheres, the identical spheres' moduli times 'size_factor' (diameter the\n"
      "number mean). Raises ValueError on bad input.");
  const dem::PreparationOptions defaults;
  m.def(
      "pack",
      [](const std::optional<std::string>& out, std::optional<std::size_t> n, double p0, double mu_prep,
         std::uint64_t seed, int threads, double phi0, double pressure_tolerance, double deviatoric_tolerance,
         double unbalanced_tolerance, double max_steps, const py::object& progress, const std::string& material,
         std::optional<double> shear_modulus, std::optional<double> poisson, std::optional<double> density,
         const std::string& sizes, std::optional<double> diameter, std::optional<double> size_ratio,
         std::optional<double> large_fraction, std::optional<double> size_width, std::optional<double> size_truncation,
         std::optional<std::vector<double>> radii, const py::object& start) {
        const workflows::SceneRequest scene{material,   shear_modulus,   poisson,         density,
                                            sizes,      diameter,        size_ratio,      large_fraction,
                                            size_width, size_truncation, std::move(radii)};
        return pack(out, n, p0, mu_prep, seed, threads, phi0, pressure_tolerance, deviatoric_tolerance,
                    unbalanced_tolerance, max_steps, progress, scene, start);
      },
      py::arg("out") = py::none(), py::kw_only(), py::arg("n") = py::none(), py::arg("p0") = defaults.pressure,
      py::arg("mu_prep"), py::arg("seed") = defaults.seed, py::arg("threads") = defaults.threads,
      py::arg("phi0") = defaults.initial_solid_fraction, py::arg("pressure_tolerance") = defaults.tolerances.pressure,
      py::arg("deviatoric_tolerance") = defaults.tolerances.deviatoric,
      py::arg("unbalanced_tolerance") = defaults.tolerances.unbalanced,
      py::arg("max_steps") = static_cast<double>(defaults.max_steps), py::arg("progress") = py::none(),
      py::arg("material") = "glass", py::arg("shear_modulus") = py::none(), py::arg("poisson") = py::none(),
      py::arg("density") = py::none(), py::arg("sizes") = "identical", py::arg("diameter") = py::none(),
      py::arg("size_ratio") = py::none(), py::arg("large_fraction") = py::none(), py::arg("size_width") = py::none(),
      py::arg("size_truncation") = py::none(), py::arg("radii") = py::none(), py::arg("start") = py::none(),
      "Makes a packing (`granmod pack`): n spheres (default 1000) compressed to p0 (Pa) with\n"
      "preparation friction mu_prep, written to `out` if given; returns it as a Packing, whose\n"
      "provenance['result'] is the summary of `granmod pack --format json` (['converged'] says whether\n"
      "every tolerance was met). progress: a callable taking a dict (stage, steps, pressure,\n"
      "coordination, ...) at each progress report; Ctrl-C stops it there (KeyboardInterrupt).\n"
      "The grains as `pack`'s flags (docs/scenes.md): material 'glass' (the paper's, default), 'steel' or 'quartz', "
      "its shear_modulus\n"
      "(Pa), poisson and density (kg/m^3) overridden where given; sizes 'identical' (default), 'two'\n"
      "(size_ratio, large_fraction), 'uniform' or 'lognormal' (size_width, size_truncation) about the\n"
      "number-mean diameter (m, default 2e-4), or radii (m, one per sphere; n defaults to their count).\n"
      "start: a Packing to bring to p0 instead of a gas (`granmod pack --from`: its spheres and springs).");
  m.def("fit_forces", &fit_forces, py::arg("forces"), py::kw_only(),
        py::arg("models") = std::vector<std::string>{"exponential", "gamma", "weibull", "lognormal", "mueth"},
        py::arg("tail_min") = 1.0, py::arg("bootstrap") = 100, py::arg("seed") = 1,
        "Fits force-law families to an array of contact forces (any unit; fits are of f = P / mean):\n"
        "the content of `granmod fit-forces --format json` as Python objects.");
}

}  // namespace granmod::python
