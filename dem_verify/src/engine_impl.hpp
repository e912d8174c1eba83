#pragma once
// Implementation of Engine<Model>, included only by the translation units that instantiate it
// (engine_frictionless.cpp, engine_coulomb.cpp, engine_no_slip.cpp).
#include "granmod/dem/engine.hpp"

#include <algorithm>
#include <bit>
#include <exception>
#include <numbers>
#include <tuple>
#include <utility>
#include <unordered_map>

#include <omp.h>

#include "granmod/dem/spin_barrier.hpp"
#include "granmod/theory/errors.hpp"

namespace granmod::dem {

template <class Model>
Engine<Model>::Engine(Scene scene, const EngineOptions& options)
    : scene_(std::move(scene)), options_(options), material_pair_(theory::identical_spheres(scene_.material.elastic)) {
  Particles& p = scene_.particles;
  const std::size_t n = p.size();
  if (n == 0) throw InvalidArgument("scene has no particles");
  if (p.id.empty()) p.resize(n);  // ids 0..n-1 for scenes built by hand
  if (p.velocity.size() != n || p.angular_velocity.size() != n || p.radius.size() != n || p.id.size() != n) {
    throw InvalidArgument("scene particle arrays have different lengths");
  }
  {
    // Spatial order once, at the start: quasi-static runs keep their neighbours, so the
    // locality lasts. Contact history follows the particles.
    double max_radius = 0.0;
    for (double r : p.radius) max_radius = std::max(max_radius, r);
    const auto order = spatial_order(scene_.cell, p.position, 2.2 * max_radius);
    if (!order.empty()) {
      Particles sorted;
      sorted.resize(n);
      std::vector<std::uint32_t> new_index(n);
      for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t old = order[k];
        new_index[old] = static_cast<std::uint32_t>(k);
        sorted.position[k] = p.position[old];
        sorted.velocity[k] = p.velocity[old];
        sorted.angular_velocity[k] = p.angular_velocity[old];
        sorted.radius[k] = p.radius[old];
        sorted.id[k] = p.id[old];
      }
      p = std::move(sorted);
      for (auto& h : scene_.history) {
        if (h.first >= n || h.second >= n) throw InvalidArgument("contact history names a particle beyond " + std::to_string(n));
        h.first = new_index[h.first];
        h.second = new_index[h.second];
      }
    }
  }
  require_positive("grain density (kg/m^3)", scene_.material.density);
  if (!(scene_.contact.local_damping >= 0.0 && scene_.contact.local_damping < 1.0)) {
    throw InvalidArgument("local damping must be in [0, 1), got " + format_number(scene_.contact.local_damping));
  }
  if (options_.threads < 1) throw InvalidArgument("threads must be >= 1, got " + std::to_string(options_.threads));
  if (options_.rebalance_interval < 0) {
    throw InvalidArgument("rebalance interval must be >= 0, got " + std::to_string(options_.rebalance_interval));
  }
  pair_share_.assign(options_.threads, 1.0 / options_.threads);
#if defined(__x86_64__)
  __builtin_cpu_init();
  claim_lines_ahead_ = options_.threads > 1 && __builtin_cpu_supports("prfchw");
#endif
  busy_seconds_.assign(options_.threads, 0.0);
  team_loops_.assign(options_.threads, 0);
  if (options_.threads > 1) {
    handoffs_ready_ = std::make_unique<ProgressCounters>(static_cast<unsigned>(options_.threads),
                                                          static_cast<unsigned>(omp_get_num_procs()));
  }
  inverse_mass_.resize(n);
  inverse_inertia_.resize(n);
  mass_.resize(n);
  double diameter_sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    require_positive("particle radius (m)", p.radius[i]);
    const double r = p.radius[i];
    mass_[i] = scene_.material.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    inverse_mass_[i] = 1.0 / mass_[i];
    inverse_inertia_[i] = 1.0 / (0.4 * mass_[i] * r * r);  // solid sphere, I = (2/5) m R^2
    diameter_sum += 2 * r;
  }
  skin_ = options_.skin_fraction * diameter_sum / static_cast<double>(n);
  force_.assign(n, {});
  torque_.assign(n, {});
  rotation_.assign(n, {});
  rebuild();
  if constexpr (Model::tangential) {
    std::unordered_map<std::uint64_t, Vec3> stored;
    for (const auto& h : scene_.history) {
      const auto a = std::min(h.first, h.second), b = std::max(h.first, h.second);
      stored[(std::uint64_t(a) << 32) | b] = h.first < h.second ? h.tangential_force : -h.tangential_force;
    }
    for (std::size_t q = 0; q < pairs_.size(); ++q) {
      const auto it = stored.find((std::uint64_t(pairs_.first[q]) << 32) | pairs_.second[q]);
      if (it != stored.end()) tangential_[q] = it->second;
    }
  }
  scene_.history.clear();
  compute_forces(0.0);
}

