#pragma once
// The refit closed form as a file (`granmod fit-theory --out`, read by `predict --brackets`
// and `probe --ladder --brackets`): JSON with the coefficients, their intervals, the data's
// range and errors, and where they came from. Format in docs/fit-theory.md.
#include <nlohmann/json.hpp>
#include <string>

#include "granmod/theory/refit.hpp"

namespace granmod::workflows {

inline constexpr const char* refit_file_format = "granmod-theory-refit";
inline constexpr int refit_file_version = 1;

/// Reads and validates a refit file; InputError naming `option`, the file and the field.
theory::RefitTheory read_refit_file(const std::string& option, const std::string& path);

/// The refit's coefficients as the file holds them (form, r, coefficients, range); the caller
/// adds intervals, errors and provenance.
nlohmann::ordered_json refit_json(const theory::RefitTheory& theory);

/// Names of the coefficients of `form`, in order: "Z", "Z^-3", ... or "1", "Z-4".
std::vector<std::string> refit_term_names(theory::RefitForm form);

}  // namespace granmod::workflows
