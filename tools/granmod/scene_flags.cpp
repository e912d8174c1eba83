#include "scene_flags.hpp"

#include <filesystem>
#include <sstream>
#include <tuple>

#include "cli_support.hpp"
#include "granmod/dem/materials.hpp"
#include "granmod/workflows/preparation_flags.hpp"
#include "granmod/workflows/scene_request.hpp"

namespace granmod::cli {
namespace {

using namespace granmod::dem;

// One radius (m) per line, the first field of the line; '#' starts a comment. Errors name
// FILE:LINE.
std::vector<double> read_radii(const std::string& path) {
  const std::string text = read_input_file(path, "--radii: ");
  std::vector<double> radii;
  std::istringstream lines(text);
  std::string line;
  for (std::size_t number = 1; std::getline(lines, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    std::string field;
    if (!(fields >> field)) continue;
    const std::string where = "--radii: " + path + ":" + std::to_string(number);
    const double radius = parse_number(where, field);
    if (!(radius >= smallest_radius && radius <= largest_radius)) {
      throw UsageError(where + ": a radius must be in [" + format_number(smallest_radius) + ", " +
                       format_number(largest_radius) + "] m, got " + field);
    }
    radii.push_back(radius);
  }
  if (radii.empty()) throw UsageError("--radii: " + path + ": no radii (one per line, in m)");
  return radii;
}

std::optional<double> number_or_none(const std::string& flag, const std::string& text) {
  if (text.empty()) return std::nullopt;
  return parse_number(flag, text);
}

}  // namespace

std::vector<std::string> scene_flag_arguments(const SceneArguments& a) {
  std::vector<std::string> arguments;
  const SceneArguments defaults;
  for (const auto& [flag, text, fallback] : {std::tuple{"--material", &a.material, &defaults.material},
                                             {"--shear-modulus", &a.shear_modulus, &defaults.shear_modulus},
                                             {"--poisson", &a.poisson, &defaults.poisson},
                                             {"--density", &a.density, &defaults.density},
                                             {"--sizes", &a.sizes, &defaults.sizes},
                                             {"--diameter", &a.diameter, &defaults.diameter},
                                             {"--size-ratio", &a.size_ratio, &defaults.size_ratio},
                                             {"--large-fraction", &a.large_fraction, &defaults.large_fraction},
                                             {"--size-width", &a.size_width, &defaults.size_width},
                                             {"--size-truncation", &a.size_truncation, &defaults.size_truncation}}) {
    if (*text != *fallback) arguments.insert(arguments.end(), {flag, *text});
  }
  if (!a.radii.empty()) arguments.insert(arguments.end(), {"--radii", std::filesystem::absolute(a.radii).string()});
  return arguments;
}

void add_scene_flags(Command& command, SceneArguments& a) {
  const SizeDistribution defaults;
  command
      .option("--material", a.material,
              "Grain material: " + material_preset_names() +
                  " (docs/scenes.md gives their constants and sources); the three flags below override its")
      .show_default();
  command.option("--shear-modulus", a.shear_modulus, "Grain shear modulus in Pa (default: the material's)");
  command.option("--poisson", a.poisson, "Grain Poisson ratio, in (-1, 0.5) (default: the material's)");
  command.option("--density", a.density, "Grain density in kg/m^3, in (0, 1e5] (default: the material's)");
  command.option("--diameter", a.diameter,
                 "Number-mean diameter D in m (default " + format_number(defaults.mean_diameter) +
                     "; lognormal: before truncation)");
  add_size_flags(command, a);
}

void add_size_flags(Command& command, SceneArguments& a) {
  const SizeDistribution defaults;
  command
      .option("--sizes", a.sizes,
              "Sphere sizes: identical; two (--size-ratio, --large-fraction); uniform (d uniform in "
              "D (1 -+ W)); lognormal (standard deviation W D, ln d truncated at --size-truncation "
              "standard deviations); file (--radii)")
      .show_default();
  command.option("--size-ratio", a.size_ratio,
                 "two: large over small diameter, in [1, " + format_number(largest_size_ratio) + "] (default " +
                     format_number(defaults.size_ratio) + ")");
  command.option(
      "--large-fraction", a.large_fraction,
      "two: number fraction of large spheres, in [0, 1] (default " + format_number(defaults.large_fraction) + ")");
  command.option("--size-width", a.size_width,
                 "uniform: half the range over D, in [0, 1); lognormal: standard deviation over D, in (0, 1] "
                 "(default " +
                     format_number(defaults.width) + ")");
  command.option("--size-truncation", a.size_truncation,
                 "lognormal: keep ln d within this many standard deviations, in [0.5, 5] (default " +
                     format_number(defaults.truncation) + ")");
  command.option("--radii", a.radii,
                 "A file of radii in m, one per line ('#' comments): --sizes file, and --n is their count");
}

namespace {

workflows::SceneRequest scene_request(const SceneArguments& a) {
  workflows::SceneRequest request;
  request.material = a.material;
  request.shear_modulus = number_or_none("--shear-modulus", a.shear_modulus);
  request.poisson = number_or_none("--poisson", a.poisson);
  request.density = number_or_none("--density", a.density);
  request.sizes = a.sizes;
  request.diameter = number_or_none("--diameter", a.diameter);
  request.size_ratio = number_or_none("--size-ratio", a.size_ratio);
  request.large_fraction = number_or_none("--large-fraction", a.large_fraction);
  request.size_width = number_or_none("--size-width", a.size_width);
  request.size_truncation = number_or_none("--size-truncation", a.size_truncation);
  if (!a.radii.empty()) {
    if (a.sizes != "identical" && a.sizes != "file") throw UsageError("--radii: only with --sizes file");
    request.radii = read_radii(a.radii);
  }
  return request;
}

template <class Action>
auto with_scene_flags(Action&& action) {
  try {
    return action();
  } catch (const PreparationOptionError& error) {
    throw UsageError(workflows::preparation_flag(error.option) + ": " + error.requirement + ", got " + error.value);
  }
}

}  // namespace

void apply_scene_flags(const SceneArguments& a, PreparationOptions& options, bool particles_given) {
  const workflows::SceneRequest request = scene_request(a);
  with_scene_flags([&] { workflows::apply_scene_request(request, options, particles_given); });
}

workflows::RequestedSizes requested_sizes(const SceneArguments& a, double diameter) {
  workflows::SceneRequest request = scene_request(a);
  if (!request.radii && request.sizes != "file") request.diameter = diameter;
  return with_scene_flags([&] { return workflows::requested_sizes(request); });
}

}  // namespace granmod::cli