template <class Model>
void Engine<Model>::rebuild() {
  const auto previous = pairs_.build(scene_.cell, scene_.particles.position, scene_.particles.radius, skin_);
  const std::size_t m = pairs_.size();
  if constexpr (Model::tangential) {
    std::vector<Vec3> carried(m);
    for (std::size_t q = 0; q < m; ++q) {
      if (previous[q] != PairList::no_previous) carried[q] = tangential_[static_cast<std::size_t>(previous[q])];
    }
    tangential_ = std::move(carried);
  }
  pair_force_.assign(m, {});
  partition_among_threads();
  pair_normal_.assign(m, 0.0);
  pair_overlap_.assign(m, 0.0);
  pairs_dirty_ = false;
}

template <class Model>
void Engine<Model>::compute_forces(double dt) {
  if (pairs_dirty_ || pairs_.stale(scene_.particles.position)) rebuild();
  if (rebalance_due()) rebalance_threads();
  const int threads = options_.threads;
  double max_ratio = 0.0;
  bool finite = true, team_matches = threads > 1;
  if (threads > 1) {
#pragma omp parallel num_threads(threads) reduction(max : max_ratio) reduction(&& : finite, team_matches)
    {
      // The same for every thread of the team, so all of them skip or all of them reach the barrier.
      team_matches = omp_get_num_threads() == threads;
      if (team_matches) {
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
        max_ratio = contact_loop(t, dt, false);
#pragma omp barrier
        add_up_slots(shared_, t);
        finite = forces_finite(owned_from_[t], owned_from_[t + 1]);
      }
    }
  }
  if (!team_matches) {  // one thread, or OpenMP gave a team of another size
    max_ratio = contact_loop(0, dt, true);
    finite = forces_finite(0, scene_.particles.size());
  }
  end_evaluation(max_ratio, finite);
}

template <class Model>
bool Engine<Model>::rebalance_due() const {
  return options_.threads > 1 && options_.rebalance_interval > 0 &&
         evaluations_since_rebalance_ >= options_.rebalance_interval;
}

template <class Model>
void Engine<Model>::end_evaluation(double max_ratio, bool finite) {
  if (!finite) throw_not_finite();
  max_overlap_ratio_ = max_ratio;
  ++force_evaluations_;
  ++evaluations_since_rebalance_;
  if (max_ratio > options_.overlap_limit_fraction) {
    const auto& radius = scene_.particles.radius;
    for (std::size_t q = 0; q < pairs_.size(); ++q) {
      if (pair_overlap_[q] / (radius[pairs_.first[q]] + radius[pairs_.second[q]]) == max_ratio) {
        throw BlowUp("overlap of contact (" + std::to_string(scene_.particles.id[pairs_.first[q]]) + ", " +
                     std::to_string(scene_.particles.id[pairs_.second[q]]) + ") is " + format_number(max_ratio) +
                     " of R_i + R_j, above the limit " + format_number(options_.overlap_limit_fraction));
      }
    }
  }
}

