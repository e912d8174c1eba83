#include "preparation_checkpoint.hpp"

#include <bit>
#include <cstring>
#include <numeric>
#include <string_view>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/base/fnv1a.hpp"

namespace granmod::dem {
namespace {

constexpr std::string_view checkpoint_magic = "granmod preparation checkpoint";
constexpr std::uint32_t checkpoint_version = 4;  // 4: the sizes

// What the run's bits depend on, by name; threads are not among them (engine.hpp).
struct OptionValue {
  const char* name;
  double value;
};
std::vector<OptionValue> recorded_options(const PreparationOptions& o) {
  return {{"particles", static_cast<double>(o.particles)},
          {"p0 (Pa)", o.pressure},
          {"mu_prep", o.preparation_friction},
          {"initial solid fraction", o.initial_solid_fraction},
          {"seed", static_cast<double>(o.seed)},
          {"grain shear modulus (Pa)", o.material.elastic.shear_modulus()},
          {"grain Poisson ratio", o.material.elastic.poisson_ratio()},
          {"grain density (kg/m^3)", o.material.density},
          {"size distribution", static_cast<double>(o.sizes.kind)},
          {"mean diameter (m)", o.sizes.mean_diameter},
          {"size ratio", o.sizes.size_ratio},
          {"large fraction", o.sizes.large_fraction},
          {"size width", o.sizes.width},
          {"size truncation", o.sizes.truncation},
          {"listed radii's sum (m)", std::accumulate(o.sizes.listed_radii.begin(), o.sizes.listed_radii.end(), 0.0)},
          {"pressure tolerance", o.tolerances.pressure},
          {"deviatoric tolerance", o.tolerances.deviatoric},
          {"unbalanced tolerance", o.tolerances.unbalanced},
          {"max steps", static_cast<double>(o.max_steps)},
          {"FIRE max step fraction", o.fire_max_step_fraction},
          {"max servo iterations", static_cast<double>(o.max_servo_iterations)},
          {"stress-controlled stretch", static_cast<double>(o.stress_controlled_stretch)}};
}

}  // namespace

void write_checkpoint_header(StateWriter& state, const PreparationOptions& options) {
  state.text(checkpoint_magic);
  state.value(checkpoint_version);
  state.text(__VERSION__);  // the compiler: the bits are this build's
  for (const auto& option : recorded_options(options)) state.value(option.value);
}

std::string sealed(const StateWriter& state) {
  std::string bytes = state.bytes();
  const std::uint64_t hash = fnv1a(bytes);
  bytes.append(reinterpret_cast<const char*>(&hash), sizeof hash);
  return bytes;
}

StateReader open_checkpoint(const std::string& bytes, const std::string& source, const PreparationOptions& options) {
  const std::string_view all(bytes);
  std::uint64_t hash = 0;
  if (all.size() < sizeof hash) throw InvalidArgument(source + ": is empty or not a granmod preparation checkpoint");
  std::memcpy(&hash, all.data() + all.size() - sizeof hash, sizeof hash);
  const std::string_view body = all.substr(0, all.size() - sizeof hash);
  if (fnv1a(body) != hash) throw InvalidArgument(source + ": is damaged or not a granmod preparation checkpoint");
  StateReader state(body, source);
  if (state.text() != checkpoint_magic || state.value<std::uint32_t>() != checkpoint_version) {
    throw InvalidArgument(source + ": is not a checkpoint of this version of granmod");
  }
  if (state.text() != __VERSION__) throw InvalidArgument(source + ": was written by another build of granmod");
  for (const auto& option : recorded_options(options)) {
    const double stored = state.value<double>();
    if (std::bit_cast<std::uint64_t>(stored) != std::bit_cast<std::uint64_t>(option.value)) {
      throw InvalidArgument(source + ": was made with " + option.name + " " + format_number(stored) + ", not " +
                            format_number(option.value));
    }
  }
  return state;
}

}  // namespace granmod::dem
