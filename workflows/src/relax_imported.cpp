#include "granmod/workflows/relax_imported.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "granmod/dem/enthalpy_minimiser.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/preparation_options.hpp"
#include "granmod/dem/relax.hpp"

namespace granmod::workflows {
namespace {

using namespace granmod::dem;

struct Moved {
  double largest = 0.0;  // m
  double rms = 0.0;      // m
};

// Displacements between two states of the same particles, less the cell's affine change.
Moved moved(const Scene& before, const Scene& after) {
  std::unordered_map<std::uint64_t, std::size_t> at;
  for (std::size_t k = 0; k < after.particles.size(); ++k) at[after.particles.id[k]] = k;
  const Mat3 affine = after.cell.lattice() * before.cell.inverse_lattice();
  Moved m;
  for (std::size_t k = 0; k < before.particles.size(); ++k) {
    const Vec3 x = after.particles.position[at.at(before.particles.id[k])];
    const double u = norm(after.cell.minimum_image(x - affine * before.particles.position[k]));
    m.largest = std::max(m.largest, u);
    m.rms += u * u;
  }
  m.rms = std::sqrt(m.rms / static_cast<double>(before.particles.size()));
  return m;
}

// The grains' material as spheres of the packing's mean diameter: the enthalpy minimiser's
// step limit is theirs.
template <class Model>
theory::Material mean_sphere(const Engine<Model>& engine) {
  double mean_radius = 0.0;
  for (double r : engine.particles().radius) mean_radius += r;
  mean_radius /= static_cast<double>(engine.particles().size());
  const theory::Material& grains = engine.scene().material.elastic;
  return theory::Material(grains.shear_modulus(), grains.poisson_ratio(), 2 * mean_radius);
}

template <class Model>
Relaxation relax(Engine<Model>& engine, const Scene& before, const RelaxRequest& request) {
  RelaxOptions options;
  options.tolerances.unbalanced = request.tolerance;
  options.max_steps = request.max_steps;
  options.target_pressure = request.pressure;
  const auto start = std::chrono::steady_clock::now();
  FireResult result;
  try {
    const double step_limit =
        options.target_pressure ? minimiser_step_limit(mean_sphere(engine), *options.target_pressure) : 0.0;
    result = relax_to_equilibrium(engine, options, step_limit);
  } catch (const BlowUp& error) {
    throw std::runtime_error(std::string("blow-up while relaxing: ") + error.what() + "; nothing written");
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Scene after = engine.snapshot();
  const Moved m = moved(before, after);
  const char* kind = !request.pressure   ? "fixed cell"
                     : Model::tangential ? "stress-controlled, to p0"
                                         : "enthalpy minimised under p0";
  return {kind,
          request.pressure,
          request.tolerance,
          result.steps,
          result.converged,
          seconds,
          m.largest,
          m.rms,
          after.cell.volume() / before.cell.volume()};
}

template <class Model>
RelaxedImport relax_with_law(const Scene& scene, const RelaxRequest& request) {
  EngineOptions engine_options;
  engine_options.threads = request.threads;
  // scene_from has checked that the engine can start from this state.
  Engine<Model> engine(scene, engine_options);
  RelaxedImport out{Model::law, measure(engine), false, std::nullopt, std::nullopt, {}};
  out.balanced_as_read = backbone_balanced(out.as_read, request.tolerance);
  if (request.relax || request.pressure) {
    out.relaxation = relax(engine, scene, request);
    out.relaxed = measure(engine);
  }
  out.state = measured(engine);
  return out;
}

}  // namespace

RelaxedImport relax_imported(const Scene& scene, const RelaxRequest& request) {
  // The two laws a scene's friction can imply (law_for_friction); the probes' no-slip law is not one.
  return law_for_friction(scene.contact.friction) == ContactLaw::frictionless_hertz
             ? relax_with_law<FrictionlessHertz>(scene, request)
             : relax_with_law<HertzMindlinCoulomb>(scene, request);
}

nlohmann::ordered_json to_json(const Relaxation& r) {
  return {{"kind", r.kind},
          {"p0", r.pressure ? nlohmann::ordered_json(*r.pressure) : nlohmann::ordered_json(nullptr)},
          {"tolerance", r.tolerance},
          {"steps", r.steps},
          {"converged", r.converged},
          {"wall_seconds", r.wall_seconds},
          {"largest_displacement", r.largest_displacement},
          {"rms_displacement", r.rms_displacement},
          {"volume_ratio", r.volume_ratio}};
}

double largest_relaxation_pressure(const theory::Material& mean_sphere) {
  PreparationOptions bound;
  bound.material.elastic = mean_sphere;
  bound.sizes.mean_diameter = mean_sphere.diameter();
  return largest_preparation_pressure(bound);
}

}  // namespace granmod::workflows
