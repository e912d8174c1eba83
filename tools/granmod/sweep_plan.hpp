#pragma once
// What `granmod sweep` is asked for, read and checked before any work: the grid (a preset with
// overrides), the settings, and how the work is split: J points at once in this process, one
// shard of N of a cluster's job array (issue 40), or a submission of the whole array.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "granmod/dem/probe.hpp"
#include "scene_flags.hpp"
#include "sweep_point.hpp"

namespace granmod::cli {

struct SweepArguments {
  std::string scale = "small";
  std::string particles;
  std::string frictions;
  std::string pressures;
  std::string seeds;
  std::string threads = "1";
  std::string jobs = "1";
  std::string tolerance = exact(dem::ProbeOptions{}.unbalanced_tolerance);
  std::string out;
  bool no_ladder = false;
  bool modes = false;
  bool keep_packings = false;
  bool quiet = false;
  bool progress = false;
  std::string protocol;  // gas or load (default: the scale's)
  std::string shard;     // I/N
  std::string merge;     // a folder whose tables to rebuild
  std::string submit;    // slurm or script
  std::string tasks;     // array tasks for --submit
  std::string time_limit;
  std::string sbatch_options;
  SceneArguments scene;
  std::string scene_file;  // --scene or --config, for the manifest
  bool operator==(const SweepArguments&) const = default;
};

/// One slice of the grid's units of work: unit u belongs to shard u mod count.
struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
  bool owns(std::size_t unit) const { return unit % count == index; }
};

/// A unit of work: one point, or with --protocol load one chain (a mu_prep and seed in rising
/// p0, each point loaded from the packing of the one before it). Tasks claim whole units.
struct WorkUnit {
  std::string name;                 // the claim's name
  std::vector<std::size_t> points;  // indices into the grid's keys
};

struct SweepPlan {
  std::string scale;
  std::size_t particles = 0;
  SweepScene scene;            // the grains of every point
  SceneArguments scene_flags;  // as given, for the array's tasks
  std::vector<double> frictions, pressures, seeds;
  int jobs = 1, threads = 1;
  double tolerance = 0.0;
  bool with_ladder = true, with_modes = false, load = false, keep_packings = false;
  bool point_lines = false;    // a line per point started and done (a terminal, or --progress)
  bool live_progress = false;  // the preparation's own line (a terminal only, one job)
  std::filesystem::path out;
  std::string scene_file;  // where the options were read from, if anywhere
  Shard shard;
  std::string submit;        // empty, "slurm" or "script"
  std::size_t tasks = 0;     // for --submit: array tasks (0: one per unit)
  int minutes_per_task = 0;  // for --submit: 0 to estimate
  std::vector<std::string> sbatch_options;
};

SweepPlan plan_sweep(const SweepArguments& a);

/// Every point of the grid, mu_prep slowest, then p0, then the seed.
std::vector<PointKey> sweep_keys(const SweepPlan& plan);

/// The grid's units of work over `keys`, in a fixed order (the shards' split depends on it).
std::vector<WorkUnit> work_units(const std::vector<PointKey>& keys, const SweepPlan& plan);

/// The arguments an array task passes to `granmod sweep` (the resolved grid, not the preset's
/// name alone, so that every task computes the same grid), less --shard.
std::vector<std::string> task_arguments(const SweepPlan& plan);

}  // namespace granmod::cli