// Pairs [begin, end) in order: a pair apart has its stored state zeroed (SPEC 1: the spring is
// reset when the contact opens); pairs in contact go through
// contact_force lane_count at a time, and `deliver(q, result, lane)` receives them in pair
// order. Returns the largest overlap / (R_i + R_j).
template <class Model>
template <class Deliver>
GRANMOD_KERNEL_CLONES double Engine<Model>::for_each_contact(std::size_t begin, std::size_t end, double dt, Deliver deliver) {
  // Arrays as local pointers (and the callbacks as local copies): a store through one of them
  // then cannot make the compiler reload the others from the engine in the screening loop.
  const auto& p = scene_.particles;
  const Vec3* const x = p.position.data();
  const double* const radius = p.radius.data();
  const Vec3* const velocity = p.velocity.data();
  const Vec3* const angular_velocity = p.angular_velocity.data();
  const double* const mass = mass_.data();
  const std::uint32_t* const first_of = pairs_.first.data();
  const std::uint32_t* const second_of = pairs_.second.data();
  const Vec3* const shift = pairs_.shift.data();
  Vec3* const pair_force = pair_force_.data();
  double* const pair_normal = pair_normal_.data();
  double* const pair_overlap = pair_overlap_.data();
  Vec3* const tangential = tangential_.data();
  std::uint32_t batch[lane_count];
  Vec3 branch[lane_count];
  int filled = 0;
  double max_ratio = 0.0;
  const bool damped = viscously_damped();
  auto gather = [](const Vec3* values, const std::uint32_t* index) {
    return Vector3<Lanes>{gather_lanes([&](int k) { return values[index[k]].x; }),
                          gather_lanes([&](int k) { return values[index[k]].y; }),
                          gather_lanes([&](int k) { return values[index[k]].z; })};
  };
  auto run_batch = [&] {
    // Unused lanes repeat the first contact; their results are dropped.
    std::uint32_t slot[lane_count], pair[lane_count], first[lane_count], second[lane_count];
    for (int k = 0; k < lane_count; ++k) {
      slot[k] = static_cast<std::uint32_t>(k < filled ? k : 0);
      pair[k] = batch[slot[k]];
      first[k] = first_of[pair[k]];
      second[k] = second_of[pair[k]];
    }
    ContactState<Lanes> state;
    state.branch = gather(branch, slot);
    state.radius_first = gather_lanes([&](int k) { return radius[first[k]]; });
    state.radius_second = gather_lanes([&](int k) { return radius[second[k]]; });
    if (Model::tangential || damped) {
      state.velocity_first = gather(velocity, first);
      state.velocity_second = gather(velocity, second);
    }
    if constexpr (Model::tangential) {
      state.angular_velocity_first = gather(angular_velocity, first);
      state.angular_velocity_second = gather(angular_velocity, second);
      state.spring = gather(tangential, pair);
    }
    if (damped) {
      state.effective_mass = gather_lanes([&](int k) {
        return mass[first[k]] * mass[second[k]] / (mass[first[k]] + mass[second[k]]);
      });
    }
    const ContactForce<Lanes> result = contact_force<Model>(material_pair_, scene_.contact, state, dt);
    const Lanes ratio = result.overlap / (state.radius_first + state.radius_second);
    for (int k = 0; k < filled; ++k) {
      const std::uint32_t q = batch[k];
      pair_force[q] = lane(result.force, k);
      pair_normal[q] = result.normal_force[k];
      pair_overlap[q] = result.overlap[k];
      if constexpr (Model::tangential) tangential[q] = lane(result.spring, k);
      max_ratio = std::max(max_ratio, ratio[k]);
      deliver(q, result, k);
    }
    filled = 0;
  };
  for (std::size_t q = begin; q < end; ++q) {
    const std::uint32_t i = first_of[q], j = second_of[q];
    const Vec3 r = x[j] - x[i] + shift[q];
    const double reach = radius[i] + radius[j];
    if (norm_squared(r) < reach * reach) {
      batch[filled] = static_cast<std::uint32_t>(q);
      branch[filled] = r;
      if (++filled == lane_count) run_batch();
    } else {
      pair_force[q] = {};
      pair_normal[q] = 0.0;
      pair_overlap[q] = 0.0;
      if constexpr (Model::tangential) tangential[q] = {};
    }
  }
  if (filled > 0) run_batch();
  return max_ratio;
}

// Thread t owns a contiguous range of particles holding about 1/T of the pairs as `first`,
// and computes those pairs. Pairs are sorted by `first` and first < second, so a pair's
// `second` belongs to the same thread or a later one; it is shared when it belongs to a later one.
namespace detail {

// The longest run [from, to) of particles in [begin, end) that all satisfy `member` (the first
// of equal length; an empty run at `begin` when none does).
template <class Member>
std::pair<std::uint32_t, std::uint32_t> longest_run(std::uint32_t begin, std::uint32_t end, Member member) {
  std::pair<std::uint32_t, std::uint32_t> longest{begin, begin};
  std::uint32_t run_from = begin;
  for (std::uint32_t i = begin; i <= end; ++i) {
    if (i < end && member(i)) continue;
    if (i - run_from > longest.second - longest.first) longest = {run_from, i};
    run_from = i + 1;
  }
  return longest;
}

}  // namespace detail

template <class Model>
void Engine<Model>::partition_among_threads() {
  const double start = omp_get_wtime();
  lay_out_threads();
  partition_seconds_ = omp_get_wtime() - start;
  unbalanced_seconds_ = 0.0;
}

