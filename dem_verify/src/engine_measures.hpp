#pragma once
// Part of Engine<Model>'s implementation (engine_impl.hpp gathers the parts over engine_core.hpp):
// the state as a scene (snapshot) and the time step; the measures are free functions
// (granmod/dem/state_measures.hpp).
#include "engine_core.hpp"

namespace granmod::dem {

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
