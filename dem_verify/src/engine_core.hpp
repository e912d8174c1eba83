#pragma once
// The core of Engine<Model>'s implementation (engine_impl.hpp gathers it with its parts): the
// construction, the neighbour rebuild and the force evaluation.
#include "granmod/dem/engine.hpp"

#include <algorithm>
#include <bit>
#include <exception>
#include <numbers>
#include <tuple>
#include <unordered_map>
#include <utility>

#include <omp.h>

#include "force_team.hpp"
#include "granmod/base/errors.hpp"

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
        if (h.first >= n || h.second >= n)
          throw InvalidArgument("contact history names a particle beyond " + std::to_string(n));
        h.first = new_index[h.first];
        h.second = new_index[h.second];
      }
    }
  }
  set_up();
  rebuild();
  if constexpr (Model::tangential) {
    std::unordered_map<std::uint64_t, Vec3> stored;
    for (const auto& h : scene_.history) {
      const auto a = std::min(h.first, h.second), b = std::max(h.first, h.second);
      stored[(std::uint64_t(a) << 32) | b] = h.first < h.second ? h.tangential_force : -h.tangential_force;
    }
    for (std::size_t q = 0; q < store_.pairs.size(); ++q) {
      const auto it = stored.find((std::uint64_t(store_.pairs.first[q]) << 32) | store_.pairs.second[q]);
      if (it != stored.end()) store_.tangential[q] = it->second;
    }
  }
  scene_.history.clear();
  compute_forces(0.0);
}

// Out of line, where ForceTeam is complete (engine.hpp holds it by pointer).
template <class Model>
Engine<Model>::~Engine() = default;
template <class Model>
Engine<Model>::Engine(Engine&&) noexcept = default;
template <class Model>
Engine<Model>& Engine<Model>::operator=(Engine&&) noexcept = default;

template <class Model>
void Engine<Model>::set_up() {
  team_ = std::make_unique<ForceTeam>();
  Particles& p = scene_.particles;
  const std::size_t n = p.size();
  require_positive("grain density (kg/m^3)", scene_.material.density);
  validate_contact_parameters(scene_.contact);  // the rules every reader applies (scene.hpp)
  if (options_.threads < 1) throw InvalidArgument("threads must be >= 1, got " + std::to_string(options_.threads));
  if (options_.rebalance_interval < 0) {
    throw InvalidArgument("rebalance interval must be >= 0, got " + std::to_string(options_.rebalance_interval));
  }
  team_->pair_share.assign(options_.threads, 1.0 / options_.threads);
#if defined(__x86_64__) && !defined(__clang__)  // clang's builtin does not know "prfchw"
  __builtin_cpu_init();
  claim_lines_ahead_ = options_.threads > 1 && __builtin_cpu_supports("prfchw");
#endif
  team_->busy_seconds.assign(options_.threads, 0.0);
  team_->loops.assign(options_.threads, 0);
  if (options_.threads > 1) {
    team_->handoffs_ready = std::make_unique<ProgressCounters>(static_cast<unsigned>(options_.threads),
                                                               static_cast<unsigned>(omp_get_num_procs()));
  }
  inverse_mass_.resize(n);
  inverse_inertia_.resize(n);
  mass_.resize(n);
  double diameter_sum = 0.0, mass_sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    require_positive("particle radius (m)", p.radius[i]);
    const double r = p.radius[i];
    mass_[i] = scene_.material.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    mass_sum += mass_[i];
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double r = p.radius[i];
    if (options_.equal_masses) mass_[i] = mass_sum / static_cast<double>(n);
    inverse_mass_[i] = 1.0 / mass_[i];
    inverse_inertia_[i] = 1.0 / (0.4 * mass_[i] * r * r);  // solid sphere, I = (2/5) m R^2
    diameter_sum += 2 * r;
  }
  skin_ = options_.skin_fraction * diameter_sum / static_cast<double>(n);
  force_.assign(n, {});
  torque_.assign(n, {});
  rotation_.assign(n, {});
}

