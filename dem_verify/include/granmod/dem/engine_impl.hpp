#pragma once
// Implementation of Engine<Model> (included by engine.hpp).
#include <algorithm>
#include <numbers>
#include <unordered_map>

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
  rebuild(true);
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
void Engine<Model>::rebuild(bool force_rebuild) {
  if (!force_rebuild && !pairs_dirty_ && !pairs_.stale(scene_.particles.position)) return;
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
  if (options_.threads > 1) {  // the per-pair buffers of compute_pair_forces
    pair_force_by_second_.assign(m, {});
    if constexpr (Model::tangential) {
      torque_on_first_.assign(m, {});
      torque_on_second_.assign(m, {});
    }
  }
  pair_normal_.assign(m, 0.0);
  pair_overlap_.assign(m, 0.0);
  pairs_dirty_ = false;
}

template <class Model>
inline bool Engine<Model>::interact(std::size_t q, double dt, PairContribution& out) {
  const auto& x = scene_.particles.position;
  const auto& v = scene_.particles.velocity;
  const auto& w = scene_.particles.angular_velocity;
  const auto& radius = scene_.particles.radius;
  const std::uint32_t i = pairs_.first[q];
  const std::uint32_t j = pairs_.second[q];
  const Vec3 r = x[j] - x[i] + pairs_.shift[q];
  const double distance_squared = norm_squared(r);
  const double reach = radius[i] + radius[j];
  if (distance_squared >= reach * reach) {
    pair_force_[q] = {};
    pair_normal_[q] = 0.0;
    pair_overlap_[q] = 0.0;
    if constexpr (Model::tangential) tangential_[q] = {};  // SPEC 1: the spring is reset when the contact opens
    return false;
  }
  // 1/|r| as |r| / |r|^2: the square root and the division run side by side instead of one
  // after the other (the force kernel is bound by this chain's latency, not its throughput).
  const double distance = std::sqrt(distance_squared);
  const double overlap = reach - distance;
  const Vec3 n = (distance * (1.0 / distance_squared)) * r;
  const auto pair = theory::with_radii(material_pair_, radius[i], radius[j]);
  const auto response = theory::contact_response(pair, overlap);
  const double normal_damping = scene_.contact.normal_damping_ratio;
  double normal = response.normal_force;
  if (normal_damping > 0.0) {
    const double effective_mass = mass_[i] * mass_[j] / (mass_[i] + mass_[j]);
    normal -= 2 * normal_damping * std::sqrt(effective_mass * response.normal_stiffness) * dot(v[j] - v[i], n);
  }
  Vec3 force = normal * n;
  if constexpr (Model::tangential) {
    // Contact point at distance R - delta/2 from each centre, so a rigid rotation of the pair
    // makes no slip.
    const Vec3 relative = v[j] - v[i] - cross((radius[i] - 0.5 * overlap) * w[i] + (radius[j] - 0.5 * overlap) * w[j], n);
    const Vec3 slip_velocity = relative - dot(relative, n) * n;
    // Rotate the stored spring into the new tangent plane, keeping its magnitude: project, then
    // scale by sqrt(|T|^2 / |T_t|^2) = (1 - u)^-1/2, u = (T.n)^2 / |T|^2 the squared angle the
    // normal turned through. u is tiny in a resolved step, and there the series to u^3 is
    // exact to rounding (next term 35/128 u^4) and keeps the division and the root off the
    // kernel's critical path.
    Vec3 spring = tangential_[q];
    const double before = norm_squared(spring);
    if (before > 0.0) {
      const double inverse_before = 1.0 / before;
      const double along = dot(spring, n);
      spring -= along * n;
      const double u = along * along * inverse_before;
      if (u < 1e-4) {
        spring *= 1.0 + u * (0.5 + u * (0.375 + u * 0.3125));
      } else {
        const double after = norm_squared(spring);
        if (after > 0.0) spring *= std::sqrt(before / after);
      }
    }
    // Incremental Mindlin: dT = -K_T(delta) du_t (force on `second`, SPEC 1).
    spring -= (response.tangential_stiffness * dt) * slip_velocity;
    if constexpr (Model::sliding) {
      const double cap = scene_.contact.friction * response.normal_force;
      const double magnitude_squared = norm_squared(spring);
      if (magnitude_squared > cap * cap) spring *= cap / std::sqrt(magnitude_squared);
    }
    tangential_[q] = spring;
    Vec3 tangential = spring;
    const double tangential_damping = scene_.contact.tangential_damping_ratio;
    if (tangential_damping > 0.0) {
      const double effective_mass = mass_[i] * mass_[j] / (mass_[i] + mass_[j]);
      tangential -= (2 * tangential_damping * std::sqrt(effective_mass * response.tangential_stiffness)) * slip_velocity;
    }
    force += tangential;
    // Both spheres feel (R - delta/2) c with c = -n x T.
    const Vec3 lever = -cross(n, tangential);
    out.torque_on_first = (radius[i] - 0.5 * overlap) * lever;
    out.torque_on_second = (radius[j] - 0.5 * overlap) * lever;
  }
  out.force = force;
  out.overlap_ratio = overlap / reach;
  pair_force_[q] = force;
  pair_normal_[q] = response.normal_force;
  pair_overlap_[q] = overlap;
  return true;
}

