#include "granmod/dem/prepare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>

#include "granmod/base/errors.hpp"
#include "granmod/dem/enthalpy_minimiser.hpp"
#include "granmod/dem/relax.hpp"
#include "granmod/dem/state_stream.hpp"
#include "granmod/theory/force_average.hpp"
#include "granmod/theory/hertz_mindlin.hpp"
#include "granmod/theory/prediction.hpp"
#include "preparation_checkpoint.hpp"
#include "preparation_course.hpp"
#include "stopwatch.hpp"

namespace granmod::dem {

namespace {

// The contact time scale sqrt(m* / K_N) (m* = m/2 for identical spheres) of a Z = 6,
// phi = 0.64 packing at p0 with uniform forces (SPEC 3): FIRE's time step before there are
// contacts to take it from.
double preparation_time_scale(const PreparationOptions& options) {
  const theory::Material& material = options.material.elastic;
  const auto packing = theory::PackingState::counting_every_particle(6.0, 0.64);
  const auto pair = theory::identical_spheres(material);
  const double mean_force = theory::mean_normal_force(packing, material.diameter(), options.pressure);
  const double stiffness = theory::ForceAverage::uniform().stiffness_factor *
                           theory::normal_stiffness(pair, theory::overlap_for_normal_force(pair, mean_force));
  const double mass = options.material.density * 4.0 / 3.0 * std::numbers::pi * std::pow(options.radius, 3);
  return std::sqrt(0.5 * mass / stiffness);
}

// One preparation (SPEC 5, 8) as named stages over one engine: compress the gas until it
// carries stress, then bring it to p0, frictionless by minimising the enthalpy under p0 from
// above, with friction by the servo of fixed-cell relaxations and affine steps (and the
// stress-controlled relaxation where the servo falls short).
template <class Model>
class Preparation {
 public:
  Preparation(const PreparationOptions& options, const std::function<void(const PreparationProgress&)>& progress,
              const PreparationCheckpoints& checkpoints)
      : options_(options),
        progress_(progress),
        checkpoints_(checkpoints),
        start_(Clock::now()),
        checkpoint_time_(start_),
        time_scale_(preparation_time_scale(options)),
        engine_(options.start                     ? Engine<Model>(started(options), engine_options(options))
                : checkpoints.resume_from.empty() ? Engine<Model>(gas(options), engine_options(options))
                                                  : resumed_engine()),
        last_good_(engine_.snapshot()) {
    if (!checkpoints.resume_from.empty() || options.start) m_ = measure(engine_);
    // A packing is already compressed: only stage 2 is left.
    if (options.start) course_.stage = Model::tangential ? Stage::servo : Stage::stress;
  }

  PreparationResult run() {
    bool converged = false;
    try {
      // A resumed preparation skips the stages its checkpoint had finished.
      if constexpr (!Model::tangential) {
        if (course_.stage == Stage::compress) {
          course_.compress_until = gas_compression_pressure();
          balance_under(course_.compress_until);
          enter(Stage::above_p0);
          course_.compress_until = pressure_after(course_.compress_until);
          // Between stages too: a stage balanced in its first stretch asks nowhere else, and
          // each relaxation starts afresh, so a checkpoint here changes nothing of the course.
          checkpoint_if_due();
        }
        // course_.compress_until: the pressure being balanced under (0 when the stages above p0 are done).
        if (course_.stage == Stage::above_p0) {
          while (course_.compress_until > 0) {
            balance_under(course_.compress_until);
            course_.stretch = 0;
            course_.compress_until = pressure_after(course_.compress_until);
            checkpoint_if_due();
          }
          enter(Stage::stress);
          checkpoint_if_due();
        }
        converged = relax_under_p0();
      } else {
        if (course_.stage == Stage::compress) {
          compress();
          enter(Stage::servo);
        }
        if (course_.stage == Stage::servo) {
          converged = servo();
          // What the servo could not reach, stress-controlled relaxation can; a fallback only,
          // so that packings the servo makes stay as they were (data/paper).
          if (!converged) enter(Stage::stress);
        }
        if (!converged) converged = relax_under_p0();
      }
    } catch (const BlowUp& error) {
      throw PreparationBlowUp(error.what(), std::move(last_good_));
    }
    return {.scene = engine_.snapshot(),
            .measurement = m_,
            .converged = converged,
            .outer_iterations = course_.outer,
            .steps = course_.steps,
            .force_evaluations = engine_.force_evaluations(),
            .wall_seconds = seconds(),
            .contact_law = Model::law,
            .resumed_at_step = resumed_at_step_};
  }