template <class Model>
void Engine<Model>::lay_out_threads() {
  const std::size_t n = scene_.particles.size(), m = pairs_.size();
  const auto threads = static_cast<std::size_t>(options_.threads);
  const auto& offset = pairs_.first_offset;
  owned_from_ = owned_ranges_for_shares();
  slot_from_.assign(threads + 1, static_cast<std::uint32_t>(n));
  shared_.clear(threads);
  handed_off_.clear(threads);
  if (threads == 1) {  // no slots: the contact loop delivers to pairs_.first and pairs_.second
    target_of_first_.clear();
    target_of_second_.clear();
    force_.resize(n);
    if constexpr (Model::tangential) torque_.resize(n);
    return;
  }
  // Slots after the n particles, so the contact loop delivers each end of a pair to one index
  // with no test. A shared particle's contributions as `second` come in canonical order thread
  // by thread (pairs are sorted by `first`), so those of the first thread to touch it are a
  // prefix of its sum: that thread adds them up in one slot as they come, the same additions in
  // the same order. Every other end at a shared particle gets a slot of its own. Thread t's
  // slots start on a fresh cache line (8 Vec3 = 3 lines), so no line has two writers; its
  // prefix slots come first, in particle order, so their owners read them front to back.
  target_of_first_.resize(m);
  target_of_second_.resize(m);
  constexpr std::uint32_t slots_per_line_group = 8;
  // A particle is shared once a thread before its owner reaches it (later threads' pairs never
  // reach back), so thread t's first pass marks the particles whose prefix it sums, and every
  // mark thread t's second pass reads is already made.
  std::vector<std::uint8_t> shared(n, 0), handed_off(n, 0);
  std::vector<std::uint32_t> prefix_slot(n, 0), prefix_particles;
  // The same pass lists the later threads' particles each thread's pairs reach, in index order
  // (see contact_loop); read_by is the latest thread that listed a particle.
  std::vector<std::uint32_t> read_by(n, static_cast<std::uint32_t>(threads));
  faces_read_.clear();
  faces_read_from_.assign(1, 0);
  std::uint32_t next_slot = static_cast<std::uint32_t>(n);
  for (std::size_t t = 0; t < threads; ++t) {
    next_slot = (next_slot + slots_per_line_group - 1) / slots_per_line_group * slots_per_line_group;
    slot_from_[t] = next_slot;
    const std::uint32_t pairs_from = offset[owned_from_[t]], pairs_to = offset[owned_from_[t + 1]];
    // Thread t's shared particles past its longest run of unshared ones are handed off (on a
    // slab, the face at the periodic wrap, which thread 0 computes at the start of its loop
    // and thread t reaches last): see contact_loop. Their marks are all made by now.
    const auto unshared = detail::longest_run(owned_from_[t], owned_from_[t + 1], [&](std::uint32_t i) { return !shared[i]; });
    for (std::uint32_t i = unshared.second; i < owned_from_[t + 1]; ++i) handed_off[i] = shared[i];
    prefix_particles.clear();
    const auto faces_from = static_cast<std::uint32_t>(faces_read_.size());
    for (std::uint32_t q = pairs_from; q < pairs_to; ++q) {
      const std::uint32_t j = pairs_.second[q];
      if (j < owned_from_[t + 1]) continue;
      if (!shared[j]) {
        shared[j] = 1;
        prefix_particles.push_back(j);
      }
      if (read_by[j] != t) {
        read_by[j] = static_cast<std::uint32_t>(t);
        faces_read_.push_back(j);
      }
    }
    std::sort(prefix_particles.begin(), prefix_particles.end());
    std::sort(faces_read_.begin() + faces_from, faces_read_.end());
    faces_read_from_.push_back(static_cast<std::uint32_t>(faces_read_.size()));
    for (std::uint32_t j : prefix_particles) prefix_slot[j] = next_slot++;
    for (std::uint32_t q = pairs_from; q < pairs_to; ++q) {
      const std::uint32_t i = pairs_.first[q], j = pairs_.second[q];
      target_of_first_[q] = shared[i] && !handed_off[i] ? next_slot++ : i;
      if (!shared[j] || handed_off[j]) {  // handed off: t owns it
        target_of_second_[q] = j;
      } else if (prefix_slot[j] >= slot_from_[t]) {  // t laid it out: t's part is the prefix
        target_of_second_[q] = prefix_slot[j];
      } else {
        target_of_second_[q] = next_slot++;
      }
    }
  }
  slot_from_[threads] = next_slot;
  force_.resize(next_slot);
  if constexpr (Model::tangential) torque_.resize(next_slot);
  // What each shared particle sums, in the canonical order: as `second` in pair order (its
  // prefix slot once), then as `first` in pair order.
  std::vector<std::uint32_t> pair_at(m);  // the pairs in `second` order
  for (std::uint32_t q = 0; q < m; ++q) pair_at[pairs_.second_slot[q]] = q;
  for (std::size_t t = 0; t < threads; ++t) {
    shared_.from[t] = static_cast<std::uint32_t>(shared_.particles.size());
    handed_off_.from[t] = static_cast<std::uint32_t>(handed_off_.particles.size());
    for (std::uint32_t i = owned_from_[t]; i < owned_from_[t + 1]; ++i) {
      if (handed_off[i]) {  // what the threads before t deliver: the first pairs in `second` order
        handed_off_.particles.push_back(i);
        handed_off_.sources.push_back(prefix_slot[i]);
        for (std::uint32_t k = pairs_.second_offset[i]; k < pairs_.second_offset[i + 1]; ++k) {
          const std::uint32_t q = pair_at[k];
          if (pairs_.first[q] >= owned_from_[t]) break;
          if (target_of_second_[q] != prefix_slot[i]) handed_off_.sources.push_back(target_of_second_[q]);
        }
        handed_off_.source_from.push_back(static_cast<std::uint32_t>(handed_off_.sources.size()));
        continue;
      }
      if (!shared[i]) continue;
      shared_.particles.push_back(i);
      shared_.sources.push_back(prefix_slot[i]);
      for (std::uint32_t k = pairs_.second_offset[i]; k < pairs_.second_offset[i + 1]; ++k) {
        const std::uint32_t slot = target_of_second_[pair_at[k]];
        if (slot != prefix_slot[i]) shared_.sources.push_back(slot);
      }
      for (std::uint32_t q = offset[i]; q < offset[i + 1]; ++q) shared_.sources.push_back(target_of_first_[q]);
      shared_.source_from.push_back(static_cast<std::uint32_t>(shared_.sources.size()));
    }
  }
  shared_.from[threads] = static_cast<std::uint32_t>(shared_.particles.size());
  handed_off_.from[threads] = static_cast<std::uint32_t>(handed_off_.particles.size());
  // Where each thread's loop is through the pairs that deliver to later threads' handed-off
  // particles, and where it first reaches one of its own.
  handoff_ready_pair_.resize(threads);
  handoff_wait_pair_.resize(threads);
  for (std::size_t t = 0; t < threads; ++t) {
    const std::uint32_t pairs_from = offset[owned_from_[t]], pairs_to = offset[owned_from_[t + 1]];
    handoff_ready_pair_[t] = pairs_from;
    handoff_wait_pair_[t] = pairs_to;
    for (std::uint32_t q = pairs_from; q < pairs_to; ++q) {
      const std::uint32_t i = pairs_.first[q], j = pairs_.second[q];
      const bool later_thread = j >= owned_from_[t + 1];
      if (handed_off[j] && later_thread) handoff_ready_pair_[t] = q + 1;
      if (handed_off[i] || (handed_off[j] && !later_thread)) handoff_wait_pair_[t] = std::min(handoff_wait_pair_[t], q);
    }
  }
  // Each thread's interior: the longest run of its particles that wait for no shared sum.
  interior_from_.resize(threads);
  interior_to_.resize(threads);
  for (std::size_t t = 0; t < threads; ++t) {
    std::tie(interior_from_[t], interior_to_[t]) = detail::longest_run(
        owned_from_[t], owned_from_[t + 1], [&](std::uint32_t i) { return !shared[i] || handed_off[i]; });
  }
}

