#include "granmod/dem/enthalpy_minimiser.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/dem/relax.hpp"

namespace granmod::dem {

namespace {

using Vector = std::vector<double>;

// Eight running sums, added up in a fixed order: the same bits every time, and no chain of
// additions each waiting on the last (which a single sum is, without reassociation).
double dot(const Vector& a, const Vector& b) {
  constexpr std::size_t lanes = 8;
  double sums[lanes] = {};
  const std::size_t whole = a.size() - a.size() % lanes;
  for (std::size_t k = 0; k < whole; k += lanes)
    for (std::size_t l = 0; l < lanes; ++l) sums[l] += a[k + l] * b[k + l];
  for (std::size_t k = whole; k < a.size(); ++k) sums[k - whole] += a[k] * b[k];
  double sum = 0.0;
  for (double s : sums) sum += s;
  return sum;
}

void add_scaled(Vector& into, double scale, const Vector& a) {
  for (std::size_t k = 0; k < a.size(); ++k) into[k] += scale * a[k];
}

// The enthalpy's landscape in the coordinates L-BFGS works in: every particle's displacement
// (m) at fixed cell, then the cell's strain e (9 components of a symmetric tensor, from the
// current cell) times a length c. The strain's generalised force is V (sigma - p0 I) (sigma
// compression positive), its stiffness about V K with K the bulk modulus: with
// c = sqrt(N) (V/N)^(1/3) its curvature is about a contact's, K_N, like the particles'. Each
// step's coordinates start from the state it is taken from, so a pair list rebuild that
// re-wraps positions changes nothing.
class Landscape {
 public:
  Landscape(Engine<FrictionlessHertz>& engine, double pressure) : engine_(engine), pressure_(pressure) {
    for (double r : engine.particles().radius) {
      largest_diameter_ = std::max(largest_diameter_, 2 * r);
      smallest_diameter_ = std::min(smallest_diameter_, 2 * r);
    }
  }
  std::size_t size() const { return 3 * particles() + 9; }

  // The gradient of H at the engine's state, with its forces evaluated.
  void gradient(Vector& into) {
    const double volume = engine_.scene().cell.volume();
    cell_length_ = cell_length();
    const auto f = engine_.forces();
    for (std::size_t i = 0; i < particles(); ++i) {
      into[3 * i] = -f[i].x;
      into[3 * i + 1] = -f[i].y;
      into[3 * i + 2] = -f[i].z;
    }
    const Mat3 stress = contact_stress(engine_);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double excess = 0.5 * (stress.m[a][b] + stress.m[b][a]) - (a == b ? pressure_ : 0.0);
        into[cell_at() + 3 * a + b] = -volume * excess / cell_length_;
      }
  }

  // H = U + p0 V at the last evaluation, J.
  double enthalpy() const { return normal_spring_energy(engine_) + pressure_ * engine_.scene().cell.volume(); }

  // The largest move a step makes: of a particle, or of a diameter's span under the strain.
  double largest_move(const Vector& step) const {
    double largest_squared = 0.0;
    for (std::size_t i = 0; i < particles(); ++i) {
      largest_squared = std::max(largest_squared, step[3 * i] * step[3 * i] + step[3 * i + 1] * step[3 * i + 1] +
                                                      step[3 * i + 2] * step[3 * i + 2]);
    }
    double strain_squared = 0.0;
    for (int k = 0; k < 9; ++k) strain_squared += step[cell_at() + k] * step[cell_at() + k];
    return std::max(std::sqrt(largest_squared), std::sqrt(strain_squared) / cell_length_ * largest_diameter_);
  }

  // The largest move that cannot take any contact past 0.9 of the blow-up limit: a contact
  // closes by at most 3 moves in a step (each sphere's, and its span under the strain), from
  // the largest overlap of the last evaluation (a tenth of the limit's room when past 0.9).
  double blow_up_room() const {
    const double limit = 0.9 * engine_.options().overlap_limit_fraction;
    const double room = std::max(limit - engine_.max_overlap_ratio(), 0.1 * limit);
    return room * smallest_diameter_ / 3;
  }

