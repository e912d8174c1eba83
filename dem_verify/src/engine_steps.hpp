#pragma once
// Part of Engine<Model>'s implementation (engine_impl.hpp gathers the parts over engine_core.hpp):
// velocity Verlet, one thread or a team, and the affine strain.
#include "engine_core.hpp"

namespace granmod::dem {

namespace detail {

// Cundall's local damping: F_k - alpha |F_k| sign(v_k), component by component.
inline Vec3 locally_damped(const Vec3& force, const Vec3& velocity, double alpha) {
  Vec3 out = force;
  for (int k = 0; k < 3; ++k) {
    if (velocity[k] != 0.0) out[k] -= alpha * std::abs(force[k]) * (velocity[k] > 0 ? 1.0 : -1.0);
  }
  return out;
}

// PREFETCHW: brings a cache line in the state a store needs, without waiting for it. Callers
// check that the CPU has it (claim_lines_ahead_); elsewhere than x86-64 it does nothing.
inline void prefetch_for_write(const void* address) {
#if defined(__x86_64__)
  asm volatile("prefetchw %0" : : "m"(*static_cast<const char*>(address)));
#else
  (void)address;
#endif
}

}  // namespace detail

template <class Model>
typename Engine<Model>::StepConstants Engine<Model>::step_constants(double dt) const {
  const std::size_t n = scene_.particles.size();
  return {dt, 0.5 * dt, scene_.contact.local_damping, options_.runaway_step_fraction * options_.runaway_step_fraction,
          claim_lines_ahead_ && n > claim_distance ? n - claim_distance : 0};
}

// With several threads, the lines of a slab's face particles were last read by a neighbour's
// contact loop. Claiming them for writing some particles ahead overlaps those hand-backs
// instead of stalling each store (10k packing, 2 threads: drift 45 -> 40 us per step); with
// one thread the extra instructions only cost, so it is off there (claim_below = 0).
template <class Model>
[[gnu::always_inline]] inline void Engine<Model>::claim_lines_ahead(std::size_t i, bool position,
                                                                    const StepConstants& c) {
  if (i < c.claim_below) {
    auto& p = scene_.particles;
    detail::prefetch_for_write(&p.velocity[i + claim_distance]);
    if constexpr (Model::tangential) detail::prefetch_for_write(&p.angular_velocity[i + claim_distance]);
    if (position) detail::prefetch_for_write(&p.position[i + claim_distance]);
  }
}

template <class Model>
[[gnu::always_inline]] inline void Engine<Model>::half_kick(std::size_t i, const StepConstants& c) {
  auto& p = scene_.particles;
  if (c.local_damping > 0.0) {
    p.velocity[i] += (c.half_dt * inverse_mass_[i]) * detail::locally_damped(force_[i], p.velocity[i], c.local_damping);
    if constexpr (Model::tangential) {
      p.angular_velocity[i] += (c.half_dt * inverse_inertia_[i]) *
                               detail::locally_damped(torque_[i], p.angular_velocity[i], c.local_damping);
    }
  } else {
    p.velocity[i] += (c.half_dt * inverse_mass_[i]) * force_[i];
    if constexpr (Model::tangential) p.angular_velocity[i] += (c.half_dt * inverse_inertia_[i]) * torque_[i];
  }
}

// The drift also tells whether the pair list went stale, so no serial pass looks again, and
// whether the step was longer than the runaway fraction of the radius (a NaN fails that too).
template <class Model>
[[gnu::always_inline]] inline unsigned Engine<Model>::drift(std::size_t i, const StepConstants& c) {
  auto& p = scene_.particles;
  const Vec3 move = c.dt * p.velocity[i];
  p.position[i] += move;
  if constexpr (Model::tangential) rotation_[i] += c.dt * p.angular_velocity[i];
  return (norm_squared(move) <= c.runaway_step_squared * p.radius[i] * p.radius[i] ? 0u : runaway) |
         (store_.pairs.moved_beyond_allowance(i, p.position[i]) ? moved_beyond_skin : 0u);
}

template <class Model>
[[gnu::always_inline]] inline bool Engine<Model>::force_finite(std::size_t i) const {
  return std::isfinite(force_[i].x) && std::isfinite(force_[i].y) && std::isfinite(force_[i].z);
}

template <class Model>
bool Engine<Model>::forces_finite(std::size_t from, std::size_t to) const {
  bool finite = true;
  for (std::size_t i = from; i < to; ++i) finite = finite && force_finite(i);
  return finite;
}

template <class Model>
template <bool close_step, bool open_step>
unsigned Engine<Model>::particle_pass(std::size_t from, std::size_t to, const StepConstants& c) {
  unsigned found = 0;
  for (std::size_t i = from; i < to; ++i) {
    claim_lines_ahead(i, open_step, c);
    if constexpr (close_step) {
      found |= force_finite(i) ? 0u : force_not_finite;
      half_kick(i, c);
    }
    if constexpr (open_step) {
      half_kick(i, c);  // the same force again: two half-kicks, as two separate steps do them
      found |= drift(i, c);
    }
  }
  return found;
}

template <class Model>
void Engine<Model>::advance(double dt, std::size_t steps) {
  if (steps == 0) return;
  if (options_.threads > 1 && advance_on_team(dt, steps)) return;
  advance_alone(dt, steps);
}

// One thread, or a team of another size than asked for: every particle and pair in turn.
template <class Model>
void Engine<Model>::advance_alone(double dt, std::size_t steps) {
  const StepConstants c = step_constants(dt);
  const std::size_t n = scene_.particles.size();
  unsigned found = particle_pass<false, true>(0, n, c);
  for (std::size_t s = 0; s < steps; ++s) {
    if (found & runaway) throw_runaway(dt);
    if (rebalance_due()) rebalance_threads();
    if (pairs_dirty_ || (found & moved_beyond_skin)) rebuild();
    const double max_ratio = contact_loop(0, dt, true);
    found = s + 1 < steps ? particle_pass<true, true>(0, n, c) : particle_pass<true, false>(0, n, c);
    end_evaluation(max_ratio, !(found & force_not_finite));
  }
}

// Each thread drifts and kicks the particles it owns in the force loop (so a particle's state
// stays in one core's cache). A step meets the whole team once, when the drift is done (what
// it found decides on a rebuild or a stop, the same way on every thread). After its contact
// loop a thread kicks and drifts its interior at once, then waits for the contact loops of the
// threads before it alone (the shared particles' sums read their slots) before the rest. A
// rebuild or a re-partition runs on thread 0 while the others wait. The throws come after the
// region, in the order step() would raise them.
template <class Model>
unsigned Engine<Model>::team_particle_passes(std::size_t t, bool open_next, const StepConstants& c, std::uint64_t loops,
                                             const ProgressCounters& contact_loops_done) {
  const double pass_start = omp_get_wtime();
  auto pass = [&](std::size_t from, std::size_t to) {
    return open_next ? particle_pass<true, true>(from, to, c) : particle_pass<true, false>(from, to, c);
  };
  // The interior first: its forces are complete, and no other thread reads its particles now
  // (a handed-off one was read before this thread's contact loop got past it).
  unsigned found = pass(team_->layout.interior_from[t], team_->layout.interior_to[t]);
  // The shared particles need the slots of the threads before t (later threads' pairs never
  // reach back), and thread t's contact loop reads none of theirs, so it waits for those alone.
  const double wait_start = omp_get_wtime();
  for (std::size_t u = 0; u < t; ++u) contact_loops_done.wait_for(static_cast<unsigned>(u), loops);
  const double waited = omp_get_wtime() - wait_start;
  add_up_slots(team_->layout.shared, t);
  found |= pass(team_->layout.owned_from[t], team_->layout.interior_from[t]) |
           pass(team_->layout.interior_to[t], team_->layout.owned_from[t + 1]);
  team_->busy_seconds[t] += omp_get_wtime() - pass_start - waited;  // the rebalance evens out whole steps
  return found;
}

template <class Model>
bool Engine<Model>::advance_on_team(double dt, std::size_t steps) {
  const int threads = options_.threads;
  const StepConstants c = step_constants(dt);
  struct alignas(64) Report {  // one thread's latest pass, a cache line each
    unsigned found = 0;
    double max_ratio = 0.0;  // of the evaluation before it
  };
  std::vector<Report> report(static_cast<std::size_t>(threads));
  auto all_reports = [&report] {  // what every pass found, and the largest ratio
    Report all;
    for (const Report& r : report) {
      all.found |= r.found;
      all.max_ratio = std::max(all.max_ratio, r.max_ratio);
    }
    return all;
  };
  const bool dirty = pairs_dirty_;
  bool team_matches = true;
  bool unchecked = false;           // the latest evaluation is not yet counted and checked
  std::exception_ptr serial_error;  // from a rebuild or re-partition
  SpinBarrier team_barrier(static_cast<unsigned>(threads), static_cast<unsigned>(omp_get_num_procs()));
  ProgressCounters contact_loops_done(static_cast<unsigned>(threads), static_cast<unsigned>(omp_get_num_procs()));
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    if (omp_get_num_threads() != threads) {
      if (t == 0) team_matches = false;
    } else {
      report[t].found = particle_pass<false, true>(team_->layout.owned_from[t], team_->layout.owned_from[t + 1], c);
      int since_rebalance = team_->evaluations_since_rebalance;  // each thread's copy; thread 0 keeps the engine's
      for (std::size_t s = 0; s < steps; ++s) {
        team_barrier.arrive_and_wait();
        // Every thread reads the same reports, so all take the same branches to the same barriers.
        const auto [found, max_ratio] = all_reports();
        if (s > 0 && ((found & force_not_finite) || max_ratio > options_.overlap_limit_fraction)) break;
        if (s > 0 && t == 0) {
          unchecked = false;
          end_evaluation(max_ratio, true);  // cannot throw: checked above
        }
        if (found & runaway) break;
        const bool rebalance_now = options_.rebalance_interval > 0 && since_rebalance >= options_.rebalance_interval;
        const bool rebuild_now = (s == 0 && dirty) || (found & moved_beyond_skin);
        if (rebalance_now) since_rebalance = 0;
        if (rebalance_now || rebuild_now) {
          if (t == 0) {
            try {
              if (rebalance_now) rebalance_threads();
              if (rebuild_now) rebuild();
            } catch (...) {
              serial_error = std::current_exception();
            }
          }
          team_barrier.arrive_and_wait();
          if (serial_error) break;
        }
        const double ratio = contact_loop(t, dt, false);
        contact_loops_done.publish(static_cast<unsigned>(t), s + 1);
        report[t] = {team_particle_passes(t, s + 1 < steps, c, s + 1, contact_loops_done), ratio};
        ++since_rebalance;
        if (t == 0) unchecked = true;
      }
    }
  }
  if (serial_error) std::rethrow_exception(serial_error);
  if (!team_matches) return false;
  const auto [found, max_ratio] = all_reports();
  if (unchecked) end_evaluation(max_ratio, !(found & force_not_finite));
  if (found & runaway) throw_runaway(dt);
  return true;
}

