#pragma once
// The packing file: one versioned JSON document that is both the restart file and the analysis
// file (format in dem_verify/README.md). Columns are arrays, so Python reads it without granmod:
//   d = json.load(open(path)); pandas.DataFrame(d["particles"]); pandas.DataFrame(d["contacts"])
#include <string>
#include <vector>

#include "granmod/dem/engine.hpp"
#include "granmod/dem/scene.hpp"

namespace granmod::dem {

inline constexpr int packing_format_version = 1;

struct PackingData {
  Scene scene;                  // with the contact springs as history
  std::string provenance_json;  // what made it (command, parameters, seed, measures), as JSON
};

/// Writes atomically (temporary file, fsync, rename). `contacts` are the measured contacts of
/// the state, indexed like `scene` (engine.contacts() with engine.snapshot(): use the overload
/// below); `provenance_json` must be a JSON object (or empty).
/// Throws std::runtime_error when the file cannot be written.
void write_packing(const std::string& path, const Scene& scene, const std::vector<ContactRecord>& contacts,
                   const std::string& provenance_json);

/// The engine's state with its contacts: both in the engine's own particle order (which the
/// file keeps, with each particle's stable `id`).
template <class Model>
void write_packing(const std::string& path, const Engine<Model>& engine, const std::string& provenance_json) {
  write_packing(path, engine.snapshot(), engine.contacts(), provenance_json);
}

/// A scene with its contacts measured under the law its friction implies (Coulomb-capped
/// Hertz-Mindlin when friction > 0, frictionless Hertz otherwise).
inline void write_scene_packing(const std::string& path, const Scene& scene, const std::string& provenance_json) {
  if (scene.contact.friction > 0) {
    write_packing(path, Engine<HertzMindlinCoulomb>(scene, {}), provenance_json);
  } else {
    write_packing(path, Engine<FrictionlessHertz>(scene, {}), provenance_json);
  }
}

/// Throws granmod::InvalidArgument naming the file and the problem (missing, not JSON, another
/// format or version, inconsistent arrays, bad values).
PackingData read_packing(const std::string& path);

}  // namespace granmod::dem
