#pragma once
// The measures of an engine's state (SPEC 5) as free functions over what it shows (its scene,
// contact store, forces and masses): stress, balance, energies, contacts, solid fraction.
// measure.hpp gathers them into a Measurement.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "granmod/dem/engine.hpp"

namespace granmod::dem {

/// (1/V) sum f (x) l over the pairs, compression positive, Pa. Every pair, with no test: a pair
/// apart holds a zero force (for_each_contact), and adding its +-0 terms changes no bit of a sum
/// that starts at +0 (round to nearest never makes such a sum -0), so this is the sum over the
/// contacts in pair order, without a branch that the mix of contacts and gaps mispredicts.
template <class Model>
Mat3 contact_stress(const Engine<Model>& engine) {
  const ContactStore& store = engine.contact_store();
  Mat3 sum;
  const auto& x = engine.scene().particles.position;
  for (std::size_t q = 0; q < store.pairs.size(); ++q) {
    const Vec3 r = x[store.pairs.second[q]] - x[store.pairs.first[q]] + store.pairs.shift[q];
    sum = sum + outer(store.force[q], r);
  }
  return (1.0 / engine.scene().cell.volume()) * sum;
}

/// (1/V) sum m v (x) v, Pa.
template <class Model>
Mat3 kinetic_stress(const Engine<Model>& engine) {
  const std::vector<double>& mass = engine.masses();
  Mat3 sum;
  const auto& v = engine.scene().particles.velocity;
  for (std::size_t i = 0; i < v.size(); ++i) sum = sum + mass[i] * outer(v[i], v[i]);
  return (1.0 / engine.scene().cell.volume()) * sum;
}

/// The largest net force on a particle and the mean normal force over the contacts.
template <class Model>
BalanceMeasures balance(const Engine<Model>& engine) {
  const ContactStore& store = engine.contact_store();
  double largest = 0.0;
  for (const auto& f : engine.forces()) largest = std::max(largest, norm(f));
  double total = 0.0;
  std::size_t count = 0;
  for (std::size_t q = 0; q < store.pairs.size(); ++q) {
    if (store.overlap[q] > 0.0) {
      total += store.normal[q];
      ++count;
    }
  }
  return {largest, count ? total / static_cast<double>(count) : 0.0};
}

/// Translational + rotational, J.
template <class Model>
double kinetic_energy(const Engine<Model>& engine) {
  const std::vector<double>& mass = engine.masses();
  const auto& p = engine.scene().particles;
  double energy = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    energy += 0.5 * mass[i] * norm_squared(p.velocity[i]);
    if constexpr (Model::tangential) energy += 0.5 / engine.inverse_inertia()[i] * norm_squared(p.angular_velocity[i]);
  }
  return energy;
}

/// Hertz + tangential springs, J.
template <class Model>
double elastic_energy(const Engine<Model>& engine) {
  const ContactStore& store = engine.contact_store();
  double energy = 0.0;
  const auto& radius = engine.scene().particles.radius;
  for (std::size_t q = 0; q < store.pairs.size(); ++q) {
    if (store.overlap[q] <= 0.0) continue;
    const auto pair =
        theory::with_radii(engine.material_pair(), radius[store.pairs.first[q]], radius[store.pairs.second[q]]);
    energy += theory::normal_elastic_energy(pair, store.overlap[q]);
    if constexpr (Model::tangential) {
      energy += theory::tangential_elastic_energy(pair, store.overlap[q], norm_squared(store.tangential[q]));
    }
  }
  return energy;
}

/// The normal springs' Hertz energy from the last force evaluation's elastic forces and
/// overlaps, 2/5 P delta summed (J): elastic_energy's normal part without a square root.
template <class Model>
double normal_spring_energy(const Engine<Model>& engine) {
  const ContactStore& store = engine.contact_store();
  // A listed pair out of contact carries P = 0 and a negative overlap: max, not a branch that
  // the listed pairs, about half of them touching, would mispredict.
  double energy = 0.0;
  for (std::size_t q = 0; q < store.pairs.size(); ++q) energy += store.normal[q] * std::max(store.overlap[q], 0.0);
  return 0.4 * energy;  // U = (2/5) k delta^(5/2) = (2/5) P delta (SPEC 1)
}

/// Pairs in contact.
template <class Model>
std::size_t contact_count(const Engine<Model>& engine) {
  const ContactStore& store = engine.contact_store();
  return static_cast<std::size_t>(
      std::count_if(store.overlap.begin(), store.overlap.end(), [](double o) { return o > 0.0; }));
}

/// The pairs in contact as records, in pair order.
template <class Model>
std::vector<ContactRecord> contacts(const Engine<Model>& engine) {
  const ContactStore& store = engine.contact_store();
  std::vector<ContactRecord> records;
  const auto& x = engine.scene().particles.position;
  for (std::size_t q = 0; q < store.pairs.size(); ++q) {
    if (store.overlap[q] <= 0.0) continue;
    ContactRecord record{store.pairs.first[q],
                         store.pairs.second[q],
                         x[store.pairs.second[q]] - x[store.pairs.first[q]] + store.pairs.shift[q],
                         store.overlap[q],
                         store.normal[q],
                         store.force[q],
                         {}};
    if constexpr (Model::tangential) record.tangential_force = store.tangential[q];
    records.push_back(record);
  }
  return records;
}

/// The spheres' volume over the cell's.
template <class Model>
double solid_fraction(const Engine<Model>& engine) {
  double volume = 0.0;
  for (double r : engine.scene().particles.radius) volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  return volume / engine.scene().cell.volume();
}

}  // namespace granmod::dem
