#pragma once
// The DEM engine: forces from the contact laws of `Model` (contact_model.hpp), velocity Verlet
// and FIRE on translations and (when the model has tangential springs) rotations, measures of
// stress, coordination and balance. Deterministic: each particle sums its pair forces in one
// fixed order (its pairs as `second`, then as `first`, each in pair order) however many threads
// run and however the particles are divided among them, so results are bitwise identical for
// any thread count.
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "granmod/dem/contact_force.hpp"
#include "granmod/dem/contact_model.hpp"
#include "granmod/dem/contact_record.hpp"
#include "granmod/dem/contact_store.hpp"
#include "granmod/dem/scene.hpp"
#include "granmod/dem/state_stream.hpp"

namespace granmod::dem {

/// A run that lost its physics (NaN, an overlap past the limit, runaway kinetic energy).
class BlowUp : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct EngineOptions {
  double skin_fraction = 0.05;           // Verlet skin / mean diameter
  double overlap_limit_fraction = 0.05;  // overlap / (R_i + R_j) that counts as a blow-up
  /// Runaway kinetic energy: a particle that moves more than this fraction of its radius in
  /// one time step has left the regime the integrator resolves (a Hertz contact lasts tens of
  /// steps), so its kinetic energy is no longer physical.
  double runaway_step_fraction = 0.1;
  int threads = 1;
  /// With several threads: force evaluations between rebalances, which move each thread's
  /// share of the particles towards its measured speed (cores of a shared machine run at
  /// different speeds) and re-partition once the unevenness has cost more than a new layout;
  /// 0 keeps equal pair counts. The results do not depend on the partition.
  int rebalance_interval = 50;
  /// Every particle given the mean particle's mass (its inertia (2/5) m R^2 with that mass): a
  /// relaxation's device, not physics. Quasi-static relaxations end in static balance, which
  /// no mass enters, and unequal spheres then share one time scale instead of the smallest's.
  bool equal_masses = false;
};

struct BalanceMeasures {
  double max_unbalanced_force;  // largest |sum of contact forces| on a particle, N
  double mean_normal_force;     // over contacts, N
  double ratio() const { return mean_normal_force > 0 ? max_unbalanced_force / mean_normal_force : INFINITY; }
};

struct ForceTeam;  // src/force_team.hpp: the threads' layout, progress counters and shares
struct ThreadSlotSums;
class ProgressCounters;

template <class Model>
class Engine {
 public:
  Engine(Scene scene, const EngineOptions& options);
  /// The engine whose save_state wrote `state`: the same particles in the same order, the same
  /// neighbour list, springs, forces and counts, so that it runs on bit for bit as that one
  /// would have (with any thread count). Throws granmod::InvalidArgument naming the state's
  /// source when it does not hold an engine of this contact law.
  Engine(StateReader& state, const EngineOptions& options);
  Engine(Engine&&) noexcept;
  Engine& operator=(Engine&&) noexcept;
  ~Engine();

  // --- dynamics -------------------------------------------------------------------------
  /// Forces and torques at the current positions; `dt` is the time over which the velocities
  /// moved the particles since the last call (it sets the tangential spring increments).
  void compute_forces(double dt);
  /// One velocity-Verlet step (SPEC: translations and rotations).
  void step(double dt) { advance(dt, 1); }
  /// `steps` velocity-Verlet steps, bit for bit what calling step(dt) that many times gives.
  /// Faster: between two force evaluations one pass over the particles does the second
  /// half-kick of a step and the first half-kick and drift of the next (the state between them
  /// is never seen), and with several threads one parallel region holds every step. A blow-up
  /// throws from the step where it happens, as step() would.
  void advance(double dt, std::size_t steps);
  /// Homogeneous deformation x -> (I + grad) x of the cell and every particle. Contacts feel
  /// the affine relative displacement: their tangential springs are loaded by grad r_ij.
  void deform(const Mat3& displacement_gradient);
  /// The same deformation without its force evaluation and with the neighbour list kept
  /// where the strain since its build allows (PairList::strain_affinely): for cells that move
  /// a little every step (stress-controlled relaxation, fire.hpp). The forces stay those of
  /// the old positions until the next evaluation.
  void strain_affinely(const Mat3& displacement_gradient);
  void zero_velocities();

  // --- what the measures read (state_measures.hpp: free functions) ---------------------------
  /// visit(first, second, normal_force) for each pair in contact, in pair order (the order of
  /// contacts()): what the balance and coordination measures read, without building records.
  template <class Visit>
  void visit_contacts(Visit&& visit) const {
    for (std::size_t q = 0; q < store_.pairs.size(); ++q) {
      if (store_.overlap[q] > 0.0) visit(store_.pairs.first[q], store_.pairs.second[q], store_.normal[q]);
    }
  }
  double max_overlap_ratio() const { return max_overlap_ratio_; }
  const ContactStore& contact_store() const { return store_; }
  const theory::HertzMindlinPair<double>& material_pair() const { return material_pair_; }  // E*, G*