template <class Model>
std::vector<std::uint32_t> Engine<Model>::owned_ranges_for_shares() const {
  const std::size_t n = scene_.particles.size(), m = pairs_.size();
  const auto threads = static_cast<std::size_t>(options_.threads);
  const auto& offset = pairs_.first_offset;
  std::vector<std::uint32_t> from(threads + 1, static_cast<std::uint32_t>(n));
  from[0] = 0;
  double cumulative_share = 0.0;
  for (std::size_t t = 1; t < threads; ++t) {
    cumulative_share += pair_share_[t - 1];
    const auto target = static_cast<std::size_t>(static_cast<double>(m) * cumulative_share);
    from[t] = static_cast<std::uint32_t>(std::lower_bound(offset.begin(), offset.end(), target) - offset.begin());
    from[t] = std::clamp(from[t], from[t - 1], static_cast<std::uint32_t>(n));
  }
  return from;
}

// Moves the partition towards equal busy times: each thread's new share is the mean of its old
// one and its measured speed (pairs per second) over the speeds of all. Halfway steps keep
// timing noise from throwing the partition about; a floor keeps every thread measured. A new
// layout is made only once the time uneven shares have cost the team since the last one (each
// interval, the slowest thread's busy time over the mean) exceeds what that one took to make
// (10k packing: 0.4-0.6 ms, while the team waits; the rent-or-buy rule): a lasting imbalance
// gets through within an interval or two, and timing noise re-partitions seldom.
template <class Model>
void Engine<Model>::rebalance_threads() {
  const std::size_t threads = pair_share_.size();
  const auto& offset = pairs_.first_offset;
  std::vector<double> speed(threads);
  double total_speed = 0.0, slowest = 0.0, mean = 0.0;
  for (std::size_t t = 0; t < threads; ++t) {
    const double pairs = offset[owned_from_[t + 1]] - offset[owned_from_[t]];
    speed[t] = busy_seconds_[t] > 0.0 ? std::max(pairs, 1.0) / busy_seconds_[t] : 0.0;
    total_speed += speed[t];
    slowest = std::max(slowest, busy_seconds_[t]);
    mean += busy_seconds_[t] / static_cast<double>(threads);
  }
  evaluations_since_rebalance_ = 0;
  std::fill(busy_seconds_.begin(), busy_seconds_.end(), 0.0);
  if (!(total_speed > 0.0 && std::isfinite(total_speed))) return;
  unbalanced_seconds_ += slowest - mean;
  const double floor = 0.1 / static_cast<double>(threads);
  double total_share = 0.0;
  for (std::size_t t = 0; t < threads; ++t) {
    pair_share_[t] = std::max(floor, 0.5 * pair_share_[t] + 0.5 * speed[t] / total_speed);
    total_share += pair_share_[t];
  }
  for (double& share : pair_share_) share /= total_share;
  if (unbalanced_seconds_ > partition_seconds_ && owned_ranges_for_shares() != owned_from_) partition_among_threads();
}