template <class Model>
void Engine<Model>::throw_runaway(double dt) const {
  const auto& p = scene_.particles;
  std::size_t worst = 0;
  double largest = -1.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double ratio = norm(p.velocity[i]) * dt / p.radius[i];
    if (!(ratio <= largest)) {
      largest = ratio;
      worst = i;
      if (!std::isfinite(ratio)) break;
    }
  }
  throw BlowUp("runaway kinetic energy: particle " + std::to_string(p.id[worst]) + " moved " + format_number(largest) +
               " of its radius in one time step (speed " + format_number(norm(p.velocity[worst])) +
               " m/s), above the limit " + format_number(options_.runaway_step_fraction));
}

template <class Model>
void Engine<Model>::strain_affinely(const Mat3& gradient) {
  auto& p = scene_.particles;
  if constexpr (Model::tangential) {
    // The affine field moves the two centres apart by grad r: load the springs with its
    // tangential part (the integrator never sees this displacement as a velocity).
    const auto& x = p.position;
    for (std::size_t q = 0; q < store_.pairs.size(); ++q) {
      if (store_.overlap[q] <= 0.0) continue;
      const std::uint32_t i = store_.pairs.first[q], j = store_.pairs.second[q];
      const Vec3 r = x[j] - x[i] + store_.pairs.shift[q];
      const Vec3 n = (1.0 / norm(r)) * r;
      const Vec3 du = gradient * r;
      const Vec3 slip = du - dot(du, n) * n;
      const auto pair = theory::with_radii(material_pair_, p.radius[i], p.radius[j]);
      store_.tangential[q] =
          mindlin_loaded(store_.tangential[q], theory::tangential_stiffness(pair, store_.overlap[q]), slip);
      if constexpr (Model::sliding)
        store_.tangential[q] = coulomb_capped(store_.tangential[q], scene_.contact.friction * store_.normal[q]);
    }
  }
  const Mat3 map = Mat3::identity() + gradient;
  for (auto& position : p.position) position = map * position;
  scene_.cell.deform(gradient);
  store_.pairs.update_shifts(scene_.cell);
  if (!store_.pairs.strain_affinely(map)) pairs_dirty_ = true;
}

template <class Model>
void Engine<Model>::deform(const Mat3& gradient) {
  strain_affinely(gradient);
  pairs_dirty_ = true;
  compute_forces(0.0);
}

template <class Model>
void Engine<Model>::zero_velocities() {
  for (auto& v : scene_.particles.velocity) v = {};
  for (auto& w : scene_.particles.angular_velocity) w = {};
}

}  // namespace granmod::dem
