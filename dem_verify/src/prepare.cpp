#include "granmod/dem/prepare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>

#include "granmod/dem/relax.hpp"
#include "granmod/theory/errors.hpp"
#include "granmod/theory/hertz_mindlin.hpp"
#include "granmod/theory/prediction.hpp"

namespace granmod::dem {

Scene random_gas(std::size_t particles, double radius, double solid_fraction, std::uint64_t seed) {
  if (particles < 2) throw InvalidArgument("particles must be >= 2, got " + std::to_string(particles));
  require_positive("radius (m)", radius);
  require_in_open_interval("initial solid fraction", solid_fraction, 0.0, 0.45, "(0, 0.45)");
  const double volume = static_cast<double>(particles) * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius / solid_fraction;
  const double edge = std::cbrt(volume);
  Scene scene;
  scene.cell = Cell::cube(edge);
  scene.particles.resize(particles);
  std::fill(scene.particles.radius.begin(), scene.particles.radius.end(), radius);
  // Grid of bins at least one diameter wide: an overlap can only come from the 27 nearby bins.
  const int bins = std::max(1, static_cast<int>(std::floor(edge / (2 * radius))));
  std::vector<std::vector<std::size_t>> grid(static_cast<std::size_t>(bins) * bins * bins);
  std::mt19937_64 engine(seed);
  std::uniform_real_distribution<double> uniform(0.0, edge);
  auto bin_of = [&](double c) { return std::min(bins - 1, static_cast<int>(c / edge * bins)); };
  for (std::size_t placed = 0; placed < particles;) {
    std::uint64_t attempts = 0;
    while (true) {
      if (++attempts > 100000) throw InvalidArgument("random gas: no room left for particle " + std::to_string(placed));
      const Vec3 x{uniform(engine), uniform(engine), uniform(engine)};
      const int b[3] = {bin_of(x.x), bin_of(x.y), bin_of(x.z)};
      bool free = true;
      for (int d0 = -1; d0 <= 1 && free; ++d0)
        for (int d1 = -1; d1 <= 1 && free; ++d1)
          for (int d2 = -1; d2 <= 1 && free; ++d2) {
            const int c0 = (b[0] + d0 + bins) % bins, c1 = (b[1] + d1 + bins) % bins, c2 = (b[2] + d2 + bins) % bins;
            for (std::size_t j : grid[(static_cast<std::size_t>(c0) * bins + c1) * bins + c2]) {
              if (norm(scene.cell.minimum_image(scene.particles.position[j] - x)) < 2 * radius) {
                free = false;
                break;
              }
            }
          }
      if (!free) continue;
      scene.particles.position[placed] = x;
      grid[(static_cast<std::size_t>(b[0]) * bins + b[1]) * bins + b[2]].push_back(placed);
      ++placed;
      break;
    }
  }
  return scene;
}

namespace {


template <class Model>
PreparationResult run(const PreparationOptions& options, const std::function<void(const PreparationProgress&)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  Scene scene = random_gas(options.particles, options.radius, options.initial_solid_fraction, options.seed);
  scene.material = options.material;
  scene.contact.friction = options.preparation_friction;
  EngineOptions engine_options;
  engine_options.threads = options.threads;
  Engine<Model> engine(std::move(scene), engine_options);

  // Time scale from the theory: the contact stiffness at p0 with uniform forces (SPEC 3).
  theory::PredictionRequest request;
  request.material = options.material.elastic;
  request.packing = theory::PackingState::counting_every_particle(6.0, 0.64);
  request.pressure = options.pressure;
  request.forces = theory::ForceAverage::uniform();
  request.extrapolation = theory::Extrapolation::allow;
  const double stiffness = theory::predict(request).normal_stiffness;
  const double mass = options.material.density * 4.0 / 3.0 * std::numbers::pi * std::pow(options.radius, 3);
  const double time_scale = std::sqrt(0.5 * mass / stiffness);

  Scene last_good = engine.snapshot();
  const auto& tol = options.tolerances;
  const double p0 = options.pressure;
  // Below this the packing is unjammed: what contacts remain carry next to nothing and only fade.
  const double unjammed_pressure = 1e-3 * p0;
  std::uint64_t steps = 0;
  int outer = 0;
  auto report = [&](const char* stage, const Measurement& m) {
    if (!progress) return;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    progress({stage, outer, m.pressure, m.solid_fraction, m.coordination.z, m.unbalanced_force_ratio, steps,
              seconds > 0 ? static_cast<double>(steps) / seconds : 0.0});
  };
  auto relax = [&](double tolerance, std::uint64_t step_cap = 200000, double target_pressure = 0.0) {
    RelaxOptions relax_options;
    relax_options.target_pressure = target_pressure;
    // Inside the final tolerances, so that the state measured after the relaxation meets them.
    relax_options.pressure_tolerance = 0.5 * tol.pressure;
    relax_options.deviatoric_tolerance = 0.5 * tol.deviatoric;
    relax_options.tolerance = tolerance;
    relax_options.max_steps = std::min<std::uint64_t>(step_cap, options.max_steps > steps ? options.max_steps - steps : 0);
    relax_options.max_step_fraction = options.fire_max_step_fraction;
    relax_options.time_scale_cap = time_scale;
    relax_options.unjammed_pressure = unjammed_pressure;
    steps += relax_to_balance(engine, relax_options).steps;
    engine.snapshot(last_good);
    return measure(engine);
  };

  Measurement m{};
  bool converged = false;
  auto meets_tolerances = [&](const Measurement& state) {
    return std::abs(state.pressure - p0) <= tol.pressure * p0 && state.deviatoric_over_p <= tol.deviatoric &&
           backbone_balanced(state, tol.unbalanced);
  };
  // Relaxation with the cell relaxed too, under p0 (CellControl), in stretches that each report
  // progress, at most max_servo_iterations of them. Near jamming the affine steps of the
  // fixed-cell servo below fail (frictionless, 200 spheres: below 10 kPa; with mu_prep = 1
  // below 1 kPa): their shear steps rearrange the network about as much as they unload it,
  // and q/p stays at 0.1.
  auto relax_under_p0 = [&] {
    for (int stretch = 0; stretch < options.max_servo_iterations && steps < options.max_steps; ++stretch) {
      ++outer;
      m = relax(tol.unbalanced, stress_controlled_stretch, p0);
      report("stress", m);
      if (meets_tolerances(m)) return true;
    }
    return false;
  };
  try {
  // 1. Compress the gas in affine steps, each relaxed, until it carries stress. A frictionless
  //    packing is taken well past p0 first (to 10 p0, or as far as the overlaps allow) and
  //    approached from above (SPEC 8): servoed from below it sits under its static jamming
  //    density and unjams when relaxed.
  const double compress_until = Model::tangential ? unjammed_pressure : std::min(10 * p0, largest_preparation_pressure(options));
  constexpr std::uint64_t compress_relaxation_cap = 5000;
  m = relax(1e-2);
  while (m.pressure < compress_until || m.coordination.rattler_fraction >= 0.5) {
    const double phi = m.solid_fraction;
    const double step = phi < 0.5 ? 0.02 : (phi < 0.6 ? 0.005 : 0.001);  // volumetric strain
    engine.deform(Mat3::diagonal(-step / 3, -step / 3, -step / 3));
    // Near jamming an unjammed state relaxes very slowly and need not be finished: the next
    // compression step overtakes it.
    m = relax(1e-2, compress_relaxation_cap);
    report("compress", m);
    if (steps >= options.max_steps) break;
  }

  if constexpr (!Model::tangential) {
    // Loosely relaxed over-compressed states still lose pressure when relaxed well; make sure
    // the starting point is really above p0 before coming down.
    m = relax(1e-3);
    while (m.pressure < compress_until / 3 && steps < options.max_steps) {
      engine.deform(Mat3::diagonal(-1e-3 / 3, -1e-3 / 3, -1e-3 / 3));
      m = relax(1e-3);
      report("compress", m);
    }
    // 2. Down to p0 with the cell relaxed too (relax_under_p0).
    converged = relax_under_p0();
  } else {
    // 2. With friction: servo to p0 (SPEC 8): relax at fixed cell, then one affine step that
    //    cancels the stress error, sized by the stiffness seen in the previous step. p^(2/3) is
    //    close to linear in the volume strain for Hertz contacts, so the volume step works on it.
    double volumetric_slope = 0.0;  // d(p^(2/3)) / d(eps_v), from the last step
    double shear_modulus = 0.0;     // from the last deviatoric response
    // Volume strain (compression positive) since the servo began, and the largest strain at which
    // the packing was last seen unjammed: a decompression never goes more than half way back to
    // it (friction makes p path dependent, so no other bound is trusted).
    double strain = 0.0;
    double unjammed_strain = -INFINITY;
    while (steps < options.max_steps && outer < options.max_servo_iterations) {
      ++outer;
      const double pressure_error = (m.pressure - p0) / p0;
      if (meets_tolerances(m)) {
        converged = true;
        break;
      }
      const double theta = affine_bulk_modulus(engine);
      const double p_now = std::max(m.pressure, 0.0);
      double volume_step = 0.0;
      if (p_now < unjammed_pressure || m.coordination.rattler_fraction >= 0.5) {
        // Unjammed again (a frictional network can let go when unloaded): compress.
        unjammed_strain = strain;
        volume_step = 5e-4;
        strain += volume_step;
      } else if (std::abs(pressure_error) > 0.3 * tol.pressure) {
        double slope = volumetric_slope;
        const double affine_slope = 2.0 / 3.0 * theta / std::cbrt(p_now);
        if (!(slope > 0.05 * affine_slope && slope < 2 * affine_slope)) slope = affine_slope;
        volume_step = std::clamp((std::cbrt(p0 * p0) - std::cbrt(p_now * p_now)) / slope, -2e-3, 2e-3);
        if (std::isfinite(unjammed_strain)) volume_step = std::max(volume_step, 0.5 * (unjammed_strain - strain));
        strain += volume_step;
      }
      // Deviatoric step: cancel s with the modulus seen last time (the affine value to start).
      const double g = shear_modulus > 0.0 ? shear_modulus : theta;
      Mat3 gradient = Mat3::diagonal(-volume_step / 3, -volume_step / 3, -volume_step / 3);
      Mat3 deviator_step;
      if (m.deviatoric_over_p > 0.3 * tol.deviatoric && g > 0) {
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) {
            const double s = m.contact_stress.m[a][b] - (a == b ? m.pressure : 0.0);
            // Compression positive: a positive stress excess is removed by extension.
            deviator_step.m[a][b] = std::clamp(s / (2 * g), -1e-3, 1e-3);
            gradient.m[a][b] += deviator_step.m[a][b];
          }
      }
      const Mat3 before = m.contact_stress;
      const double p_before = p_now;
      engine.deform(gradient);
      // Relax well enough that the stress read next is trustworthy at the size of its error.
      const double relax_tolerance = std::max(tol.unbalanced, std::min(1e-3, 0.1 * std::max(std::abs(pressure_error), m.deviatoric_over_p)));
      m = relax(relax_tolerance);
      report("servo", m);
      if (volume_step != 0.0 && m.pressure > unjammed_pressure && p_before > unjammed_pressure) {
        volumetric_slope = (std::cbrt(m.pressure * m.pressure) - std::cbrt(p_before * p_before)) / volume_step;
      }
      double ds_de = 0.0, de_de = 0.0;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const double ds = (m.contact_stress.m[a][b] - (a == b ? m.pressure : 0.0)) - (before.m[a][b] - (a == b ? p_before : 0.0));
          ds_de += -ds * deviator_step.m[a][b];
          de_de += deviator_step.m[a][b] * deviator_step.m[a][b];
        }
      // Keep the last believable estimate: near jamming G is tiny (SPEC 8) but never above affine.
      if (de_de > 0) {
        const double measured = ds_de / (2 * de_de);
        if (measured > 0.002 * theta && measured < 2 * theta) shear_modulus = measured;
      }
    }
    // What the servo could not reach, stress-controlled relaxation can; a fallback only, so
    // that packings the servo makes stay as they were (data/paper).
    if (!converged) converged = relax_under_p0();
  }

  } catch (const BlowUp& error) {
    throw PreparationBlowUp(error.what(), std::move(last_good));
  }
  PreparationResult result{engine.snapshot(), m, converged, outer, steps, engine.force_evaluations(),
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), Model::name};
  return result;
}

}  // namespace

