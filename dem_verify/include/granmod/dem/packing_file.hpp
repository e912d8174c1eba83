#pragma once
// The packing file: one versioned JSON document that is both the restart file and the analysis
// file (format in dem_verify/README.md). Columns are arrays, so Python reads it without granmod:
//   d = json.load(open(path)); pandas.DataFrame(d["particles"]); pandas.DataFrame(d["contacts"])
#include <string>
#include <vector>

#include "granmod/dem/contact_record.hpp"
#include "granmod/dem/scene.hpp"

namespace granmod::dem {

inline constexpr int packing_format_version = 1;

struct PackingData {
  Scene scene;                  // with the contact springs as history
  std::string provenance_json;  // what made it (command, parameters, seed, measures), as JSON
};

/// Writes atomically (granmod/io/atomic_file.hpp). `contacts` are the measured contacts of the
/// state, indexed like `scene` (contacts(engine) with engine.snapshot(): use the overload
/// below); `provenance_json` must be a JSON object (or empty).
/// Throws std::runtime_error when the file cannot be written.
void write_packing(const std::string& path, const Scene& scene, const std::vector<ContactRecord>& contacts,
                   const std::string& provenance_json);

/// The document write_packing writes, as text.
std::string packing_text(const Scene& scene, const std::vector<ContactRecord>& contacts,
                         const std::string& provenance_json);
inline std::string packing_text(const MeasuredScene& state, const std::string& provenance_json) {
  return packing_text(state.scene, state.contacts, provenance_json);
}
/// The same for a scene as measured (engine.hpp: measure_scene(scene), measured(engine)).
inline void write_packing(const std::string& path, const MeasuredScene& state, const std::string& provenance_json) {
  write_packing(path, state.scene, state.contacts, provenance_json);
}

/// The engine can start from `scene`: no overlap above its limit (EngineOptions'
/// overlap_limit_fraction of R_i + R_j) and finite forces; else granmod::InvalidArgument.
void require_simulable(const Scene& scene);

/// Throws granmod::InvalidArgument naming the file and the problem (missing, not JSON, another
/// format or version, inconsistent arrays, bad values, a state the engine cannot start from).
PackingData read_packing(const std::string& path);
/// A packing document already in memory; `path` names it in the messages.
PackingData parse_packing(const std::string& text, const std::string& path);

}  // namespace granmod::dem