 private:
  static Scene gas(const PreparationOptions& options) {
    Scene scene = random_gas(options.particles, options.radius, options.initial_solid_fraction, options.seed);
    scene.material = options.material;
    scene.contact.friction = options.preparation_friction;
    return scene;
  }
  static Scene started(const PreparationOptions& options) {
    Scene scene = *options.start;
    scene.contact.friction = options.preparation_friction;
    for (auto& v : scene.particles.velocity) v = Vec3{};
    for (auto& w : scene.particles.angular_velocity) w = Vec3{};
    return scene;
  }
  static EngineOptions engine_options(const PreparationOptions& options) {
    EngineOptions engine;
    engine.threads = options.threads;
    return engine;
  }
  // Wall time of the whole preparation, before a resume included.
  double seconds() const { return resumed_seconds_ + std::chrono::duration<double>(Clock::now() - start_).count(); }

  void enter(Stage stage) {
    course_.stage = stage;
    course_.opened = false;
    course_.stretch = 0;
  }

  void read_course(StateReader& state) {
    course_ = Course::read(state);
    const Stage stage = course_.stage;
    const bool known = stage == Stage::compress || stage == Stage::stress ||
                       stage == (Model::tangential ? Stage::servo : Stage::above_p0);
    if (!known) {
      throw InvalidArgument(state.source() + ": names a stage this preparation does not have");
    }
  }

  // Called in the constructor, before engine_ is made; the members it sets come before it.
  Engine<Model> resumed_engine() {
    StateReader state = open_checkpoint(checkpoints_.resume_from, checkpoints_.resume_source, options_);
    read_course(state);
    resumed_at_step_ = steps_at_checkpoint_ = course_.step();
    resumed_seconds_ = course_.seconds;
    return Engine<Model>(state, engine_options(options_));
  }

  // Once the steps or the seconds since the last checkpoint call for one, at step `step`.
  bool checkpoint_due(std::uint64_t step) const {
    if (!checkpoints_.save) return false;
    const bool by_steps = checkpoints_.every_steps > 0 && step - steps_at_checkpoint_ >= checkpoints_.every_steps;
    return by_steps ||
           (checkpoints_.every_seconds > 0 &&
            std::chrono::duration<double>(Clock::now() - checkpoint_time_).count() >= checkpoints_.every_seconds);
  }
  void save_checkpoint(const MinimiserMemory* inside = nullptr) {
    StateWriter state;
    write_checkpoint_header(state, options_);
    Course now = course_;
    now.seconds = seconds();
    now.inside.reset();
    if (inside) now.inside = *inside;
    now.write(state);
    engine_.save_state(state);
    checkpoints_.save(sealed(state));
    steps_at_checkpoint_ = now.step();
    checkpoint_time_ = Clock::now();
  }
  // Between relaxations.
  void checkpoint_if_due() {
    if (checkpoint_due(course_.steps)) save_checkpoint();
  }
  // Inside a frictionless stage's minimisation, between two of its steps: a stretch of up to
  // stress_controlled_stretch evaluations would otherwise be one unit a kill loses.
  MinimiserCheckpoints minimiser_checkpoints() {
    MinimiserCheckpoints inside;
    if (checkpoints_.save) {
      inside.due = [this](std::uint64_t evaluations) { return checkpoint_due(course_.steps + evaluations); };
      inside.save = [this](const MinimiserMemory& memory) { save_checkpoint(&memory); };
    }
    if (course_.inside) inside.resume = &*course_.inside;
    return inside;
  }
  double p0() const { return options_.pressure; }
  // Below this the packing is unjammed: what contacts remain carry next to nothing and only fade.
  double unjammed_pressure() const { return 1e-3 * p0(); }

  void report(Stage stage) const {
    if (!progress_) return;
    const double elapsed = seconds();
    progress_({stage, course_.outer, m_.pressure, m_.solid_fraction, m_.coordination.z, m_.unbalanced_force_ratio,
               course_.steps, elapsed > 0 ? static_cast<double>(course_.steps) / elapsed : 0.0});
  }

