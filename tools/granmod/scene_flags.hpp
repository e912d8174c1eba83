#pragma once
// The scene's grains on the command line (issue 43): the material (a preset, or its constants)
// and the sizes, for `pack` and `sweep`. Defaults are the paper's glass spheres of 0.2 mm.
#include <string>
#include <vector>

#include "commands.hpp"
#include "granmod/dem/preparation_options.hpp"
#include "granmod/workflows/scene_request.hpp"

namespace granmod::cli {

struct SceneArguments {
  std::string material = "glass";
  std::string shear_modulus;  // empty: the preset's
  std::string poisson;
  std::string density;
  std::string sizes = "identical";
  std::string diameter;  // empty: the default 2e-4 m
  std::string size_ratio;
  std::string large_fraction;
  std::string size_width;
  std::string size_truncation;
  std::string radii;  // a file of radii
  bool operator==(const SceneArguments&) const = default;
};

/// The flags that were given, as arguments that give them again (the --radii file's path made
/// absolute): what an array task of `sweep --submit` passes on.
std::vector<std::string> scene_flag_arguments(const SceneArguments& arguments);

/// --material, --shear-modulus, --poisson, --density, --sizes, --diameter, --size-ratio,
/// --large-fraction, --size-width, --size-truncation, --radii.
void add_scene_flags(Command& command, SceneArguments& arguments);
/// The sizes alone: --sizes, --size-ratio, --large-fraction, --size-width, --size-truncation,
/// --radii (predict's, which has its own --diameter).
void add_size_flags(Command& command, SceneArguments& arguments);

/// The sizes those flags ask for, `diameter` (m) their number mean (unused with --radii), with
/// their moments for the closed form. Throws UsageError naming the flag.
workflows::RequestedSizes requested_sizes(const SceneArguments& arguments, double diameter);

/// The grains and sizes the flags ask for, set on `options` (material and sizes; the count too
/// when --radii gives it and `particles_given` is false). Throws UsageError naming the flag for
/// a value that cannot be read or a flag that does not go with --sizes; the ranges are checked
/// with the rest of the preparation (validate_preparation).
void apply_scene_flags(const SceneArguments& arguments, dem::PreparationOptions& options, bool particles_given);

}  // namespace granmod::cli
