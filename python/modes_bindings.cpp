// The Python module's kinematic analysis of a packing: `granmod modes FILE --format json`, with
// the modes' frequencies and shapes as numpy arrays (workflows/modes_analysis.hpp).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "granmod/workflows/modes_analysis.hpp"

#include "module_support.hpp"

namespace granmod::python {

namespace {

dem::ModeSolver mode_solver(const std::string& name) {
  if (name == "auto") return dem::ModeSolver::automatic;
  if (name == "dense") return dem::ModeSolver::dense;
  if (name == "lanczos") return dem::ModeSolver::lanczos;
  throw py::value_error("solver: must be auto, dense or lanczos, got '" + name + "'");
}

// (modes, particles, 3) from each mode's per-particle vectors.
py::array_t<double> shapes(const dem::ModesReport& r, bool rotation) {
  const std::size_t n = r.modes.empty() ? 0 : r.modes.front().translation.size();
  py::array_t<double> out({r.modes.size(), n, std::size_t{3}});
  auto view = out.mutable_unchecked<3>();
  for (std::size_t k = 0; k < r.modes.size(); ++k) {
    const auto& v = rotation ? r.modes[k].rotation : r.modes[k].translation;
    for (std::size_t i = 0; i < n; ++i) {
      view(k, i, 0) = v[i].x;
      view(k, i, 1) = v[i].y;
      view(k, i, 2) = v[i].z;
    }
  }
  return out;
}

py::object modes(const py::object& packing, const std::string& law, std::size_t count, const std::string& solver,
                 int threads, double rank_tolerance, double mobilised_tolerance, bool density, bool tangential_turning,
                 bool rank) {
  workflows::ModesRequest request;
  if (law == "frictionless" || law == "no-slip")
    request.laws = {law == "no-slip" ? dem::ConstraintLaw::no_slip : dem::ConstraintLaw::frictionless};
  else if (law != "both")
    throw py::value_error("law: must be both, frictionless or no-slip, got '" + law + "'");
  if (!(rank_tolerance >= 0 && rank_tolerance < 1))
    throw py::value_error("rank_tolerance: must be in [0, 1), got " + format_number(rank_tolerance));
  request.rigidity.rank_tolerance = rank_tolerance;
  request.rigidity.rank = rank;
  request.rigidity.mobilised_tolerance = in_open_interval("mobilised_tolerance", mobilised_tolerance, 0, 1);
  request.modes.count = count;
  request.modes.solver = mode_solver(solver);
  request.modes.threads = thread_count(threads);
  request.modes.tangential_turning = tangential_turning;
  if (density) {
    request.density = dem::DensityOfStatesOptions{};
    request.density->threads = request.modes.threads;
    request.density->tangential_turning = tangential_turning;
  }
  const SceneToAnalyse input = scene_to_analyse(packing);
  workflows::ModesAnalysis analysis;
  {
    py::gil_scoped_release release;
    analysis = with_name(input.name(), [&] { return workflows::analyse_modes(input.scene, request); });
  }
  py::dict document = to_python(workflows::modes_analysis_json(analysis));
  std::vector<std::int64_t> ids;
  for (const auto id : analysis.state.scene.particles.id) ids.push_back(static_cast<std::int64_t>(id));
  py::list readings = document["readings"];
  for (std::size_t k = 0; k < analysis.readings.size(); ++k) {
    const auto& modes = analysis.readings[k].modes;
    if (!modes) continue;
    py::dict m = py::dict(readings[k])["modes"];
    std::vector<double> omega2;
    for (const auto& mode : modes->modes) omega2.push_back(mode.eigenvalue);
    m["omega2"] = py::array_t<double>(static_cast<py::ssize_t>(omega2.size()), omega2.data());
    m["shapes_u"] = shapes(*modes, false);
    if (modes->law == dem::ConstraintLaw::no_slip) m["shapes_theta"] = shapes(*modes, true);
    m["particle_id"] = py::array_t<std::int64_t>(static_cast<py::ssize_t>(ids.size()), ids.data());
  }
  document["parameters"] = to_python(
      {{"file", input.file()}, {"tangential_turning", tangential_turning}, {"granmod_version", GRANMOD_VERSION}});
  return document;
}

}  // namespace

void bind_modes(py::module_& m) {
  m.def("modes", &modes, py::arg("packing"), py::kw_only(), py::arg("law") = "both", py::arg("count") = 20,
        py::arg("solver") = "auto", py::arg("threads") = 1, py::arg("rank_tolerance") = 0.0,
        py::arg("mobilised_tolerance") = 1e-6, py::arg("density_of_states") = false,
        py::arg("tangential_turning") = false, py::arg("rank") = true,
        "The rigidity counts and the lowest modes of a Packing or packing file: `granmod modes FILE --format\n"
        "json` (docs/modes.md), each reading's modes with numpy arrays omega2 (rad^2/s^2), shapes_u\n"
        "(modes, particles, 3; the largest translation 1 m), shapes_theta (no-slip, rad) and particle_id\n"
        "(the shapes' particle order); with density_of_states=True each reading's D(omega) and omega*;\n"
        "tangential_turning=True: `--tangential-turning` (the no-slip stiffness's symmetric part with it);\n"
        "rank=False: `--no-rank` (no QR: rank, mechanisms and self_stresses None).");
}

}  // namespace granmod::python