// Thread t computes the pairs of the particles it owns (one thread owns all). A particle no
// other thread touches gets its forces added as the contacts come, in pair order: pairs are
// sorted by `first` and first < second, so it receives every contribution as `second` before
// its own as `first`. The ends of pairs at a shared particle go to slots
// (partition_among_threads lays them out), and add_up_slots adds the slots in that same order
// once the threads before are done (or, for a handed-off particle, the slots of the threads
// before, and then its owner goes on as for an unshared one). So any number of threads, and
// any partition, give the same bits; so does one thread delivering every pair straight to its particles (`alone`). Apart
// pairs add nothing: a slot stays zero, and adding zero to a sum that starts at +0 changes no bit.
template <class Model>
double Engine<Model>::contact_loop(std::size_t t, double dt, bool alone) {
  const double start = omp_get_wtime();
  const std::size_t from = alone ? 0 : owned_from_[t], to = alone ? scene_.particles.size() : owned_from_[t + 1];
  const bool direct = alone || options_.threads == 1;
  std::fill(force_.begin() + from, force_.begin() + to, Vec3{});
  if constexpr (Model::tangential) std::fill(torque_.begin() + from, torque_.begin() + to, Vec3{});
  if (!direct) {
    std::fill(force_.begin() + slot_from_[t], force_.begin() + slot_from_[t + 1], Vec3{});
    if constexpr (Model::tangential) std::fill(torque_.begin() + slot_from_[t], torque_.begin() + slot_from_[t + 1], Vec3{});
  }
  // The callback captures pointers, by value: see for_each_contact.
  auto deliver = [force = force_.data(), torque = torque_.data(),
                  to_first = direct ? pairs_.first.data() : target_of_first_.data(),
                  to_second = direct ? pairs_.second.data() : target_of_second_.data()](
                     std::uint32_t q, const ContactForce<Lanes>& c, int k) {
    const std::uint32_t i = to_first[q], j = to_second[q];
    const Vec3 f = lane(c.force, k);
    force[i] -= f;
    force[j] += f;
    if constexpr (Model::tangential) {
      torque[i] += lane(c.torque_on_first, k);
      torque[j] += lane(c.torque_on_second, k);
    }
  };
  const std::size_t begin = pairs_.first_offset[from], end = pairs_.first_offset[to];
  if (direct) return for_each_contact(begin, end, dt, deliver);
  // Handed-off particles: thread t publishes once its loop is through the pairs that deliver
  // to later threads' handed-off particles, and before its first pair at one of its own it
  // waits for the threads before it to publish, adds their slots (in canonical order, as the
  // shared sums would) into the particle, and then delivers its own contributions straight to
  // it, as to an unshared particle. Thread 0 waits for nobody, so the chain of waits ends.
  // The later threads' face particles this loop reads were written by their owners' drifts,
  // and a line another core has written comes over on a demand miss, one stall at a time in
  // the loop; loaded first in one tight loop, the misses overlap. (Software prefetches of the
  // same lines changed nothing here.) With the fetch-back in take_over: 10k packing, 2 threads,
  // 2.802e7 -> 2.858e7 and 2.722e7 -> 2.831e7 particle-steps/s (medians of 10 alternating runs).
  const bool reads_velocities = Model::tangential || viscously_damped();  // as for_each_contact gathers them
  pull_in_state(std::span(faces_read_).subspan(faces_read_from_[t], faces_read_from_[t + 1] - faces_read_from_[t]),
                reads_velocities);
  const std::uint64_t loop = team_loops_[t] + 1;
  double waited = 0.0;
  auto publish = [&] { handoffs_ready_->publish(static_cast<unsigned>(t), loop); };
  auto take_over = [&] {
    const double wait_start = omp_get_wtime();
    for (std::size_t u = 0; u < t; ++u) handoffs_ready_->wait_for(static_cast<unsigned>(u), loop);
    waited = omp_get_wtime() - wait_start;
    add_up_slots(handed_off_, t);
    // The threads before read these particles at the start of their loops and took the lines
    // with them (on this project's AMD machines a line its owner has written goes to the
    // reader for keeps, as the timings show: this thread's last pairs, at these particles, ran
    // 25-40 % slow), so fetching them back in one go beats a miss at each pair.
    pull_in_state(std::span(handed_off_.particles).subspan(handed_off_.from[t], handed_off_.from[t + 1] - handed_off_.from[t]),
                  reads_velocities);
  };
  const std::size_t ready = handoff_ready_pair_[t], wait = handoff_wait_pair_[t];
  double max_ratio = 0.0;
  if (ready <= wait) {
    max_ratio = for_each_contact(begin, ready, dt, deliver);
    publish();
    max_ratio = std::max(max_ratio, for_each_contact(ready, wait, dt, deliver));
    if (wait < end) take_over();
  } else {
    max_ratio = for_each_contact(begin, wait, dt, deliver);
    take_over();
    max_ratio = std::max(max_ratio, for_each_contact(wait, ready, dt, deliver));
    publish();
  }
  max_ratio = std::max(max_ratio, for_each_contact(std::max(ready, wait), end, dt, deliver));
  team_loops_[t] = loop;
  busy_seconds_[t] += omp_get_wtime() - start - waited;  // for rebalance_threads
  return max_ratio;
}

