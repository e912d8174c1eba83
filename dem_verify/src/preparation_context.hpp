#pragma once
// What the two preparation courses (SPEC 5, 8) share over one engine: the options, the
// progress reports, the checkpoints and their resume, the relaxations (FIRE, or the enthalpy
// minimiser frictionless under a pressure), the stress-controlled relaxation under p0 that ends
// the frictionless course and rescues the frictional one, and the result. The courses
// themselves: frictionless_course.cpp (from above p0) and frictional_course.cpp (the servo).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "granmod/base/errors.hpp"
#include "granmod/dem/enthalpy_minimiser.hpp"
#include "granmod/dem/prepare.hpp"
#include "granmod/dem/relax.hpp"
#include "granmod/dem/state_stream.hpp"
#include "preparation_checkpoint.hpp"
#include "preparation_course.hpp"
#include "stopwatch.hpp"

namespace granmod::dem {

/// FIRE's time step before there are contacts to take it from (prepare.cpp).
double preparation_time_scale(const PreparationOptions& options);

/// The two courses, each over its law; prepare_packing chooses by the friction.
PreparationResult prepare_frictionless(const PreparationOptions& options,
                                       const std::function<void(const PreparationProgress&)>& progress,
                                       const PreparationCheckpoints& checkpoints);
PreparationResult prepare_frictional(const PreparationOptions& options,
                                     const std::function<void(const PreparationProgress&)>& progress,
                                     const PreparationCheckpoints& checkpoints);

template <class Model>
class PreparationContext {
 public:
  PreparationContext(const PreparationOptions& options, const std::function<void(const PreparationProgress&)>& progress,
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

 protected:
  // Runs a course's stages (a callable returning whether they converged): a blow-up becomes a
  // PreparationBlowUp with the last relaxed state.
  template <class Stages>
  PreparationResult run_course(Stages&& stages) {
    bool converged = false;
    try {
      converged = stages();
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

  static Scene gas(const PreparationOptions& options) {
    Scene scene = random_gas(draw_radii(options.sizes, options.particles, options.seed), options.initial_solid_fraction,
                             options.seed);
    scene.material = {mean_sphere(options), options.material.density};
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
    engine.equal_masses = relaxes_with_equal_masses(options);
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
    // The minimiser's step limit and checkpoints, where it is the one to run.
    const bool minimising = !Model::tangential && target_pressure.has_value();
    const double step_limit = minimising ? minimiser_step_limit(mean_sphere(options_), *target_pressure) : 0.0;
    const MinimiserCheckpoints inside = minimising ? minimiser_checkpoints() : MinimiserCheckpoints{};
    course_.steps += relax_to_equilibrium(engine_, relax_options, step_limit, inside).steps;
    course_.inside.reset();  // a minimisation resumed inside is finished
    engine_.snapshot(last_good_);
    m_ = measure(engine_);
  }

  bool meets_tolerances() const {
    const auto& tol = options_.tolerances;
    return std::abs(m_.pressure - p0()) <= tol.pressure * p0() && m_.deviatoric_over_p <= tol.deviatoric &&
           backbone_balanced(m_, tol.unbalanced);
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

}  // namespace granmod::dem