  // --- state -----------------------------------------------------------------------------
  const Scene& scene() const { return scene_; }
  const EngineOptions& options() const { return options_; }
  Scene snapshot() const;  // scene with the current contact history, for files and restarts
  /// Everything the dynamics reads, for a checkpoint (state_stream.hpp); a scene from
  /// snapshot() would be re-ordered and its neighbour list rebuilt, which changes the last bits.
  void save_state(StateWriter& state) const;
  void snapshot(Scene& into) const;  // the same into `into`, reusing its storage
  ContactParameters& contact_parameters() { return scene_.contact; }
  const Particles& particles() const { return scene_.particles; }
  /// Moving particles by hand (tests, preparation): the pair list notices on the next force call.
  std::vector<Vec3>& positions() { return scene_.particles.position; }
  std::vector<Vec3>& velocities() { return scene_.particles.velocity; }
  std::vector<Vec3>& angular_velocities() { return scene_.particles.angular_velocity; }
  /// Per particle; views valid until the next force evaluation (the arrays behind them also
  /// hold the threads' per-pair slots, which a neighbour rebuild may move).
  std::span<const Vec3> forces() const { return {force_.data(), scene_.particles.size()}; }
  std::span<const Vec3> torques() const { return {torque_.data(), scene_.particles.size()}; }
  const std::vector<double>& inverse_mass() const { return inverse_mass_; }
  const std::vector<double>& masses() const { return mass_; }
  const std::vector<double>& inverse_inertia() const { return inverse_inertia_; }
  std::uint64_t force_evaluations() const { return force_evaluations_; }
  /// Rotation of each particle since the engine was made, the sum of omega dt (rad): small
  /// rotations add as vectors, which is all a strain probe's contact displacements need.
  const std::vector<Vec3>& rotations() const { return rotation_; }
  std::size_t neighbour_builds() const { return store_.pairs.builds; }
  /// Smallest Hertz contact duration over the current contacts, the natural time-step scale.
  double critical_time_step() const;

 private:
  /// What both constructors do once scene_ holds the particles: checks, masses, skin, arrays.
  void set_up();
  void rebuild();
  // Per-particle parts of a velocity-Verlet step, with the step's constants.
  struct StepConstants {
    double dt, half_dt, local_damping, runaway_step_squared;
    std::size_t claim_below;  // particles below this index claim lines claim_distance ahead
  };
  static constexpr std::size_t claim_distance = 32;
  // Bits of what a pass over particles found.
  static constexpr unsigned runaway = 1, moved_beyond_skin = 2, force_not_finite = 4;
  StepConstants step_constants(double dt) const;
  void claim_lines_ahead(std::size_t i, bool position, const StepConstants& c);
  void half_kick(std::size_t i, const StepConstants& c);
  unsigned drift(std::size_t i, const StepConstants& c);
  bool force_finite(std::size_t i) const;
  bool forces_finite(std::size_t from, std::size_t to) const;  // particles [from, to)
  /// Particles [from, to): with `close_step` the second half-kick of a step (and the check that
  /// the forces are finite), then with `open_step` the first half-kick and drift of the next.
  template <bool close_step, bool open_step>
  unsigned particle_pass(std::size_t from, std::size_t to, const StepConstants& c);
  void advance_alone(double dt, std::size_t steps);
  bool advance_on_team(double dt, std::size_t steps);  // false: OpenMP gave a team of another size
  /// Thread t's passes over its particles once its contact loop (its `loops`-th) is through:
  /// the second half-kick, and with `open_next` the next step's first half-kick and drift.
  unsigned team_particle_passes(std::size_t t, bool open_next, const StepConstants& c, std::uint64_t loops,
                                const ProgressCounters& contact_loops_done);
  /// Thread t's contact loop, or, `alone`, every pair delivered straight to its particles.
  /// Returns the largest overlap ratio.
  double contact_loop(std::size_t t, double dt, bool alone);
  template <class Deliver>
  double for_each_contact(std::size_t begin, std::size_t end, double dt, Deliver deliver);
  bool rebalance_due() const;
  bool viscously_damped() const {  // the contact law then reads the velocities too
    return scene_.contact.normal_damping_ratio > 0.0 || scene_.contact.tangential_damping_ratio > 0.0;
  }
  /// The end of a force evaluation: counts, and throws if it blew up (largest overlap ratio).
  void end_evaluation(double max_ratio, bool finite);
  void partition_among_threads();  // layout_.lay_out, timed for rebalance_threads
  void rebalance_threads();
  [[noreturn]] void throw_not_finite() const;
  [[noreturn]] void throw_runaway(double dt) const;

  Scene scene_;
  EngineOptions options_;
  theory::HertzMindlinPair<double> material_pair_;  // E*, G* (radius set per pair)
  std::vector<double> inverse_mass_, inverse_inertia_, mass_;
  std::vector<Vec3> force_, torque_, rotation_;
  ContactStore store_;  // the pairs and their forces, overlaps and springs
  bool pairs_dirty_ = true;
  std::unique_ptr<ForceTeam> team_;  // how the threads share an evaluation (src/force_team.hpp)
  void add_up_slots(const ThreadSlotSums& sums, std::size_t t);  // thread t's particles of the list
  /// Loads the positions (and velocities, and the spins of a model with them) of `particles`
  /// into this core's cache.
  void pull_in_state(std::span<const std::uint32_t> particles, bool velocities) const;
  bool claim_lines_ahead_ = false;  // PREFETCHW ahead of the drift and kicks (several threads)
  double skin_ = 0.0;
  double max_overlap_ratio_ = 0.0;
  std::uint64_t force_evaluations_ = 0;
};

// The three contact laws are instantiated once each, in src/engine_*.cpp (the implementation,
// src/engine_impl.hpp, is private): other translation units compile against the declarations.
extern template class Engine<FrictionlessHertz>;
extern template class Engine<HertzMindlinCoulomb>;
extern template class Engine<HertzMindlinNoSlip>;

}  // namespace granmod::dem
