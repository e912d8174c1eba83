#pragma once
// One point of `granmod sweep`: its packing (from the gas, or loaded from the packing below it),
// its volume and shear probes, the theory for its own Z*, phi and p, and the ladder.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.hpp"
#include "granmod/dem/preparation_options.hpp"
#include "granmod/dem/scene.hpp"

namespace granmod::cli {

struct PointKey {
  double friction;
  double pressure;
  std::uint64_t seed;
  std::string name() const {
    return "mu_" + exact(friction) + "_p0_" + exact(pressure) + "_seed_" + std::to_string(seed);
  }
};

// Where a point's packing starts: the gas, or (--protocol load) the packing of the point below
// it in p0 of the same mu_prep and seed.
struct PointStart {
  const dem::Scene* packing = nullptr;
  double pressure = 0.0;  // Pa, that packing's p0
  std::string file;       // and its file
  std::string name() const { return packing ? "from p0 " + exact(pressure) + " Pa" : "gas"; }
};

/// The grains every point of a sweep is made of (--material, --sizes: scene_flags.hpp).
struct SweepScene {
  dem::GrainMaterial material;
  dem::SizeDistribution sizes;
  /// The paper's glass spheres of 0.2 mm: the settings of such a sweep do not name them.
  bool is_default() const;
  /// {"material": ..., "sizes": ...} as the packing files' provenance writes them.
  nlohmann::ordered_json to_json() const;
};

/// What is measured at each point beside its probes: the probes' tolerance, the ladder of
/// models, the kinematic columns of `granmod modes` (--modes), and the threads they use.
struct PointMeasures {
  double tolerance;
  bool ladder;
  bool modes;
  int threads;
};

/// A point's preparation: the library's defaults but for what the grid and the scene set.
dem::PreparationOptions point_preparation(const PointKey& key, std::size_t particles, int threads,
                                          const SweepScene& scene);

/// The point as its file keeps it: {"row": the row of sweep.csv, "ladder": the rungs}. Writes
/// the packing to `packing_path` unless it is empty.
nlohmann::ordered_json compute_point(const PointKey& key, std::size_t particles, const SweepScene& scene,
                                     const PointMeasures& measures, const std::string& packing_path, bool show_progress,
                                     const PointStart& from);

/// A point file's contents under this release's names. Files written before the columns named
/// their shear modulus and unit (theta, g, g_as, p0, ...; rungs' shear) are read with the names
/// they have now (bulk_Pa, shear_12_Pa, shear_iso_as_Pa, p0_Pa, ...; shear_iso), order kept,
/// so old sweep folders still merge and fit. Kept for one release.
nlohmann::ordered_json with_current_names(nlohmann::ordered_json point);

}  // namespace granmod::cli