template <class Model>
void Engine<Model>::add_up_slots(const SlotSums& sums, std::size_t t) {
  for (std::uint32_t s = sums.from[t]; s < sums.from[t + 1]; ++s) {
    Vec3 f{}, torque{};
    for (std::uint32_t k = sums.source_from[s]; k < sums.source_from[s + 1]; ++k) {
      f += force_[sums.sources[k]];
      if constexpr (Model::tangential) torque += torque_[sums.sources[k]];
    }
    const std::uint32_t i = sums.particles[s];
    force_[i] = f;
    if constexpr (Model::tangential) torque_[i] = torque;
  }
}

template <class Model>
void Engine<Model>::pull_in_state(std::span<const std::uint32_t> particles, bool velocities) const {
  const auto& p = scene_.particles;
  std::uint64_t sink = 0;  // integer ORs: the loads do not wait on one another
  for (const std::uint32_t i : particles) {
    // .x and .z: a Vec3 may straddle two lines
    sink |= std::bit_cast<std::uint64_t>(p.position[i].x) | std::bit_cast<std::uint64_t>(p.position[i].z);
    if (velocities) sink |= std::bit_cast<std::uint64_t>(p.velocity[i].x) | std::bit_cast<std::uint64_t>(p.velocity[i].z);
    if constexpr (Model::tangential) {
      sink |= std::bit_cast<std::uint64_t>(p.angular_velocity[i].x) | std::bit_cast<std::uint64_t>(p.angular_velocity[i].z);
    }
  }
  asm volatile("" : : "r"(sink));  // the loads are the point; keeps the compiler from dropping them
}

template <class Model>
void Engine<Model>::throw_not_finite() const {
  for (std::size_t i = 0; i < scene_.particles.size(); ++i) {
    if (!std::isfinite(norm_squared(force_[i]))) {
      throw BlowUp("force on particle " + std::to_string(scene_.particles.id[i]) + " is not finite");
    }
  }
  throw BlowUp("a force is not finite");
}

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
[[gnu::always_inline]] inline void Engine<Model>::claim_lines_ahead(std::size_t i, bool position, const StepConstants& c) {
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
      p.angular_velocity[i] +=
          (c.half_dt * inverse_inertia_[i]) * detail::locally_damped(torque_[i], p.angular_velocity[i], c.local_damping);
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
         (pairs_.moved_beyond_allowance(i, p.position[i]) ? moved_beyond_skin : 0u);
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
      report[t].found = particle_pass<false, true>(owned_from_[t], owned_from_[t + 1], c);
      int since_rebalance = evaluations_since_rebalance_;  // each thread's copy; thread 0 keeps the engine's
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
        const double pass_start = omp_get_wtime();
        auto pass = [&](std::size_t from, std::size_t to) {
          return s + 1 < steps ? particle_pass<true, true>(from, to, c) : particle_pass<true, false>(from, to, c);
        };
        // The interior first: its forces are complete, and no other thread reads its particles
        // now (a handed-off one was read before this thread's contact loop got past it).
        unsigned found_now = pass(interior_from_[t], interior_to_[t]);
        // The shared particles need the slots of the threads before t (later threads' pairs
        // never reach back), and thread t's contact loop reads none of theirs, so it waits for
        // those alone.
        const double wait_start = omp_get_wtime();
        for (std::size_t u = 0; u < t; ++u) contact_loops_done.wait_for(static_cast<unsigned>(u), s + 1);
        const double waited = omp_get_wtime() - wait_start;
        add_up_slots(shared_, t);
        found_now |= pass(owned_from_[t], interior_from_[t]) | pass(interior_to_[t], owned_from_[t + 1]);
        report[t] = {found_now, ratio};
        busy_seconds_[t] += omp_get_wtime() - pass_start - waited;  // the rebalance evens out whole steps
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
    for (std::size_t q = 0; q < pairs_.size(); ++q) {
      if (pair_overlap_[q] <= 0.0) continue;
      const std::uint32_t i = pairs_.first[q], j = pairs_.second[q];
      const Vec3 r = x[j] - x[i] + pairs_.shift[q];
      const Vec3 n = (1.0 / norm(r)) * r;
      const Vec3 du = gradient * r;
      const Vec3 slip = du - dot(du, n) * n;
      const auto pair = theory::with_radii(material_pair_, p.radius[i], p.radius[j]);
      tangential_[q] = mindlin_loaded(tangential_[q], theory::tangential_stiffness(pair, pair_overlap_[q]), slip);
      if constexpr (Model::sliding) tangential_[q] = coulomb_capped(tangential_[q], scene_.contact.friction * pair_normal_[q]);
    }
  }
  const Mat3 map = Mat3::identity() + gradient;
  for (auto& position : p.position) position = map * position;
  scene_.cell.deform(gradient);
  pairs_.update_shifts(scene_.cell);
  if (!pairs_.strain_affinely(map)) pairs_dirty_ = true;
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

