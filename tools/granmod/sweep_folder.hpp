#pragma once
// A sweep's folder, which one process, several at once or the tasks of a cluster's job array
// share (issue 40): OUT/points/ holds one file per finished point, OUT/packings/ the kept
// packings, OUT/sweep.json the grid and settings; the tables are rebuilt from the point files
// under a folder lock, so that whichever task writes them last writes every point.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sweep_point.hpp"

namespace granmod::cli {

/// What makes two points comparable: a finished point made with other settings is not reused.
nlohmann::ordered_json sweep_settings(std::size_t particles, const PointMeasures& measures, bool load,
                                      const SweepScene& scene);

class SweepFolder {
 public:
  /// Creates OUT/points (and OUT/packings with `keep_packings`); refuses, as a UsageError, a
  /// folder that cannot take the tables.
  SweepFolder(std::filesystem::path out, nlohmann::ordered_json settings, bool keep_packings);
  /// An existing sweep's folder, its settings read from OUT/sweep.json (for --merge).
  static SweepFolder existing(const std::filesystem::path& out);

  const std::filesystem::path& out() const { return out_; }
  const nlohmann::ordered_json& settings() const { return settings_; }
  std::filesystem::path point_file(const PointKey& key) const;
  std::filesystem::path packing_file(const PointKey& key) const;
  /// The file whose claim a task holds while it computes a unit of work named `unit`.
  std::filesystem::path claim_file(const std::string& unit) const;

  /// A finished point file, checked against the settings (a UsageError otherwise), under this
  /// release's names (with_current_names); `renamed` says whether the file had older ones.
  nlohmann::ordered_json read_point(const std::filesystem::path& file, bool* renamed = nullptr) const;
  /// Every point file of the folder; a file under older names is rewritten under the new ones
  /// (its numbers unchanged), so the folder's points and tables name the same columns.
  std::vector<nlohmann::ordered_json> points() const;

  /// OUT/sweep.json as it is (a UsageError if it is not a manifest).
  nlohmann::ordered_json manifest() const;
  /// OUT/sweep.json: `manifest` with the points the tables hold kept from the file there.
  void write_manifest(nlohmann::ordered_json manifest) const;
  /// sweep.csv, sweep.md and ladder.csv from every point file, and the manifest's list of them,
  /// under the folder's lock; returns the points.
  std::vector<nlohmann::ordered_json> rebuild_tables() const;

 private:
  std::filesystem::path out_;
  nlohmann::ordered_json settings_;
};

/// A point's name ("mu_M_p0_P_seed_S") from its row in a point file.
PointKey point_key(const nlohmann::ordered_json& point);

}  // namespace granmod::cli