template <class Model>
Engine<Model>::Engine(StateReader& state, const EngineOptions& options) : options_(options) {
  if (state.text() != Model::name) throw InvalidArgument(state.source() + ": holds another contact law's engine");
  static_assert(std::is_trivially_copyable_v<Cell> && std::is_trivially_copyable_v<GrainMaterial> &&
                std::is_trivially_copyable_v<ContactParameters>);
  scene_.cell = state.value<Cell>();
  scene_.material = state.value<GrainMaterial>();
  scene_.contact = state.value<ContactParameters>();
  material_pair_ = theory::identical_spheres(scene_.material.elastic);
  Particles& p = scene_.particles;
  p.position = state.values<Vec3>();
  p.velocity = state.values<Vec3>();
  p.angular_velocity = state.values<Vec3>();
  p.radius = state.values<double>();
  p.id = state.values<std::uint64_t>();
  const std::size_t n = p.size();
  if (n == 0 || p.velocity.size() != n || p.angular_velocity.size() != n || p.radius.size() != n || p.id.size() != n) {
    throw InvalidArgument(state.source() + ": the particle arrays do not match");
  }
  validate_scene(scene_);
  set_up();
  store_.pairs.restore_state(state);
  const std::size_t m = store_.pairs.size();
  store_.force = state.values<Vec3>();
  store_.tangential = state.values<Vec3>();
  store_.normal = state.values<double>();
  store_.overlap = state.values<double>();
  if (store_.pairs.first_offset.size() != n + 1 || store_.force.size() != m ||
      store_.tangential.size() != (Model::tangential ? m : 0) || store_.normal.size() != m ||
      store_.overlap.size() != m) {
    throw InvalidArgument(state.source() + ": the neighbour list does not match the particles");
  }
  for (std::size_t q = 0; q < m; ++q) {
    if (store_.pairs.first[q] >= n || store_.pairs.second[q] >= n || store_.pairs.second_slot[q] >= m)
      throw InvalidArgument(state.source() + ": the neighbour list names a particle beyond " + std::to_string(n));
  }
  partition_among_threads();
  const auto forces = state.values<Vec3>(), torques = state.values<Vec3>();
  rotation_ = state.values<Vec3>();
  if (forces.size() != n || torques.size() != n || rotation_.size() != n) {
    throw InvalidArgument(state.source() + ": the force arrays do not match the particles");
  }
  std::copy(forces.begin(), forces.end(), force_.begin());
  std::copy(torques.begin(), torques.end(), torque_.begin());
  max_overlap_ratio_ = state.value<double>();
  force_evaluations_ = state.value<std::uint64_t>();
  pairs_dirty_ = false;
}

template <class Model>
void Engine<Model>::save_state(StateWriter& state) const {
  state.text(Model::name);
  state.value(scene_.cell);
  state.value(scene_.material);
  state.value(scene_.contact);
  const Particles& p = scene_.particles;
  state.values(p.position);
  state.values(p.velocity);
  state.values(p.angular_velocity);
  state.values(p.radius);
  state.values(p.id);
  store_.pairs.save_state(state);
  state.values(store_.force);
  state.values(store_.tangential);
  state.values(store_.normal);
  state.values(store_.overlap);
  const std::size_t n = p.size();
  state.values(std::span<const Vec3>(force_.data(), n));
  state.values(std::span<const Vec3>(torque_.data(), n));
  state.values(rotation_);
  state.value(max_overlap_ratio_);
  state.value(force_evaluations_);
}

template <class Model>
void Engine<Model>::rebuild() {
  const auto previous = store_.pairs.build(scene_.cell, scene_.particles.position, scene_.particles.radius, skin_);
  const std::size_t m = store_.pairs.size();
  if constexpr (Model::tangential) {
    std::vector<Vec3> carried(m);
    for (std::size_t q = 0; q < m; ++q) {
      if (previous[q] != PairList::no_previous) carried[q] = store_.tangential[static_cast<std::size_t>(previous[q])];
    }
    store_.tangential = std::move(carried);
  }
  store_.force.assign(m, {});
  partition_among_threads();
  store_.normal.assign(m, 0.0);
  store_.overlap.assign(m, 0.0);
  pairs_dirty_ = false;
}

template <class Model>
void Engine<Model>::compute_forces(double dt) {
  if (pairs_dirty_ || store_.pairs.stale(scene_.particles.position)) rebuild();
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
        add_up_slots(team_->layout.shared, t);
        finite = forces_finite(team_->layout.owned_from[t], team_->layout.owned_from[t + 1]);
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
         team_->evaluations_since_rebalance >= options_.rebalance_interval;
}

template <class Model>
void Engine<Model>::end_evaluation(double max_ratio, bool finite) {
  if (!finite) throw_not_finite();
  max_overlap_ratio_ = max_ratio;
  ++force_evaluations_;
  ++team_->evaluations_since_rebalance;
  if (max_ratio > options_.overlap_limit_fraction) {
    const auto& radius = scene_.particles.radius;
    for (std::size_t q = 0; q < store_.pairs.size(); ++q) {
      if (store_.overlap[q] / (radius[store_.pairs.first[q]] + radius[store_.pairs.second[q]]) == max_ratio) {
        throw BlowUp("overlap of contact (" + std::to_string(scene_.particles.id[store_.pairs.first[q]]) + ", " +
                     std::to_string(scene_.particles.id[store_.pairs.second[q]]) + ") is " + format_number(max_ratio) +
                     " of R_i + R_j, above the limit " + format_number(options_.overlap_limit_fraction));
      }
    }
  }
}

}  // namespace granmod::dem