  // FIRE to `tolerance` at fixed cell, or with the cell under `target_pressure` (frictionless:
  // the enthalpy minimiser); keeps the state as the last good one and measures it.
  void relax(double tolerance, std::uint64_t step_cap = 200000, std::optional<double> target_pressure = {}) {
    const auto& tol = options_.tolerances;
    RelaxOptions relax_options;
    relax_options.target_pressure = target_pressure;
    // Inside the final tolerances, so that the state measured after the relaxation meets them.
    relax_options.tolerances = {0.5 * tol.pressure, 0.5 * tol.deviatoric, tolerance};
    relax_options.max_steps =
        std::min<std::uint64_t>(step_cap, options_.max_steps > course_.steps ? options_.max_steps - course_.steps : 0);
    relax_options.max_step_fraction = options_.fire_max_step_fraction;
    relax_options.time_scale_cap = time_scale_;
    relax_options.unjammed_pressure = unjammed_pressure();
    if constexpr (!Model::tangential) {
      if (target_pressure) {
        const MinimiserCheckpoints inside = minimiser_checkpoints();
        const auto minimised = minimise_enthalpy(
            engine_, relax_options, minimiser_step_limit(options_.material.elastic, *target_pressure), inside);
        course_.inside.reset();
        course_.steps += minimised.evaluations;
        engine_.snapshot(last_good_);
        m_ = measure(engine_);
        return;
      }
    }
    course_.steps += relax_to_balance(engine_, relax_options).steps;
    engine_.snapshot(last_good_);
    m_ = measure(engine_);
  }

  bool meets_tolerances() const {
    const auto& tol = options_.tolerances;
    return std::abs(m_.pressure - p0()) <= tol.pressure * p0() && m_.deviatoric_over_p <= tol.deviatoric &&
           backbone_balanced(m_, tol.unbalanced);
  }

  void compress_by(double volumetric_strain) {
    engine_.deform(Mat3::diagonal(-volumetric_strain / 3, -volumetric_strain / 3, -volumetric_strain / 3));
  }

  // Stage 1 with friction: compress the gas in affine steps, each relaxed, until it carries
  // stress.
  void compress() {
    if (!course_.opened) {
      course_.compress_until = unjammed_pressure();
      relax(1e-2);
      course_.opened = true;
    }
    constexpr std::uint64_t compress_relaxation_cap = 5000;
    while (m_.pressure < course_.compress_until || m_.coordination.rattler_fraction >= 0.5) {
      const double phi = m_.solid_fraction;
      compress_by(phi < 0.5 ? 0.02 : (phi < 0.6 ? 0.005 : 0.001));
      // Near jamming an unjammed state relaxes very slowly and need not be finished: the next
      // compression step overtakes it.
      relax(1e-2, compress_relaxation_cap);
      report(Stage::compress);
      if (course_.steps >= options_.max_steps) break;
      checkpoint_if_due();
    }
  }

  // Frictionless, stages 1 and 2: the packing is approached from above (SPEC 8): the enthalpy
  // minimised with the cell under a stress well above p0 until it carries that stress
  // balanced, then under 10 p0 and under p0 (relax_under_p0). Servoed from below, or
  // compressed in affine steps, it sits under its static jamming density and creeps towards
  // it, or unjams, when relaxed; with the cell free under a stress it follows that creep, a
  // compaction of the collapsed gas by rearrangements (phi 0.63 to 0.64) that takes fewer
  // steps the higher the stress: 2,000 spheres for 50 kPa, seeds 1-12, median 41,000 steps
  // under 0.5 MPa, 26,600 under 1 MPa, 11,400 under 8 MPa (bench/README.md, "Preparation cost").
  //
  // The gas collapses under gas_compression_share of the largest p0, whatever p0 (no step
  // closes a contact past the blow-up limit: enthalpy_minimiser.cpp); from there the cell goes
  // up in one stage to the over-compression pressure, or down to it in stages of at most
  // decompression_ratio (the landscape is softer the lower the stress, and a balanced packing
  // let down by a small factor only relaxes).
  static constexpr double gas_compression_share = 1.0 / 5.0;  // 8.26 MPa for glass, d = 0.2 mm
  static constexpr double decompression_ratio = 20.0;
  double gas_compression_pressure() const { return gas_compression_share * largest_preparation_pressure(options_); }
  // 10 p0, or as far as the overlaps allow; never below p0.
  double over_compression_pressure() const {
    return std::max(p0(), std::min(10 * p0(), largest_mean_overlap_share * largest_preparation_pressure(options_)));
  }
  // The stage after the one balanced under `pressure`: the over-compression pressure, or on the
  // way down to it an equal ratio of at most decompression_ratio a stage; 0 once there.
  double pressure_after(double pressure) const {
    const double over = over_compression_pressure();
    if (pressure == over) return 0.0;
    if (pressure < over) return over;
    // ceil with a margin: the stages left from each stage's own pressure stay the same count.
    const double stages = std::ceil(std::log(pressure / over) / std::log(decompression_ratio) - 1e-9);
    return stages <= 1 ? over : pressure * std::pow(over / pressure, 1.0 / stages);
  }
  // Balanced well enough to come down from: the final tolerance is met under p0.
  static constexpr double over_compressed_balance = 1e-3;