double largest_preparation_pressure(const PreparationOptions& options) {
  require_positive("radius (m)", options.radius);
  const EngineOptions engine;
  const auto pair = theory::with_radii(theory::identical_spheres(options.material.elastic), options.radius, options.radius);
  const double force = theory::normal_force(pair, largest_mean_overlap_share * engine.overlap_limit_fraction * 2 * options.radius);
  const auto packing = theory::PackingState::counting_every_particle(6.0, 0.64);
  return force / theory::mean_normal_force(packing, 2 * options.radius, 1.0);  // Pbar is linear in p0
}

PreparationResult prepare_packing(const PreparationOptions& options,
                                  const std::function<void(const PreparationProgress&)>& progress) {
  if (options.particles < smallest_packing) {
    throw InvalidArgument("a packing needs at least " + std::to_string(smallest_packing) + " particles, got " +
                          std::to_string(options.particles));
  }
  require_positive("pressure p0 (Pa)", options.pressure);
  if (const double largest = largest_preparation_pressure(options); options.pressure > largest) {
    throw InvalidArgument("pressure p0 " + format_number(options.pressure) + " Pa is above " + format_number(largest) +
                          " Pa, where the mean Hertz overlap reaches " + format_number(largest_mean_overlap_share) +
                          " of the blow-up limit");
  }
  if (options.max_servo_iterations < 1) {
    throw InvalidArgument("max servo iterations must be >= 1, got " + std::to_string(options.max_servo_iterations));
  }
  require_finite("preparation friction", options.preparation_friction);
  if (options.preparation_friction < 0) {
    throw InvalidArgument("preparation friction must be >= 0, got " + format_number(options.preparation_friction));
  }
  return with_law(law_for_friction(options.preparation_friction),
                  [&](auto model) { return run<decltype(model)>(options, progress); });
}

}  // namespace granmod::dem