template <class Model>
void Engine<Model>::compute_forces(double dt) {
  rebuild(false);
  const double max_ratio = options_.threads == 1 ? sum_forces_in_pair_order(dt) : compute_pair_forces(dt);
  max_overlap_ratio_ = max_ratio;
  if (options_.threads > 1) accumulate();
  ++force_evaluations_;
  const auto& radius = scene_.particles.radius;
  if (max_ratio > options_.overlap_limit_fraction) {
    for (std::size_t q = 0; q < pairs_.size(); ++q) {
      if (pair_overlap_[q] / (radius[pairs_.first[q]] + radius[pairs_.second[q]]) == max_ratio) {
        throw BlowUp("overlap of contact (" + std::to_string(scene_.particles.id[pairs_.first[q]]) + ", " +
                     std::to_string(scene_.particles.id[pairs_.second[q]]) + ") is " + format_number(max_ratio) +
                     " of R_i + R_j, above the limit " + format_number(options_.overlap_limit_fraction));
      }
    }
  }
}

// One thread: each pair adds its force to both particles as it goes. Pairs are sorted by
// `first` and first < second, so particle i receives every contribution as `second` (in pair
// order) before its own pairs as `first` (in pair order): the order accumulate() uses, so one
// and many threads give the same bits. Apart pairs add nothing (adding zeros changes no bit).
template <class Model>
double Engine<Model>::sum_forces_in_pair_order(double dt) {
  const std::size_t n = scene_.particles.size();
  std::fill(force_.begin(), force_.end(), Vec3{});
  if constexpr (Model::tangential) std::fill(torque_.begin(), torque_.end(), Vec3{});
  bool finite = true;
  double max_ratio = 0.0;
  PairContribution c;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 f = force_[i], t = torque_[i];
    for (std::uint32_t q = pairs_.first_offset[i]; q < pairs_.first_offset[i + 1]; ++q) {
      if (!interact(q, dt, c)) continue;
      max_ratio = std::max(max_ratio, c.overlap_ratio);
      const std::uint32_t j = pairs_.second[q];
      f -= c.force;
      force_[j] += c.force;
      if constexpr (Model::tangential) {
        t += c.torque_on_first;
        torque_[j] += c.torque_on_second;
      }
    }
    force_[i] = f;
    if constexpr (Model::tangential) torque_[i] = t;
    finite = finite && std::isfinite(f.x) && std::isfinite(f.y) && std::isfinite(f.z);
  }
  if (!finite) throw_not_finite();
  return max_ratio;
}

// Several threads: each pair writes its force once in pair order and once in the slot order of
// its `second` particle; accumulate() then sums per particle.
template <class Model>
double Engine<Model>::compute_pair_forces(double dt) {
  const auto pair_count = static_cast<std::int64_t>(pairs_.size());
  double max_ratio = 0.0;
#pragma omp parallel for schedule(static) num_threads(options_.threads) reduction(max : max_ratio)
  for (std::int64_t q = 0; q < pair_count; ++q) {
    PairContribution c;
    const std::uint32_t slot = pairs_.second_slot[q];
    if (interact(static_cast<std::size_t>(q), dt, c)) {
      max_ratio = std::max(max_ratio, c.overlap_ratio);
      pair_force_by_second_[slot] = c.force;
      if constexpr (Model::tangential) {
        torque_on_first_[q] = c.torque_on_first;
        torque_on_second_[slot] = c.torque_on_second;
      }
    } else {
      pair_force_by_second_[slot] = {};
      if constexpr (Model::tangential) {
        torque_on_first_[q] = {};
        torque_on_second_[slot] = {};
      }
    }
  }
  return max_ratio;
}