  void balance_under(double pressure) {
    const double tolerance = options_.tolerances.pressure * pressure;
    while (course_.stretch < options_.max_servo_iterations && course_.steps < options_.max_steps) {
      relax(over_compressed_balance, options_.stress_controlled_stretch, pressure);
      report(Stage::compress);
      ++course_.stretch;
      if (std::abs(m_.pressure - pressure) <= tolerance && backbone_balanced(m_, over_compressed_balance)) return;
      checkpoint_if_due();
    }
  }

  // Stage 2, frictionless (and the frictional fallback): relaxation with the cell relaxed too,
  // under p0 (frictionless the enthalpy minimiser, with friction FIRE's CellControl), in
  // stretches that each report progress, at most max_servo_iterations of them. Near jamming the affine steps of the
  // servo fail (frictionless, 200 spheres: below 10 kPa; with mu_prep = 1 below 1 kPa): their shear steps rearrange the
  // network about as much as they unload it, and q/p stays at 0.1.
  bool relax_under_p0() {
    while (course_.stretch < options_.max_servo_iterations && course_.steps < options_.max_steps) {
      // Counted after the relaxation, so that a checkpoint inside it resumes with the count it had.
      relax(options_.tolerances.unbalanced, options_.stress_controlled_stretch, p0());
      ++course_.outer;
      report(Stage::stress);
      if (meets_tolerances()) return true;
      ++course_.stretch;
      checkpoint_if_due();
    }
    return false;
  }

  // Stage 2 with friction: servo to p0 (SPEC 8): relax at fixed cell, then one affine step that
  // cancels the stress error, sized by the stiffness seen in the previous step.
  bool servo() {
    while (course_.steps < options_.max_steps && course_.outer < options_.max_servo_iterations) {
      ++course_.outer;
      if (meets_tolerances()) return true;
      servo_step();
      checkpoint_if_due();
    }
    return false;
  }

  // The volume step of the servo (compression positive), from the pressure error. p^(2/3) is
  // close to linear in the volume strain for Hertz contacts, so the step works on it.
  double servo_volume_step(double affine_bulk) {
    const auto& tol = options_.tolerances;
    const double pressure_error = (m_.pressure - p0()) / p0();
    const double p_now = std::max(m_.pressure, 0.0);
    double volume_step = 0.0;
    if (p_now < unjammed_pressure() || m_.coordination.rattler_fraction >= 0.5) {
      // Unjammed again (a frictional network can let go when unloaded): compress.
      course_.servo.unjammed_strain = course_.servo.strain;
      volume_step = 5e-4;
      course_.servo.strain += volume_step;
    } else if (std::abs(pressure_error) > 0.3 * tol.pressure) {
      double slope = course_.servo.volumetric_slope;
      const double affine_slope = 2.0 / 3.0 * affine_bulk / std::cbrt(p_now);
      if (!(slope > 0.05 * affine_slope && slope < 2 * affine_slope)) slope = affine_slope;
      volume_step = std::clamp((std::cbrt(p0() * p0()) - std::cbrt(p_now * p_now)) / slope, -2e-3, 2e-3);
      if (std::isfinite(course_.servo.unjammed_strain)) {
        volume_step = std::max(volume_step, 0.5 * (course_.servo.unjammed_strain - course_.servo.strain));
      }
      course_.servo.strain += volume_step;
    }
    return volume_step;
  }

