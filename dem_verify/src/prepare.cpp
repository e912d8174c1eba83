// The preparation's entry (prepare.hpp): the options checked, the course its friction calls for
// (frictionless_course.cpp, frictional_course.cpp over preparation_context.hpp), the stages'
// names and a checkpoint's check.
#include "granmod/dem/prepare.hpp"

#include <cmath>
#include <numbers>

#include "granmod/base/errors.hpp"
#include "granmod/theory/force_average.hpp"
#include "granmod/theory/hertz_mindlin.hpp"
#include "granmod/theory/prediction.hpp"
#include "preparation_checkpoint.hpp"
#include "preparation_context.hpp"
#include "preparation_course.hpp"

namespace granmod::dem {

// The contact time scale sqrt(m* / K_N) (m* = m/2 for identical spheres) of a Z = 6,
// phi = 0.64 packing at p0 with uniform forces (SPEC 3), of the smallest spheres: FIRE's time
// step before there are contacts to take it from.
double preparation_time_scale(const PreparationOptions& options) {
  const double diameter = smallest_diameter(sizes_in_use(options));
  const theory::Material& elastic = options.material.elastic;
  const theory::Material material(elastic.shear_modulus(), elastic.poisson_ratio(), diameter);
  const auto packing = theory::PackingState::counting_every_particle(6.0, 0.64);
  const auto pair = theory::identical_spheres(material);
  const double mean_force = theory::mean_normal_force(packing, material.diameter(), options.pressure);
  const double stiffness = theory::ForceAverage::uniform().stiffness_factor *
                           theory::normal_stiffness(pair, theory::overlap_for_normal_force(pair, mean_force));
  const double mass = options.material.density * 4.0 / 3.0 * std::numbers::pi * std::pow(diameter / 2, 3);
  return std::sqrt(0.5 * mass / stiffness);
}

const char* to_string(PreparationStage stage) {
  switch (stage) {
    case PreparationStage::compress:
      return "compress";
    case PreparationStage::above_p0:
      return "above_p0";
    case PreparationStage::stress:
      return "stress";
    case PreparationStage::servo:
      break;
  }
  return "servo";
}

std::uint64_t check_checkpoint(const std::string& state, const std::string& source, const PreparationOptions& options) {
  StateReader reader = open_checkpoint(state, source, options);
  return Course::read(reader).step();
}

PreparationResult prepare_packing(const PreparationOptions& options,
                                  const std::function<void(const PreparationProgress&)>& progress,
                                  const PreparationCheckpoints& checkpoints) {
  validate_preparation_options(options);
  if (options.start && (checkpoints.save || !checkpoints.resume_from.empty())) {
    throw InvalidArgument("a preparation from a packing takes no checkpoints");
  }
  return law_for_friction(options.preparation_friction) == ContactLaw::frictionless_hertz
             ? prepare_frictionless(options, progress, checkpoints)
             : prepare_frictional(options, progress, checkpoints);
}

}  // namespace granmod::dem