  // Takes the step (the cell's strain first, moving every particle with it, then the
  // particles' own moves) and evaluates the forces there. The step is rescaled to the new c,
  // so that it stays the step between the two states in the coordinates of the new gradient.
  void take(Vector& step) {
    Mat3 strain;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) strain.m[a][b] = step[cell_at() + 3 * a + b] / cell_length_;
    engine_.strain_affinely(strain);
    auto& x = engine_.positions();
    for (std::size_t i = 0; i < particles(); ++i) x[i] += Vec3{step[3 * i], step[3 * i + 1], step[3 * i + 2]};
    const double length_before = cell_length_;
    engine_.compute_forces(0.0);
    cell_length_ = cell_length();
    for (int k = 0; k < 9; ++k) step[cell_at() + k] *= cell_length_ / length_before;
  }

 private:
  std::size_t particles() const { return engine_.particles().size(); }
  std::size_t cell_at() const { return 3 * particles(); }
  // c = sqrt(N) (V/N)^(1/3), m.
  double cell_length() const {
    const double n = static_cast<double>(particles());
    return std::sqrt(n) * std::cbrt(engine_.scene().cell.volume() / n);
  }

  Engine<FrictionlessHertz>& engine_;
  double pressure_;
  double largest_diameter_ = 0.0, smallest_diameter_ = INFINITY;
  double cell_length_ = 0.0;  // c, m
};

// L-BFGS's estimate of the inverse Hessian from the last few (step, gradient change) pairs
// (the two-loop recursion), scaled by s.y / y.y of the newest.
class InverseHessian {
 public:
  InverseHessian(std::size_t memory, std::size_t size, double initial_scale)
      : steps_(memory, Vector(size)),
        changes_(memory, Vector(size)),
        inverse_curvature_(memory),
        weights_(memory),
        scale_(initial_scale) {}
  // Before any pair: the scale the minimiser was given (0 when it had none).
  double scale() const { return scale_; }

  // direction = -H gradient; where that is not downhill the pairs are forgotten and the
  // direction is -scale gradient.
  void descend(const Vector& gradient, Vector& direction) {
    direction = gradient;
    const std::size_t memory = steps_.size();
    for (std::size_t k = 0; k < stored_; ++k) {
      const std::size_t slot = (newest_ + memory - k) % memory;
      weights_[slot] = inverse_curvature_[slot] * dot(steps_[slot], direction);
      add_scaled(direction, -weights_[slot], changes_[slot]);
    }
    const double scale = scale_ > 0 ? scale_ : 1.0;
    for (double& d : direction) d *= scale;
    for (std::size_t k = stored_; k-- > 0;) {
      const std::size_t slot = (newest_ + memory - k) % memory;
      const double beta = inverse_curvature_[slot] * dot(changes_[slot], direction);
      add_scaled(direction, weights_[slot] - beta, steps_[slot]);
    }
    for (double& d : direction) d = -d;
    if (!(dot(direction, gradient) < 0)) {
      stored_ = 0;
      for (std::size_t k = 0; k < direction.size(); ++k) direction[k] = -scale * gradient[k];
    }
  }

  // The pairs as a checkpoint holds them, and back.
  MinimiserMemory memory(std::uint64_t evaluation) const {
    return {steps_, changes_, inverse_curvature_, stored_, newest_, scale_, evaluation};
  }
  void restore(const MinimiserMemory& memory) {
    const std::size_t size = steps_.front().size();
    const bool fits =
        memory.steps.size() == steps_.size() && memory.changes.size() == steps_.size() &&
        memory.inverse_curvature.size() == steps_.size() && memory.stored <= steps_.size() &&
        memory.newest < steps_.size() &&
        std::all_of(memory.steps.begin(), memory.steps.end(), [&](const Vector& v) { return v.size() == size; }) &&
        std::all_of(memory.changes.begin(), memory.changes.end(), [&](const Vector& v) { return v.size() == size; });
    if (!fits) throw InvalidArgument("enthalpy minimiser: the memory resumed from is not of this minimisation");
    steps_ = memory.steps;
    changes_ = memory.changes;
    inverse_curvature_ = memory.inverse_curvature;
    stored_ = static_cast<std::size_t>(memory.stored);
    newest_ = static_cast<std::size_t>(memory.newest);
    scale_ = memory.scale;
  }

