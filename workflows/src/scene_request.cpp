#include "granmod/workflows/scene_request.hpp"

#include "granmod/base/errors.hpp"
#include "granmod/dem/materials.hpp"
#include "granmod/dem/sizes.hpp"

namespace granmod::workflows {
namespace {

using namespace granmod::dem;

GrainMaterial material_of(const SceneRequest& r) {
  const auto preset = material_preset(r.material);
  if (!preset) throw PreparationOptionError("material", "must be one of " + material_preset_names(), r.material);
  GrainMaterial material = preset->material;
  const double shear = r.shear_modulus.value_or(material.elastic.shear_modulus());
  const double poisson = r.poisson.value_or(material.elastic.poisson_ratio());
  if (!(shear > 0 && shear <= 1e13)) {
    throw PreparationOptionError("shear_modulus", "must be in (0, 1e13] Pa", format_number(shear));
  }
  if (!(poisson > -1 && poisson < 0.5)) {
    throw PreparationOptionError("poisson", "must be in (-1, 0.5)", format_number(poisson));
  }
  material.elastic = theory::Material(shear, poisson, material.elastic.diameter());
  material.density = r.density.value_or(material.density);
  if (!(material.density > 0 && material.density <= 1e5)) {
    throw PreparationOptionError("density", "must be in (0, 1e5] kg/m^3", format_number(material.density));
  }
  return material;
}

// A size field given where the kind does not use it is refused, not ignored.
void set_field(const char* name, const std::optional<double>& value, bool used, const char* kinds, double& field) {
  if (!value) return;
  if (!used) throw PreparationOptionError(name, std::string("only with sizes ") + kinds, format_number(*value));
  field = *value;
}

}  // namespace

void apply_scene_request(const SceneRequest& r, PreparationOptions& options, bool particles_given) {
  options.material = material_of(r);
  const std::string kind_name = r.radii && r.sizes == "identical" ? "file" : r.sizes;
  const auto kind = kind_name == "file"     ? std::optional(SizeKind::listed)
                    : kind_name == "listed" ? std::nullopt
                                            : size_kind_named(kind_name);
  if (!kind) throw PreparationOptionError("sizes", "must be identical, two, uniform, lognormal or file", r.sizes);
  SizeDistribution& sizes = options.sizes;
  sizes.kind = *kind;
  const bool listed = sizes.kind == SizeKind::listed, two = sizes.kind == SizeKind::two;
  const bool spread = sizes.kind == SizeKind::uniform || sizes.kind == SizeKind::lognormal;
  set_field("diameter", r.diameter, !listed, "other than file (the radii set the sizes)", sizes.mean_diameter);
  set_field("size_ratio", r.size_ratio, two, "two", sizes.size_ratio);
  set_field("large_fraction", r.large_fraction, two, "two", sizes.large_fraction);
  set_field("size_width", r.size_width, spread, "uniform or lognormal", sizes.width);
  set_field("size_truncation", r.size_truncation, sizes.kind == SizeKind::lognormal, "lognormal", sizes.truncation);
  if (!listed) {
    if (r.radii)
      throw PreparationOptionError("radii", "only with sizes file", std::to_string(r.radii->size()) + " radii");
    return;
  }
  if (!r.radii) throw PreparationOptionError("sizes", "file needs the radii", "none");
  sizes.listed_radii = *r.radii;
  if (!particles_given) options.particles = sizes.listed_radii.size();
  if (options.particles != sizes.listed_radii.size()) {
    throw PreparationOptionError("n",
                                 "must equal the count of radii (" + std::to_string(sizes.listed_radii.size()) + ")",
                                 std::to_string(options.particles));
  }
}

RequestedSizes requested_sizes(const SceneRequest& request) {
  PreparationOptions options;
  apply_scene_request(request, options, false);
  RequestedSizes out{options.sizes, std::nullopt};
  const std::size_t count = out.distribution.kind == SizeKind::listed ? out.distribution.listed_radii.size() : 1;
  if (const auto error = size_field_error(out.distribution, count)) {
    throw PreparationOptionError(error->field, error->requirement, error->value);
  }
  if (out.distribution.kind != SizeKind::identical) {
    out.moments = theory::contact_size_moments(size_classes(out.distribution));
  }
  return out;
}

}  // namespace granmod::workflows
