#pragma once
// Part of Engine<Model>'s implementation (engine_impl.hpp gathers the parts over engine_core.hpp):
// the measures of a state (stress, balance, energies, contacts, time step).
#include "engine_core.hpp"

namespace granmod::dem {

// Every pair, with no test: a pair apart holds a zero force (for_each_contact), and adding its
// +-0 terms changes no bit of a sum that starts at +0 (round to nearest never makes such a sum
// -0), so this is the sum over the contacts in pair order, without a branch that the mix of
// contacts and gaps in the list mispredicts.
template <class Model>
Mat3 Engine<Model>::contact_stress() const {
  Mat3 sum;
  const auto& x = scene_.particles.position;
  for (std::size_t q = 0; q < store_.pairs.size(); ++q) {
    const Vec3 r = x[store_.pairs.second[q]] - x[store_.pairs.first[q]] + store_.pairs.shift[q];
    sum = sum + outer(store_.force[q], r);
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
  for (std::size_t q = 0; q < store_.pairs.size(); ++q) {
    if (store_.overlap[q] > 0.0) {
      total += store_.normal[q];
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
  for (std::size_t q = 0; q < store_.pairs.size(); ++q) {
    if (store_.overlap[q] <= 0.0) continue;
    const auto pair = theory::with_radii(material_pair_, radius[store_.pairs.first[q]], radius[store_.pairs.second[q]]);
    energy += theory::normal_elastic_energy(pair, store_.overlap[q]);
    if constexpr (Model::tangential) {
      energy += theory::tangential_elastic_energy(pair, store_.overlap[q], norm_squared(store_.tangential[q]));
    }
  }
  return energy;
}

template <class Model>
double Engine<Model>::normal_spring_energy() const {
  // A listed pair out of contact carries P = 0 and a negative overlap: max, not a branch that
  // the listed pairs, about half of them touching, would mispredict.
  double energy = 0.0;
  for (std::size_t q = 0; q < store_.pairs.size(); ++q) energy += store_.normal[q] * std::max(store_.overlap[q], 0.0);
  return 0.4 * energy;  // U = (2/5) k delta^(5/2) = (2/5) P delta (SPEC 1)
}

template <class Model>
std::size_t Engine<Model>::contact_count() const {
  return static_cast<std::size_t>(
      std::count_if(store_.overlap.begin(), store_.overlap.end(), [](double o) { return o > 0.0; }));
}

template <class Model>
std::vector<ContactRecord> Engine<Model>::contacts() const {
  std::vector<ContactRecord> records;
  const auto& x = scene_.particles.position;
  for (std::size_t q = 0; q < store_.pairs.size(); ++q) {
    if (store_.overlap[q] <= 0.0) continue;
    ContactRecord record{store_.pairs.first[q],
                         store_.pairs.second[q],
                         x[store_.pairs.second[q]] - x[store_.pairs.first[q]] + store_.pairs.shift[q],
                         store_.overlap[q],
                         store_.normal[q],
                         store_.force[q],
                         {}};
    if constexpr (Model::tangential) record.tangential_force = store_.tangential[q];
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
    for (std::size_t q = 0; q < store_.pairs.size(); ++q) {
      if (store_.overlap[q] > 0.0)
        into.history.push_back({store_.pairs.first[q], store_.pairs.second[q], store_.tangential[q]});
    }
  }
}

template <class Model>
double Engine<Model>::critical_time_step() const {
  double smallest = INFINITY;
  const auto& radius = scene_.particles.radius;
  for (std::size_t q = 0; q < store_.pairs.size(); ++q) {
    if (store_.overlap[q] <= 0.0) continue;
    const std::uint32_t i = store_.pairs.first[q], j = store_.pairs.second[q];
    const auto pair = theory::with_radii(material_pair_, radius[i], radius[j]);
    const double m = mass_[i] * mass_[j] / (mass_[i] + mass_[j]);
    smallest = std::min(smallest, std::sqrt(m / theory::normal_stiffness(pair, store_.overlap[q])));
  }
  return smallest;
}

}  // namespace granmod::dem
