#pragma once
// Part of Engine<Model>'s implementation (engine_impl.hpp gathers the parts over engine_core.hpp):
// the contact loop over the pairs, the threads' shares of it and their slot sums.
#include "engine_core.hpp"

namespace granmod::dem {

// A vector per lane: values[index[k]] in lane k.
[[gnu::always_inline]] inline Vector3<Lanes> gather_vectors(const Vec3* values, const std::uint32_t* index) {
  return Vector3<Lanes>{gather_lanes([&](int k) { return values[index[k]].x; }),
                        gather_lanes([&](int k) { return values[index[k]].y; }),
                        gather_lanes([&](int k) { return values[index[k]].z; })};
}

// Pairs [begin, end) in order: a pair apart has its stored state zeroed (SPEC 1: the spring is
// reset when the contact opens); pairs in contact go through
// contact_force lane_count at a time, and `deliver(q, result, lane)` receives them in pair
// order. Returns the largest overlap / (R_i + R_j).
template <class Model>
template <class Deliver>
GRANMOD_KERNEL_CLONES double Engine<Model>::for_each_contact(std::size_t begin, std::size_t end, double dt,
                                                             Deliver deliver) {
  // Arrays as local pointers (and the callbacks as local copies): a store through one of them
  // then cannot make the compiler reload the others from the engine in the screening loop.
  const auto& p = scene_.particles;
  const Vec3* const x = p.position.data();
  const double* const radius = p.radius.data();
  const Vec3* const velocity = p.velocity.data();
  const Vec3* const angular_velocity = p.angular_velocity.data();
  const double* const mass = mass_.data();
  const std::uint32_t* const first_of = store_.pairs.first.data();
  const std::uint32_t* const second_of = store_.pairs.second.data();
  const Vec3* const shift = store_.pairs.shift.data();
  Vec3* const pair_force = store_.force.data();
  double* const pair_normal = store_.normal.data();
  double* const pair_overlap = store_.overlap.data();
  Vec3* const tangential = store_.tangential.data();
  std::uint32_t batch[lane_count];
  Vec3 branch[lane_count];
  int filled = 0;
  double max_ratio = 0.0;
  const bool damped = viscously_damped();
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
    state.branch = gather_vectors(branch, slot);
    state.radius_first = gather_lanes([&](int k) { return radius[first[k]]; });
    state.radius_second = gather_lanes([&](int k) { return radius[second[k]]; });
    if (Model::tangential || damped) {
      state.velocity_first = gather_vectors(velocity, first);
      state.velocity_second = gather_vectors(velocity, second);
    }
    if constexpr (Model::tangential) {
      state.angular_velocity_first = gather_vectors(angular_velocity, first);
      state.angular_velocity_second = gather_vectors(angular_velocity, second);
      state.spring = gather_vectors(tangential, pair);
    }
    if (damped) {
      state.effective_mass =
          gather_lanes([&](int k) { return mass[first[k]] * mass[second[k]] / (mass[first[k]] + mass[second[k]]); });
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

template <class Model>
void Engine<Model>::partition_among_threads() {
  const double start = omp_get_wtime();
  const std::size_t entries = team_->layout.lay_out(store_.pairs, scene_.particles.size(), team_->pair_share);
  force_.resize(entries);
  if constexpr (Model::tangential) torque_.resize(entries);
  team_->partition_seconds = omp_get_wtime() - start;
  team_->unbalanced_seconds = 0.0;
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
  const std::size_t threads = team_->pair_share.size();
  const auto& offset = store_.pairs.first_offset;
  std::vector<double> speed(threads);
  double total_speed = 0.0, slowest = 0.0, mean = 0.0;
  for (std::size_t t = 0; t < threads; ++t) {
    const double pairs = offset[team_->layout.owned_from[t + 1]] - offset[team_->layout.owned_from[t]];
    speed[t] = team_->busy_seconds[t] > 0.0 ? std::max(pairs, 1.0) / team_->busy_seconds[t] : 0.0;
    total_speed += speed[t];
    slowest = std::max(slowest, team_->busy_seconds[t]);
    mean += team_->busy_seconds[t] / static_cast<double>(threads);
  }
  team_->evaluations_since_rebalance = 0;
  std::fill(team_->busy_seconds.begin(), team_->busy_seconds.end(), 0.0);
  if (!(total_speed > 0.0 && std::isfinite(total_speed))) return;
  team_->unbalanced_seconds += slowest - mean;
  const double floor = 0.1 / static_cast<double>(threads);
  double total_share = 0.0;
  for (std::size_t t = 0; t < threads; ++t) {
    team_->pair_share[t] = std::max(floor, 0.5 * team_->pair_share[t] + 0.5 * speed[t] / total_speed);
    total_share += team_->pair_share[t];
  }
  for (double& share : team_->pair_share) share /= total_share;
  if (team_->unbalanced_seconds > team_->partition_seconds &&
      ThreadLayout::owned_ranges(store_.pairs, scene_.particles.size(), team_->pair_share) != team_->layout.owned_from)
    partition_among_threads();
}

// Thread t computes the pairs of the particles it owns (one thread owns all). A particle no
// other thread touches gets its forces added as the contacts come, in pair order: pairs are
// sorted by `first` and first < second, so it receives every contribution as `second` before
// its own as `first`. The ends of pairs at a shared particle go to slots
// (partition_among_threads lays them out), and add_up_slots adds the slots in that same order
// once the threads before are done (or, for a handed-off particle, the slots of the threads
// before, and then its owner goes on as for an unshared one). So any number of threads, and
// any partition, give the same bits; so does one thread delivering every pair straight to its particles (`alone`).
// Apart pairs add nothing: a slot stays zero, and adding zero to a sum that starts at +0 changes no bit.
template <class Model>
double Engine<Model>::contact_loop(std::size_t t, double dt, bool alone) {
  const double start = omp_get_wtime();
  const std::size_t from = alone ? 0 : team_->layout.owned_from[t],
                    to = alone ? scene_.particles.size() : team_->layout.owned_from[t + 1];
  const bool direct = alone || options_.threads == 1;
  std::fill(force_.begin() + from, force_.begin() + to, Vec3{});
  if constexpr (Model::tangential) std::fill(torque_.begin() + from, torque_.begin() + to, Vec3{});
  if (!direct) {
    std::fill(force_.begin() + team_->layout.slot_from[t], force_.begin() + team_->layout.slot_from[t + 1], Vec3{});
    if constexpr (Model::tangential)
      std::fill(torque_.begin() + team_->layout.slot_from[t], torque_.begin() + team_->layout.slot_from[t + 1], Vec3{});
  }
  // The callback captures pointers, by value: see for_each_contact.
  auto deliver = [force = force_.data(), torque = torque_.data(),
                  to_first = direct ? store_.pairs.first.data() : team_->layout.target_of_first.data(),
                  to_second = direct ? store_.pairs.second.data() : team_->layout.target_of_second.data()](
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
  const std::size_t begin = store_.pairs.first_offset[from], end = store_.pairs.first_offset[to];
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
  pull_in_state(std::span(team_->layout.faces_read)
                    .subspan(team_->layout.faces_read_from[t],
                             team_->layout.faces_read_from[t + 1] - team_->layout.faces_read_from[t]),
                reads_velocities);
  const std::uint64_t loop = team_->loops[t] + 1;
  double waited = 0.0;
  auto publish = [&] { team_->handoffs_ready->publish(static_cast<unsigned>(t), loop); };
  auto take_over = [&] {
    const double wait_start = omp_get_wtime();
    for (std::size_t u = 0; u < t; ++u) team_->handoffs_ready->wait_for(static_cast<unsigned>(u), loop);
    waited = omp_get_wtime() - wait_start;
    add_up_slots(team_->layout.handed_off, t);
    // The threads before read these particles at the start of their loops and took the lines
    // with them (on this project's AMD machines a line its owner has written goes to the
    // reader for keeps, as the timings show: this thread's last pairs, at these particles, ran
    // 25-40 % slow), so fetching them back in one go beats a miss at each pair.
    pull_in_state(std::span(team_->layout.handed_off.particles)
                      .subspan(team_->layout.handed_off.from[t],
                               team_->layout.handed_off.from[t + 1] - team_->layout.handed_off.from[t]),
                  reads_velocities);
  };
  const std::size_t ready = team_->layout.handoff_ready_pair[t], wait = team_->layout.handoff_wait_pair[t];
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
  team_->loops[t] = loop;
  team_->busy_seconds[t] += omp_get_wtime() - start - waited;  // for rebalance_threads
  return max_ratio;
}

template <class Model>
void Engine<Model>::add_up_slots(const ThreadSlotSums& sums, std::size_t t) {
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
    if (velocities)
      sink |= std::bit_cast<std::uint64_t>(p.velocity[i].x) | std::bit_cast<std::uint64_t>(p.velocity[i].z);
    if constexpr (Model::tangential) {
      sink |=
          std::bit_cast<std::uint64_t>(p.angular_velocity[i].x) | std::bit_cast<std::uint64_t>(p.angular_velocity[i].z);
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

}  // namespace granmod::dem