  // Keeps the pair where the curvature along the step is positive (swapping the vectors in).
  void learn(Vector& step, Vector& change) {
    const double curvature = dot(step, change);
    if (!(curvature > 0)) return;
    scale_ = curvature / dot(change, change);
    const std::size_t memory = steps_.size();
    newest_ = (newest_ + 1) % memory;
    steps_[newest_].swap(step);
    changes_[newest_].swap(change);
    inverse_curvature_[newest_] = 1.0 / curvature;
    stored_ = std::min(stored_ + 1, memory);
  }

 private:
  std::vector<Vector> steps_, changes_;  // a ring; newest_ the last written
  Vector inverse_curvature_, weights_;
  std::size_t stored_ = 0, newest_ = 0;
  double scale_;
};

// The stiffest contact's compliance dt^2 / m at its time scale (capped by `time_scale_cap`
// where there are no contacts yet): the first step's scale, before any curvature is seen.
double initial_scale(const Engine<FrictionlessHertz>& engine, double time_scale_cap) {
  const double dt = std::min(engine.critical_time_step(), time_scale_cap);
  double mass = 0.0;
  for (double inverse : engine.inverse_mass()) mass += 1.0 / inverse;
  mass /= static_cast<double>(engine.inverse_mass().size());
  return std::isfinite(dt) && dt > 0 ? 0.5 * dt * dt / mass : 0.0;
}

void validate(const EnthalpyMinimiserOptions& options) {
  if (!(options.pressure > 0)) {
    throw InvalidArgument("enthalpy minimiser: pressure must be > 0 Pa, got " + format_number(options.pressure));
  }
  if (!(options.max_displacement > 0)) {
    throw InvalidArgument("enthalpy minimiser: max displacement must be > 0 m, got " +
                          format_number(options.max_displacement));
  }
  if (options.memory < 1) throw InvalidArgument("enthalpy minimiser: memory must be >= 1");
  if (options.check_every < 1) throw InvalidArgument("enthalpy minimiser: check_every must be >= 1");
}

}  // namespace

void MinimiserMemory::save(StateWriter& state) const {
  state.value(static_cast<std::uint64_t>(steps.size()));
  for (const auto& v : steps) state.values(v);
  for (const auto& v : changes) state.values(v);
  state.values(inverse_curvature);
  state.value(stored);
  state.value(newest);
  state.value(scale);
  state.value(evaluation);
}

MinimiserMemory MinimiserMemory::read(StateReader& state) {
  MinimiserMemory memory;
  const auto pairs = state.value<std::uint64_t>();
  if (pairs > 1024) throw InvalidArgument(state.source() + ": holds no minimiser memory");
  for (std::uint64_t k = 0; k < pairs; ++k) memory.steps.push_back(state.values<double>());
  for (std::uint64_t k = 0; k < pairs; ++k) memory.changes.push_back(state.values<double>());
  memory.inverse_curvature = state.values<double>();
  memory.stored = state.value<std::uint64_t>();
  memory.newest = state.value<std::uint64_t>();
  memory.scale = state.value<double>();
  memory.evaluation = state.value<std::uint64_t>();
  return memory;
}