// Every pair, with no test: a pair apart holds a zero force (for_each_contact), and adding its
// +-0 terms changes no bit of a sum that starts at +0 (round to nearest never makes such a sum
// -0), so this is the sum over the contacts in pair order, without a branch that the mix of
// contacts and gaps in the list mispredicts.
template <class Model>
Mat3 Engine<Model>::contact_stress() const {
  Mat3 sum;
  const auto& x = scene_.particles.position;
  for (std::size_t q = 0; q < pairs_.size(); ++q) {
    const Vec3 r = x[pairs_.second[q]] - x[pairs_.first[q]] + pairs_.shift[q];
    sum = sum + outer(pair_force_[q], r);
  }
  return (1.0 / scene_.cell.volume()) * sum;
}

template <class Model>
Mat3 Engine<Model>::kinetic_stress() const {
  Mat3 sum;
  const auto& v = scene_.particles.velocity;
  for (std::size_t i = 0; i < v.size(); ++i) sum = sum + mass_[i] * outer(v[i], v[i]);
  return (1.0 / scene_.cell.volume()) * sum;
}

template <class Model>
BalanceMeasures Engine<Model>::balance() const {
  double largest = 0.0;
  for (const auto& f : forces()) largest = std::max(largest, norm(f));
  double total = 0.0;
  std::size_t count = 0;
  for (std::size_t q = 0; q < pairs_.size(); ++q) {
    if (pair_overlap_[q] > 0.0) {
      total += pair_normal_[q];
      ++count;
    }
  }
  return {largest, count ? total / static_cast<double>(count) : 0.0};
}

template <class Model>
double Engine<Model>::kinetic_energy() const {
  const auto& p = scene_.particles;
  double energy = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    energy += 0.5 * mass_[i] * norm_squared(p.velocity[i]);
    if constexpr (Model::tangential) energy += 0.5 / inverse_inertia_[i] * norm_squared(p.angular_velocity[i]);
  }
  return energy;
}

template <class Model>
double Engine<Model>::elastic_energy() const {
  double energy = 0.0;
  const auto& radius = scene_.particles.radius;
  for (std::size_t q = 0; q < pairs_.size(); ++q) {
    if (pair_overlap_[q] <= 0.0) continue;
    const auto pair = theory::with_radii(material_pair_, radius[pairs_.first[q]], radius[pairs_.second[q]]);
    energy += theory::normal_elastic_energy(pair, pair_overlap_[q]);
    if constexpr (Model::tangential) {
      energy += norm_squared(tangential_[q]) / (2 * theory::tangential_stiffness(pair, pair_overlap_[q]));
    }
  }
  return energy;
}

template <class Model>
std::size_t Engine<Model>::contact_count() const {
  return static_cast<std::size_t>(std::count_if(pair_overlap_.begin(), pair_overlap_.end(), [](double o) { return o > 0.0; }));
}

template <class Model>
std::vector<ContactRecord> Engine<Model>::contacts() const {
  std::vector<ContactRecord> records;
  const auto& x = scene_.particles.position;
  for (std::size_t q = 0; q < pairs_.size(); ++q) {
    if (pair_overlap_[q] <= 0.0) continue;
    ContactRecord record{pairs_.first[q], pairs_.second[q], x[pairs_.second[q]] - x[pairs_.first[q]] + pairs_.shift[q],
                         pair_overlap_[q], pair_normal_[q], pair_force_[q], {}};
    if constexpr (Model::tangential) record.tangential_force = tangential_[q];
    records.push_back(record);
  }
  return records;
}

template <class Model>
double Engine<Model>::solid_fraction() const {
  double volume = 0.0;
  for (double r : scene_.particles.radius) volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  return volume / scene_.cell.volume();
}

template <class Model>
Scene Engine<Model>::snapshot() const {
  Scene copy;
  snapshot(copy);
  return copy;
}

// Assigning member by member keeps `into`'s vectors where they are large enough, so a run that
// saves its last good state every so often allocates (and faults in) its storage once.
template <class Model>
void Engine<Model>::snapshot(Scene& into) const {
  into = scene_;
  into.history.clear();
  if constexpr (Model::tangential) {
    for (std::size_t q = 0; q < pairs_.size(); ++q) {
      if (pair_overlap_[q] > 0.0) into.history.push_back({pairs_.first[q], pairs_.second[q], tangential_[q]});
    }
  }
}

template <class Model>
double Engine<Model>::critical_time_step() const {
  double smallest = INFINITY;
  const auto& radius = scene_.particles.radius;
  for (std::size_t q = 0; q < pairs_.size(); ++q) {
    if (pair_overlap_[q] <= 0.0) continue;
    const std::uint32_t i = pairs_.first[q], j = pairs_.second[q];
    const auto pair = theory::with_radii(material_pair_, radius[i], radius[j]);
    const double m = mass_[i] * mass_[j] / (mass_[i] + mass_[j]);
    smallest = std::min(smallest, std::sqrt(m / theory::normal_stiffness(pair, pair_overlap_[q])));
  }
  return smallest;
}

}  // namespace granmod::dem
