#include "granmod/workflows/refit_file.hpp"

#include <fstream>

#include "granmod/base/errors.hpp"
#include "granmod/io/read_file.hpp"

namespace granmod::workflows {

using nlohmann::ordered_json;

std::vector<std::string> refit_term_names(theory::RefitForm form) {
  if (form == theory::RefitForm::paper) return {"Z", "Z^-3", "Z^-2", "Z^-1", "1"};
  return {"1", "Z-4"};
}

ordered_json refit_json(const theory::RefitTheory& theory) {
  const auto& r = theory.range;
  return {{"format", refit_file_format},
          {"version", refit_file_version},
          {"form", theory::refit_form_name(theory.form)},
          {"terms", refit_term_names(theory.form)},
          {"stiffness_ratio", theory.stiffness_ratio},
          {"bulk", {{"coefficients", theory.bulk}}},
          {"shear", {{"coefficients", theory.shear}}},
          {"range",
           {{"Z_star", {r.z_min, r.z_max}},
            {"p0", {r.pressure_min, r.pressure_max}},
            {"mu_prep", {r.friction_min, r.friction_max}}}}};
}

theory::RefitTheory read_refit_file(const std::string& option, const std::string& path) {
  const std::string text = io::read_input_file(path, option + ": ");
  const std::string where = option + ": " + path;
  ordered_json document;
  try {
    document = ordered_json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw InputError(where + ": is not JSON");
  }
  auto field = [&](const ordered_json& parent, const char* name, const char* context) -> const ordered_json& {
    if (!parent.is_object() || !parent.contains(name)) {
      throw InputError(where + ": has no field '" + std::string(context) + name + "'");
    }
    return parent[name];
  };
  auto number = [&](const ordered_json& value, const std::string& name) {
    if (!value.is_number()) throw InputError(where + ": '" + name + "' must be a number");
    return value.get<double>();
  };
  auto pair = [&](const ordered_json& value, const std::string& name) {
    if (!value.is_array() || value.size() != 2) throw InputError(where + ": '" + name + "' must be [min, max]");
    return std::pair{number(value[0], name), number(value[1], name)};
  };
  if (!document.is_object() || !document.contains("format") || document["format"] != refit_file_format) {
    throw InputError(where + ": is not a " + std::string(refit_file_format) + " file");
  }
  if (field(document, "version", "") != refit_file_version) {
    throw InputError(where + ": version must be " + std::to_string(refit_file_version));
  }
  theory::RefitTheory theory;
  const auto& form = field(document, "form", "");
  if (!form.is_string()) throw InputError(where + ": 'form' must be paper or scaling");
  as_input_error([&] { theory.form = theory::refit_form_from_name(form.get<std::string>()); }, where + ": ");
  theory.stiffness_ratio = number(field(document, "stiffness_ratio", ""), "stiffness_ratio");
  for (const char* modulus : {"bulk", "shear"}) {
    const auto& coefficients =
        field(field(document, modulus, ""), "coefficients", (std::string(modulus) + ".").c_str());
    if (!coefficients.is_array()) throw InputError(where + ": '" + modulus + ".coefficients' must be a list");
    auto& into = std::string(modulus) == "bulk" ? theory.bulk : theory.shear;
    for (const auto& c : coefficients) into.push_back(number(c, std::string(modulus) + ".coefficients"));
  }
  const auto& range = field(document, "range", "");
  std::tie(theory.range.z_min, theory.range.z_max) = pair(field(range, "Z_star", "range."), "range.Z_star");
  std::tie(theory.range.pressure_min, theory.range.pressure_max) = pair(field(range, "p0", "range."), "range.p0");
  std::tie(theory.range.friction_min, theory.range.friction_max) =
      pair(field(range, "mu_prep", "range."), "range.mu_prep");
  as_input_error([&] { theory::validate_refit(theory); }, where + ": ");
  return theory;
}

}  // namespace granmod::workflows
