#include "granmod/theory/prediction.hpp"

#include <cmath>
#include <numbers>

#include "granmod/base/errors.hpp"
#include "granmod/theory/hertz_mindlin.hpp"

namespace granmod::theory {

PackingState::PackingState(double coordination, double solid_fraction, double rattler_fraction, CoordinationCount count)
    : coordination_(coordination), solid_fraction_(solid_fraction), rattler_fraction_(rattler_fraction), count_(count) {
  require_positive("coordination number Z", coordination);
  require_in_open_interval("solid fraction phi", solid_fraction, 0.0, 1.0, "(0, 1)");
  require_finite("rattler fraction x0", rattler_fraction);
  if (!(rattler_fraction >= 0.0 && rattler_fraction < 1.0)) {
    throw InvalidArgument("rattler fraction x0 must be in [0, 1), got " + format_number(rattler_fraction));
  }
}

PackingState PackingState::counting_every_particle(double coordination, double solid_fraction) {
  return PackingState(coordination, solid_fraction, 0.0, CoordinationCount::every_particle);
}

PackingState PackingState::excluding_rattlers(double coordination, double solid_fraction, double rattler_fraction) {
  return PackingState(coordination, solid_fraction, rattler_fraction, CoordinationCount::without_rattlers);
}

double mean_normal_force(const PackingState& packing, double diameter, double pressure) {
  require_positive("diameter (m)", diameter);
  require_positive("pressure p0 (Pa)", pressure);
  return std::numbers::pi * diameter * diameter * pressure /
         (packing.coordination() * packing.contact_solid_fraction());
}

namespace {

// Unequal spheres (size_moments.hpp): every modulus, and the scale the normalised ones divide
// by, times s; the contact means over the distribution's contacts, with one force law at all
// of them: <K_N> = (6 E*^2 P)^(1/3) <R*^(1/3)> is Hertz's at the mean force for the radius
// <R*^(1/3)>^3. `factor` is the force law's <f^(1/3)>.
void with_unequal_sizes(const ContactSizeMoments& sizes, const PredictionRequest& request, double factor,
                        Prediction& result) {
  const double s = sizes.size_factor();
  result.size_factor = s;
  for (auto* moduli : {&result.average_strain, &result.fluctuation}) {
    moduli->bulk *= s;
    moduli->shear *= s;
  }
  result.modulus_scale *= s;
  result.mean_normal_force = sizes.mean_normal_force(request.packing.coordination(),
                                                     request.packing.contact_solid_fraction(), request.pressure);
  auto pair = identical_spheres(request.material);
  pair.effective_radius = std::pow(sizes.mean_cbrt_reduced_radius, 3);
  const double overlap = overlap_for_normal_force(pair, result.mean_normal_force);
  result.normal_stiffness = factor * normal_stiffness(pair, overlap);
  result.tangential_stiffness = factor * tangential_stiffness(pair, overlap);
}

}  // namespace

Prediction predict(const PredictionRequest& request) {
  const Material& material = request.material;
  const PackingState& packing = request.packing;
  const double diameter = material.diameter();
  const double z = packing.coordination();
  const double phi = packing.contact_solid_fraction();

  Prediction result{};
  result.mean_normal_force = mean_normal_force(packing, diameter, request.pressure);
  // <K> = s K(Pbar): K ~ delta^(1/2) ~ P^(1/3) (SPEC 3).
  const auto pair = identical_spheres(material);
  const double mean_overlap = overlap_for_normal_force(pair, result.mean_normal_force);
  const double factor =
      ForceAverage::from_factor(request.forces.name, request.forces.stiffness_factor).stiffness_factor;
  result.normal_stiffness = factor * normal_stiffness(pair, mean_overlap);
  result.tangential_stiffness = factor * tangential_stiffness(pair, mean_overlap);

  result.average_strain = average_strain_moduli(z, phi, diameter, result.normal_stiffness, result.tangential_stiffness);
  FluctuationModuli fluctuation =
      pair_fluctuation_moduli(z, phi, diameter, result.normal_stiffness, result.tangential_stiffness,
                              request.bulk_bracket, request.extrapolation);
  result.fluctuation = fluctuation.moduli;
  result.warnings = std::move(fluctuation.warnings);

  const double scale = phi * result.normal_stiffness / (std::numbers::pi * diameter);
  result.modulus_scale = scale;
  result.normalised.average_strain = {result.average_strain.bulk / scale, result.average_strain.shear / scale};
  result.normalised.fluctuation = {result.fluctuation.bulk / scale, result.fluctuation.shear / scale};
  result.normalised.fluctuation_over_average_strain = {result.fluctuation.bulk / result.average_strain.bulk,
                                                       result.fluctuation.shear / result.average_strain.shear};
  result.size_factor = 1.0;
  if (request.sizes) with_unequal_sizes(*request.sizes, request, factor, result);
  return result;
}

}  // namespace granmod::theory