EnthalpyMinimiserResult minimise_enthalpy(Engine<FrictionlessHertz>& engine, const EnthalpyMinimiserOptions& options,
                                          const MinimiserCheckpoints& checkpoints) {
  validate(options);
  engine.zero_velocities();
  Landscape landscape(engine, options.pressure);
  InverseHessian inverse_hessian(static_cast<std::size_t>(options.memory), landscape.size(),
                                 initial_scale(engine, options.time_scale_cap));
  auto balanced = [&] {
    return stress_within(contact_stress(engine), options.pressure, options.tolerances) &&
           forces_balanced(engine, options.tolerances.unbalanced);
  };
  Vector gradient(landscape.size()), previous(landscape.size()), step(landscape.size()), change(landscape.size()),
      back(landscape.size());
  std::uint64_t evaluation = 0;
  // A resumed engine holds the forces of the state it was saved in: evaluated again they would
  // be the same, but counted twice.
  if (checkpoints.resume) {
    inverse_hessian.restore(*checkpoints.resume);
    evaluation = checkpoints.resume->evaluation;
  } else {
    engine.compute_forces(0.0);
  }
  landscape.gradient(gradient);
  double enthalpy = landscape.enthalpy();
  for (; evaluation < options.max_evaluations; ++evaluation) {
    // Between two steps the state is the engine's and the memory's alone: a checkpoint here
    // resumes bit for bit.
    if (checkpoints.save && checkpoints.due && checkpoints.due(evaluation) &&
        !(checkpoints.resume && evaluation == checkpoints.resume->evaluation)) {
      checkpoints.save(inverse_hessian.memory(evaluation));
    }
    if (evaluation % static_cast<std::uint64_t>(options.check_every) == 0 && balanced()) break;
    inverse_hessian.descend(gradient, step);
    // No contact may close by more than the cap in one step: the curvature seen so far does
    // not know the contacts the step would make. With no scale yet, the step is the cap.
    const double cap = std::min(options.max_displacement, landscape.blow_up_room());
    const double largest = landscape.largest_move(step);
    if (inverse_hessian.scale() == 0.0 || largest > cap) {
      const double shrink = largest > 0 ? cap / largest : 0.0;
      for (double& s : step) s *= shrink;
    }
    const double enthalpy_before = enthalpy;
    landscape.take(step);
    previous.swap(gradient);
    landscape.gradient(gradient);
    enthalpy = landscape.enthalpy();
    // Without a line search a step can go uphill, and a packing near jamming then hops into
    // another basin and wanders: such a step is taken back (one more evaluation), its curvature
    // kept. 2,000 spheres at 100 kPa, seeds 1-11: median 28,230 steps, at most 47,910, against
    // 32,250 and 53,750 with every step kept (bench/README.md, "Preparation cost").
    const bool uphill = enthalpy > enthalpy_before;
    if (uphill) {
      for (std::size_t k = 0; k < back.size(); ++k) back[k] = -step[k];
    }
    for (std::size_t k = 0; k < change.size(); ++k) change[k] = gradient[k] - previous[k];
    inverse_hessian.learn(step, change);
    if (uphill) {
      landscape.take(back);
      landscape.gradient(gradient);
      enthalpy = landscape.enthalpy();
      ++evaluation;
    }
  }
  engine.zero_velocities();
  return {evaluation, evaluation < options.max_evaluations || balanced()};
}

EnthalpyMinimiserResult minimise_enthalpy(Engine<FrictionlessHertz>& engine, const RelaxOptions& options,
                                          double max_displacement, const MinimiserCheckpoints& checkpoints) {
  if (!options.target_pressure) throw InvalidArgument("enthalpy minimiser: a target pressure is needed");
  EnthalpyMinimiserOptions minimiser;
  minimiser.pressure = *options.target_pressure;
  minimiser.tolerances = options.tolerances;
  minimiser.max_evaluations = options.max_steps;
  minimiser.max_displacement = max_displacement;
  minimiser.time_scale_cap = options.time_scale_cap;
  return minimise_enthalpy(engine, minimiser, checkpoints);
}

}  // namespace granmod::dem
