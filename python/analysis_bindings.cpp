// The Python module's analyses of a packing: probe, linear_response, ladder, as `granmod probe`.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include "granmod/dem/ladder.hpp"
#include "granmod/dem/linear_response.hpp"
#include "granmod/dem/probe.hpp"
#include "granmod/workflows/modes_analysis.hpp"
#include "granmod/workflows/probe_reports.hpp"

#include "module_support.hpp"

namespace granmod::python {

namespace {

dem::LinearSolver linear_solver(const std::string& name) {
  if (name == "auto") return dem::LinearSolver::automatic;
  if (name == "cholmod-minres") return dem::LinearSolver::cholmod_minres;
  if (name == "ldlt") return dem::LinearSolver::ldlt;
  if (name == "cg") return dem::LinearSolver::conjugate_gradient;
  throw py::value_error("solver: must be auto, cholmod-minres, ldlt or cg, got '" + name + "'");
}

// `granmod probe FILE --linear --format json`.
py::object linear_response(const py::object& packing, const std::string& solver, int threads, bool tangential_turning) {
  dem::LinearResponseOptions options;
  options.solver = linear_solver(solver);
  options.threads = thread_count(threads);
  options.tangential_turning = tangential_turning;
  const SceneToAnalyse input = scene_to_analyse(packing);
  dem::LinearResponse r;
  {
    py::gil_scoped_release release;
    r = with_name(input.name(), [&] { return dem::linear_response(input.scene, options); });
  }
  nlohmann::ordered_json document = workflows::linear_response_json(r);
  document["rotations"] = options.rotations;
  document["tangential_turning"] = options.tangential_turning;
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
  if (!(tolerance > 0 && tolerance < 1))
    throw py::value_error("tolerance: must be in (0, 1), got " + format_number(tolerance));
  if (!(max_steps >= 1 && max_steps <= 1e15))
    throw py::value_error("max_steps: must be in [1, 1e15], got " + format_number(max_steps));
  options.unbalanced_tolerance = tolerance;
  options.threads = thread_count(threads);
  options.central_difference = central;
  options.max_steps_per_stage = static_cast<std::uint64_t>(max_steps);
  options.check_interrupt = interrupt_check();  // Ctrl-C stops a relaxation
  return options;
}

// Each contact's ratios (`probe --contact-ratios`) as numpy arrays: first_id, second_id, zeta,
// chi (NaN below the floor).
py::dict contact_ratio_arrays(const std::vector<stats::ContactRatio>& ratios) {
  py::array_t<std::int64_t> first(static_cast<py::ssize_t>(ratios.size())), second(first.size());
  py::array_t<double> zeta(first.size()), chi(first.size());
  for (std::size_t i = 0; i < ratios.size(); ++i) {
    first.mutable_at(i) = static_cast<std::int64_t>(ratios[i].first);
    second.mutable_at(i) = static_cast<std::int64_t>(ratios[i].second);
    zeta.mutable_at(i) = ratios[i].zeta;
    chi.mutable_at(i) = ratios[i].chi;
  }
  py::dict arrays;
  arrays["first_id"] = first;
  arrays["second_id"] = second;
  arrays["zeta"] = zeta;
  arrays["chi"] = chi;
  return arrays;
}

// `granmod probe FILE --mode volume|shear|tensor --format json`.
py::object probe(const py::object& packing, const std::string& mode, const std::optional<double>& strain,
                 double tolerance, int threads, bool central, double max_steps, bool per_contact) {
  if (mode != "volume" && mode != "shear" && mode != "tensor") {
    throw py::value_error("mode: must be volume, shear or tensor, got '" + mode + "'");
  }
  dem::ProbeOptions options = probe_options(strain, tolerance, threads, central, max_steps);
  options.mode = mode == "shear" ? dem::ProbeMode::shear : dem::ProbeMode::volume;
  if (per_contact && mode == "tensor") throw py::value_error("per_contact: the contacts of a volume or shear probe");
  options.per_contact = per_contact;
  const SceneToAnalyse input = scene_to_analyse(packing);
  nlohmann::ordered_json document;
  std::string friction;
  std::vector<stats::ContactRatio> ratios;
  {
    py::gil_scoped_release release;
    if (mode == "tensor") {
      const auto t = with_name(input.name(), [&] { return dem::run_tensor_probe(input.scene, options); });
      document = workflows::tensor_probe_json(t);
      document["mode"] = "tensor";
    } else {
      const auto result = with_name(input.name(), [&] { return dem::run_probe(input.scene, options); });
      document = workflows::probe_json(result);
      friction = result.friction_model;
      ratios = result.irreversibility.contacts;
    }
  }
  document["parameters"] = {{"file", input.file()},
                            {"tolerance", options.unbalanced_tolerance},
                            {"threads", options.threads},
                            {"central_difference", options.central_difference},
                            {"granmod_version", GRANMOD_VERSION}};
  if (!friction.empty()) document["parameters"]["friction"] = friction;
  py::object out = to_python(document);
  if (per_contact) out["per_contact"] = contact_ratio_arrays(ratios);
  return out;
}

// `granmod probe FILE --ladder [--modes] --format json`. `progress`, if given, is called with a
// dict (rung, index, count, elapsed_seconds) before each rung.
py::object ladder(const py::object& packing, const std::string& solver, double tolerance, int threads, double max_steps,
                  const py::object& progress, bool modes) {
  dem::LadderOptions options;
  options.probe = probe_options(std::nullopt, tolerance, threads, false, max_steps);
  options.linear.solver = linear_solver(solver);
  options.linear.threads = options.probe.threads;
  const SceneToAnalyse input = scene_to_analyse(packing);
  constexpr int rung_count = 7;  // theory x2, the three networks, linear response, nonlinear
  int rung_index = 0;
  const auto start = std::chrono::steady_clock::now();
  // Before each rung: Ctrl-C (a pending KeyboardInterrupt) stops the ladder, then the report.
  options.on_rung = [&](dem::LadderModel model) {
    const py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (progress.is_none()) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    progress(py::dict(py::arg("rung") = dem::to_string(model), py::arg("index") = rung_index++,
                      py::arg("count") = rung_count, py::arg("elapsed_seconds") = elapsed));
  };
  dem::Ladder result;
  nlohmann::ordered_json kinematics;
  {
    py::gil_scoped_release release;
    result = with_name(input.name(), [&] { return dem::run_ladder(input.scene, options); });
    if (modes) kinematics = with_name(input.name(), [&] { return workflows::kinematic_columns(input.scene, threads); });
  }
  nlohmann::ordered_json document = workflows::ladder_json(result, input.scene.particles.size());
  document["parameters"] = {{"file", input.file()},
                            {"tolerance", options.probe.unbalanced_tolerance},
                            {"threads", options.probe.threads},
                            {"granmod_version", GRANMOD_VERSION}};
  if (modes) document["kinematics"] = kinematics;
  return to_python(document);
}

}  // namespace

// The analyses of a packing.
void bind_analyses(py::module_& m) {
  m.def("linear_response", &linear_response, py::arg("packing"), py::kw_only(), py::arg("solver") = "auto",
        py::arg("threads") = 1, py::arg("tangential_turning") = false,
        "The exact linear response of a Packing or packing file: `granmod probe FILE --linear --format json`\n"
        "(tangential_turning=True: `--tangential-turning`, the tangential forces turning with their contacts).");
  m.def("probe", &probe, py::arg("packing"), py::kw_only(), py::arg("mode") = "volume", py::arg("strain") = py::none(),
        py::arg("tolerance") = dem::ProbeOptions{}.unbalanced_tolerance, py::arg("threads") = 1,
        py::arg("central") = false, py::arg("max_steps") = 2e6, py::arg("per_contact") = false,
        "A strain probe of a Packing or packing file: `granmod probe FILE --mode MODE --format json`.\n"
        "per_contact: also 'per_contact', each matched contact's ratios as numpy arrays (first_id,\n"
        "second_id, zeta, chi; NaN below the floor), as `probe --contact-ratios`.");
  m.def("ladder", &ladder, py::arg("packing"), py::kw_only(), py::arg("solver") = "auto",
        py::arg("tolerance") = dem::ProbeOptions{}.unbalanced_tolerance, py::arg("threads") = 1,
        py::arg("max_steps") = 2e6, py::arg("progress") = py::none(), py::arg("modes") = false,
        "The ladder of models on a Packing or packing file: `granmod probe FILE --ladder --format json`.\n"
        "progress: a callable taking a dict (rung, index, count, elapsed_seconds) before each rung.\n"
        "modes: also 'kinematics', the counts of `granmod modes` under the no-slip law, as `--modes`.");
}

}  // namespace granmod::python