template <class Model>
void Engine<Model>::accumulate() {
  const auto n = static_cast<std::int64_t>(scene_.particles.size());
  bool finite = true;
#pragma omp parallel for schedule(static) num_threads(options_.threads) reduction(&& : finite)
  for (std::int64_t i = 0; i < n; ++i) {
    Vec3 f{}, t{};
    for (std::uint32_t k = pairs_.second_offset[i]; k < pairs_.second_offset[i + 1]; ++k) {
      f += pair_force_by_second_[k];
      if constexpr (Model::tangential) t += torque_on_second_[k];
    }
    for (std::uint32_t q = pairs_.first_offset[i]; q < pairs_.first_offset[i + 1]; ++q) {
      f -= pair_force_[q];
      if constexpr (Model::tangential) t += torque_on_first_[q];
    }
    force_[i] = f;
    if constexpr (Model::tangential) torque_[i] = t;
    finite = finite && std::isfinite(f.x) && std::isfinite(f.y) && std::isfinite(f.z);
  }
  if (!finite) throw_not_finite();
}

template <class Model>
void Engine<Model>::throw_not_finite() const {
  for (std::size_t i = 0; i < force_.size(); ++i) {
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

}  // namespace detail

template <class Model>
void Engine<Model>::step(double dt) {
  auto& p = scene_.particles;
  const auto n = static_cast<std::int64_t>(p.size());
  const double half = 0.5 * dt;
  const double alpha = scene_.contact.local_damping;
  auto kick = [&](std::int64_t i) {
    if (alpha > 0.0) {
      p.velocity[i] += (half * inverse_mass_[i]) * detail::locally_damped(force_[i], p.velocity[i], alpha);
      if constexpr (Model::tangential) {
        p.angular_velocity[i] += (half * inverse_inertia_[i]) * detail::locally_damped(torque_[i], p.angular_velocity[i], alpha);
      }
    } else {
      p.velocity[i] += (half * inverse_mass_[i]) * force_[i];
      if constexpr (Model::tangential) p.angular_velocity[i] += (half * inverse_inertia_[i]) * torque_[i];
    }
  };
  // Runaway test: a step longer than the limit fraction of the radius (a NaN fails it too).
  const double limit_squared = options_.runaway_step_fraction * options_.runaway_step_fraction;
  bool runaway = false;
#pragma omp parallel for schedule(static) num_threads(options_.threads) reduction(|| : runaway)
  for (std::int64_t i = 0; i < n; ++i) {
    kick(i);
    const Vec3 move = dt * p.velocity[i];
    p.position[i] += move;
    runaway = runaway || !(norm_squared(move) <= limit_squared * p.radius[i] * p.radius[i]);
    if constexpr (Model::tangential) rotation_[i] += dt * p.angular_velocity[i];
  }
  if (runaway) throw_runaway(dt);
  compute_forces(dt);
#pragma omp parallel for schedule(static) num_threads(options_.threads)
  for (std::int64_t i = 0; i < n; ++i) kick(i);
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
void Engine<Model>::deform(const Mat3& gradient) {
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
      tangential_[q] -= theory::tangential_stiffness(pair, pair_overlap_[q]) * slip;
      if constexpr (Model::sliding) {
        const double cap = scene_.contact.friction * pair_normal_[q];
        const double magnitude = norm(tangential_[q]);
        if (magnitude > cap) tangential_[q] *= magnitude > 0.0 ? cap / magnitude : 0.0;
      }
    }
  }
  const Mat3 map = Mat3::identity() + gradient;
  for (auto& position : p.position) position = map * position;
  scene_.cell.deform(gradient);
  pairs_.update_shifts(scene_.cell);
  pairs_dirty_ = true;
  compute_forces(0.0);
}

template <class Model>
void Engine<Model>::zero_velocities() {
  for (auto& v : scene_.particles.velocity) v = {};
  for (auto& w : scene_.particles.angular_velocity) w = {};
}

template <class Model>
Mat3 Engine<Model>::contact_stress() const {
  Mat3 sum;
  const auto& x = scene_.particles.position;
  for (std::size_t q = 0; q < pairs_.size(); ++q) {
    if (pair_overlap_[q] <= 0.0) continue;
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
  for (const auto& f : force_) largest = std::max(largest, norm(f));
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
  Scene copy = scene_;
  copy.history.clear();
  if constexpr (Model::tangential) {
    for (std::size_t q = 0; q < pairs_.size(); ++q) {
      if (pair_overlap_[q] > 0.0) copy.history.push_back({pairs_.first[q], pairs_.second[q], tangential_[q]});
    }
  }
  return copy;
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
