#include "sweep_folder.hpp"

#include <algorithm>

#include "cli_support.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/file_claim.hpp"
#include "granmod/io/writable.hpp"
#include "sweep_tables.hpp"

namespace granmod::cli {

using nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {

// Held while the tables or the manifest are rewritten: the tasks of an array finish at any time.
constexpr const char* folder_lock_name = ".sweep.lock";

// OUT/sweep.json as an object, or a UsageError "PREFIXFILE: not a sweep's manifest".
ordered_json read_manifest(const fs::path& file, const std::string& prefix = "") {
  ordered_json manifest = ordered_json::parse(read_input_file(file.string()), nullptr, false);
  if (manifest.is_discarded() || !manifest.is_object()) {
    throw UsageError(prefix + file.string() + ": not a sweep's manifest");
  }
  return manifest;
}

}  // namespace

// (Points from the gas carry no protocol, as before there was a choice.)
ordered_json sweep_settings(std::size_t particles, const PointMeasures& measures, bool load, const SweepScene& scene) {
  ordered_json settings = {{"n", particles}, {"probe_tolerance", measures.tolerance}, {"ladder", measures.ladder}};
  if (measures.modes) settings["modes"] = true;  // absent: a folder made before --modes is the same
  if (load) settings["protocol"] = "load";
  if (!scene.is_default()) settings["scene"] = scene.to_json();  // absent: the paper's spheres
  return settings;
}

SweepFolder::SweepFolder(fs::path out, ordered_json settings, bool keep_packings)
    : out_(std::move(out)), settings_(std::move(settings)) {
  if (out_ == "-") throw UsageError("--out: a folder of point files and tables, not standard output ('-')");
  std::error_code error;
  fs::create_directories(out_ / "points", error);
  if (error) throw UsageError("--out: cannot create " + (out_ / "points").string() + ": " + error.message());
  if (keep_packings) fs::create_directories(out_ / "packings");
  // What killed writers of this host left half written was never a point or a packing.
  for (const char* sub : {"points", "packings"}) {
    if (fs::exists(out_ / sub)) io::remove_temporaries_of_gone_writers((out_ / sub).string());
  }
  // The tables are written after the work: a name that cannot take them is refused before it.
  for (const char* table : {"sweep.json", "sweep.csv", "sweep.md", "ladder.csv", "theory_curve.csv"}) {
    io::require_writable_file("--out", (out_ / table).string());
  }
}

SweepFolder SweepFolder::existing(const fs::path& out) {
  const fs::path manifest_file = out / "sweep.json";
  if (!fs::exists(manifest_file)) {
    throw UsageError("--merge: " + manifest_file.string() + ": no such file (not a sweep's folder)");
  }
  const ordered_json manifest = read_manifest(manifest_file, "--merge: ");
  if (!manifest.contains("settings")) {
    throw UsageError("--merge: " + manifest_file.string() + ": not a sweep's manifest");
  }
  return SweepFolder(out, manifest["settings"], false);
}

ordered_json SweepFolder::manifest() const { return read_manifest(out_ / "sweep.json"); }

fs::path SweepFolder::point_file(const PointKey& key) const { return out_ / "points" / (key.name() + ".json"); }
fs::path SweepFolder::packing_file(const PointKey& key) const { return out_ / "packings" / (key.name() + ".json"); }
fs::path SweepFolder::claim_file(const std::string& unit) const { return out_ / "points" / (unit + ".claim"); }

ordered_json SweepFolder::read_point(const fs::path& file, bool* renamed) const {
  const ordered_json as_written = ordered_json::parse(read_input_file(file.string()), nullptr, false);
  ordered_json point = with_current_names(as_written);
  if (renamed) *renamed = point != as_written;
  if (point.is_discarded() || !point.contains("settings") || !point.contains("row")) {
    throw UsageError(file.string() + ": not a sweep point file; remove it or choose another --out");
  }
  if (point["settings"] != settings_) {
    throw UsageError(file.string() + ": made with other settings (" + point["settings"].dump() + ", now " +
                     settings_.dump() + "); choose another --out");
  }
  return point;
}

std::vector<ordered_json> SweepFolder::points() const {
  std::vector<ordered_json> found;
  for (const auto& entry : fs::directory_iterator(out_ / "points")) {
    if (entry.path().extension() != ".json") continue;
    bool renamed = false;
    found.push_back(read_point(entry.path(), &renamed));
    if (renamed) io::write_file_atomically(entry.path().string(), found.back().dump(1) + "\n");
  }
  return found;
}

void SweepFolder::write_manifest(ordered_json manifest) const {
  const auto lock = io::FileClaim::wait_for((out_ / folder_lock_name).string());
  const fs::path file = out_ / "sweep.json";
  if (fs::exists(file)) {
    const ordered_json before = ordered_json::parse(read_input_file(file.string()), nullptr, false);
    if (!before.is_discarded() && before.contains("points_in_tables")) {
      manifest["points_in_tables"] = before["points_in_tables"];
    }
  }
  io::write_file_atomically(file.string(), manifest.dump(2) + "\n");
}

std::vector<ordered_json> SweepFolder::rebuild_tables() const {
  const auto lock = io::FileClaim::wait_for((out_ / folder_lock_name).string());
  // Read under the lock: every point written before it was taken is in the tables.
  std::vector<ordered_json> found = points();
  write_tables(out_, found);
  ordered_json names = ordered_json::array();
  for (const auto& p : found) names.push_back(point_key(p).name());
  std::sort(names.begin(), names.end());
  ordered_json manifest = this->manifest();
  manifest["points_in_tables"] = names;
  io::write_file_atomically((out_ / "sweep.json").string(), manifest.dump(2) + "\n");
  return found;
}

PointKey point_key(const ordered_json& point) {
  const auto& r = point["row"];
  return {r["mu_prep"].get<double>(), r["p0_Pa"].get<double>(), r["seed"].get<std::uint64_t>()};
}

}  // namespace granmod::cli