  // The deviatoric step, if q/p calls for one: cancel s with the modulus seen last time (the
  // affine value to start).
  std::optional<Mat3> servo_deviator_step(double affine_bulk) const {
    const double g = course_.servo.shear_modulus > 0.0 ? course_.servo.shear_modulus : affine_bulk;
    if (!(m_.deviatoric_over_p > 0.3 * options_.tolerances.deviatoric && g > 0)) return std::nullopt;
    Mat3 step;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double s = m_.contact_stress.m[a][b] - (a == b ? m_.pressure : 0.0);
        // Compression positive: a positive stress excess is removed by extension.
        step.m[a][b] = std::clamp(s / (2 * g), -1e-3, 1e-3);
      }
    return step;
  }

  void servo_step() {
    const auto& tol = options_.tolerances;
    const double pressure_error = (m_.pressure - p0()) / p0();
    const double affine_bulk = affine_bulk_modulus(engine_);
    const double volume_step = servo_volume_step(affine_bulk);
    Mat3 gradient = Mat3::diagonal(-volume_step / 3, -volume_step / 3, -volume_step / 3);
    Mat3 deviator_step;
    if (const auto step = servo_deviator_step(affine_bulk)) {
      deviator_step = *step;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) gradient.m[a][b] += deviator_step.m[a][b];
    }
    const Mat3 stress_before = m_.contact_stress;
    const double p_before = std::max(m_.pressure, 0.0);
    engine_.deform(gradient);
    // Relax well enough that the stress read next is trustworthy at the size of its error.
    relax(std::max(tol.unbalanced, std::min(1e-3, 0.1 * std::max(std::abs(pressure_error), m_.deviatoric_over_p))));
    report(Stage::servo);
    if (volume_step != 0.0 && m_.pressure > unjammed_pressure() && p_before > unjammed_pressure()) {
      course_.servo.volumetric_slope =
          (std::cbrt(m_.pressure * m_.pressure) - std::cbrt(p_before * p_before)) / volume_step;
    }
    double ds_de = 0.0, de_de = 0.0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double ds = (m_.contact_stress.m[a][b] - (a == b ? m_.pressure : 0.0)) -
                          (stress_before.m[a][b] - (a == b ? p_before : 0.0));
        ds_de += -ds * deviator_step.m[a][b];
        de_de += deviator_step.m[a][b] * deviator_step.m[a][b];
      }
    // Keep the last believable estimate: near jamming G is tiny (SPEC 8) but never above affine.
    if (de_de > 0) {
      const double measured = ds_de / (2 * de_de);
      if (measured > 0.002 * affine_bulk && measured < 2 * affine_bulk) course_.servo.shear_modulus = measured;
    }
  }

  const PreparationOptions& options_;
  const std::function<void(const PreparationProgress&)>& progress_;
  const PreparationCheckpoints& checkpoints_;
  Clock::time_point start_, checkpoint_time_;
  double time_scale_;
  // Where the preparation stands (a checkpoint's course); before engine_, which a resume makes
  // after reading it. course_.inside: the minimisation a resumed checkpoint was taken inside,
  // until it is finished; course_.seconds: the wall time before the resume.
  Course course_;
  double resumed_seconds_ = 0.0;  // wall time before the resume
  std::uint64_t steps_at_checkpoint_ = 0, resumed_at_step_ = 0;
  Engine<Model> engine_;
  Scene last_good_;
  Measurement m_{};
};

}  // namespace

const char* to_string(PreparationStage stage) {
  switch (stage) {
    case PreparationStage::compress:
      return "compress";
    case PreparationStage::above_p0:
      return "above_p0";
    case PreparationStage::stress:
      return "stress";
    case PreparationStage::servo:
      break;
  }
  return "servo";
}

std::uint64_t check_checkpoint(const std::string& state, const std::string& source, const PreparationOptions& options) {
  StateReader reader = open_checkpoint(state, source, options);
  return Course::read(reader).step();
}

PreparationResult prepare_packing(const PreparationOptions& options,
                                  const std::function<void(const PreparationProgress&)>& progress,
                                  const PreparationCheckpoints& checkpoints) {
  validate_preparation_options(options);
  if (options.start && (checkpoints.save || !checkpoints.resume_from.empty())) {
    throw InvalidArgument("a preparation from a packing takes no checkpoints");
  }
  return with_law(law_for_friction(options.preparation_friction),
                  [&](auto model) { return Preparation<decltype(model)>(options, progress, checkpoints).run(); });
}

}  // namespace granmod::dem
