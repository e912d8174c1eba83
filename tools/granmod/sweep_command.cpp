// granmod sweep: packings over mu_prep x p0 x seed, each probed in volume and shear and set
// against the theory (issue 6). Every finished point is one file written atomically, so a killed
// sweep restarts where it stopped; the tables are rebuilt from the point files after each point.
// The grid splits into shards for a cluster's job array, whose tasks claim their units of work in
// the shared folder, and --submit slurm submits that array (issue 40).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/base/errors.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/sizes.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/file_claim.hpp"
#include "sweep_folder.hpp"
#include "sweep_plan.hpp"
#include "sweep_point.hpp"
#include "sweep_slurm.hpp"
#include "sweep_tables.hpp"

namespace granmod::cli {
namespace {

using nlohmann::ordered_json;
using namespace granmod::dem;
namespace fs = std::filesystem;

PointMeasures point_measures(const SweepPlan& plan) {
  return {plan.tolerance, plan.with_ladder, plan.with_modes, plan.threads};
}

// OUT/sweep.json: the grid and the settings every point file must share.
ordered_json manifest_json(const SweepPlan& plan, const ordered_json& settings) {
  ordered_json manifest = {
      {"scale", plan.scale},       {"settings", settings}, {"protocol", plan.load ? "load" : "gas"},
      {"mu_prep", plan.frictions}, {"p0", plan.pressures}, {"seeds", plan.seeds},
      {"threads", plan.threads},   {"jobs", plan.jobs},    {"granmod_version", GRANMOD_VERSION}};
  if (!plan.scene_file.empty()) manifest["scene_file"] = plan.scene_file;  // not a setting: points still merge
  return manifest;
}

// A point's line on stderr: its time, the count done and the time left at the pace so far.
void print_point_done(const PointKey& key, const ordered_json& point, std::size_t done, std::size_t pending,
                      double elapsed) {
  std::cerr << "  " << key.name() << " done in " << rounded(point["row"]["point_seconds"].get<double>(), 4) << " s; "
            << done << " of " << pending << " points, " << rounded(elapsed, 4) << " s, about "
            << rounded(elapsed / static_cast<double>(done) * static_cast<double>(pending - done), 3) << " s left\n";
}

// `work` on `jobs` threads, this one among them, until each returns.
void run_on_workers(int jobs, const std::function<void()>& work) {
  std::vector<std::thread> workers;
  for (int j = 1; j < jobs; ++j) workers.emplace_back(work);
  work();
  for (auto& w : workers) w.join();
}

// Status 1 (with a line saying so) if a point of the tables missed its tolerances.
int convergence_status(const std::vector<ordered_json>& points) {
  for (const auto& p : points) {
    if (!p["row"]["converged"].get<bool>()) {
      std::cerr << "granmod sweep: some points did not reach the tolerances (column 'converged')\n";
      return 1;
    }
  }
  return 0;
}

// `granmod sweep --merge OUT`: the tables rebuilt from the folder's point files, and the grid's
// points that are not there yet named; status 1 if any is missing or missed its tolerances.
int run_merge(const SweepArguments& a) {
  SweepArguments only_merge;
  only_merge.merge = a.merge;
  only_merge.quiet = a.quiet;
  if (!(a == only_merge)) throw UsageError("--merge: takes no other option but --quiet (the grid is the folder's)");
  const SweepFolder folder = SweepFolder::existing(a.merge);
  const std::vector<ordered_json> points = folder.rebuild_tables();
  const ordered_json manifest = folder.manifest();
  write_theory_curve(folder.out());
  std::set<std::string> present;
  for (const auto& p : points) present.insert(point_key(p).name());
  std::vector<std::string> missing;
  std::size_t grid_points = 0;
  for (double mu : manifest.value("mu_prep", std::vector<double>{}))
    for (double p : manifest.value("p0", std::vector<double>{}))
      for (double s : manifest.value("seeds", std::vector<double>{})) {
        ++grid_points;
        const std::string name = PointKey{mu, p, static_cast<std::uint64_t>(s)}.name();
        if (!present.count(name)) missing.push_back(name);
      }
  std::cout << "sweep --merge: the tables in " << folder.out().string() << " hold " << points.size() << " points";
  if (missing.empty()) {
    std::cout << ", the whole grid of " << grid_points << "\n";
    return convergence_status(points);
  }
  std::cout << "; " << missing.size() << " of the grid's " << grid_points << " are missing:";
  for (const auto& name : missing) std::cout << ' ' << name;
  std::cout << " (rerun the sweep or resubmit the array: finished points are kept)\n";
  convergence_status(points);
  return 1;
}

// --submit slurm|script: the batch script of the array (one task per shard), submitted with a
// merge job after it unless only the script is asked for.
int run_submission(const SweepPlan& plan, const std::vector<WorkUnit>& units) {
  const ordered_json settings = sweep_settings(plan.particles, point_measures(plan), plan.load, plan.scene);
  const SweepFolder folder(fs::absolute(plan.out), settings, plan.keep_packings);
  folder.write_manifest(manifest_json(plan, settings));
  const std::size_t tasks = plan.tasks ? plan.tasks : units.size();
  if (tasks > units.size()) {
    throw UsageError("--tasks: at most the grid's " + std::to_string(units.size()) + " units of work (points, or " +
                     "chains of one mu_prep and seed with --protocol load), got " + std::to_string(tasks));
  }
  // The slowest task's share of the estimated work sets every task's limit.
  std::vector<double> task_seconds(tasks, 0.0);
  const double size_ratio = dem::largest_diameter(plan.scene.sizes) / dem::smallest_diameter(plan.scene.sizes);
  for (std::size_t u = 0; u < units.size(); ++u)
    for (std::size_t i = 0; i < units[u].points.size(); ++i)
      task_seconds[u % tasks] += estimated_point_seconds(plan.particles, plan.load && i > 0, size_ratio);
  SlurmArray array;
  array.granmod = fs::read_symlink("/proc/self/exe").string();
  array.task_arguments = task_arguments(plan);
  array.out = folder.out();
  array.tasks = tasks;
  array.cpus_per_task = plan.jobs * plan.threads;
  array.minutes_per_task = plan.minutes_per_task
                               ? plan.minutes_per_task
                               : time_limit_minutes(*std::max_element(task_seconds.begin(), task_seconds.end()));
  array.sbatch_options = plan.sbatch_options;
  const fs::path script = write_sbatch_script(array);
  const std::string shape = std::to_string(tasks) + " tasks of " + std::to_string(array.cpus_per_task) + " cpu" +
                            (array.cpus_per_task > 1 ? "s" : "") + " and " + std::to_string(array.minutes_per_task) +
                            " minutes";
  if (plan.submit == "script") {
    std::cout << "sweep: wrote " << script.string() << " (an array of " << shape << "); submit it with `sbatch "
              << script.string() << "`, then `granmod sweep --merge " << folder.out().string() << "`\n";
    return 0;
  }
  const auto [array_job, merge_job] = submit_to_slurm(script, array);
  std::cout << "sweep: submitted array job " << array_job << " (" << shape << ") and merge job " << merge_job
            << " after it; logs in " << (folder.out() / "slurm").string() << "/, the tables in "
            << folder.out().string() << " once the merge job ends\n";
  return 0;
}

// What one call did with its shard's points.
struct Tally {
  std::size_t points = 0, reused = 0, computed = 0, held_elsewhere = 0;  // held: units, by another task
};

// This call's shard of the grid, --jobs units at a time, each claimed in the folder first.
Tally compute_shard(const SweepPlan& plan, const SweepFolder& folder, const std::vector<PointKey>& keys,
                    const std::vector<WorkUnit>& units) {
  // A finished point is reused; loading further also needs its packing (else it is made again).
  auto finished = [&](std::size_t k) {
    return fs::exists(folder.point_file(keys[k])) && (!plan.load || fs::exists(folder.packing_file(keys[k])));
  };
  std::vector<std::size_t> own;
  for (std::size_t u = 0; u < units.size(); ++u)
    if (plan.shard.owns(u)) own.push_back(u);
  Tally tally;
  for (std::size_t k = 0; k < keys.size(); ++k)
    if (finished(k)) folder.read_point(folder.point_file(keys[k]));  // refuses a point of other settings
  for (const std::size_t u : own)
    for (const std::size_t k : units[u].points) {
      ++tally.points;
      tally.reused += finished(k);
    }
  const std::size_t pending = tally.points - tally.reused;
  // Units are independent and each is deterministic, so J workers (or N tasks) give the same
  // point files as one; a unit is claimed in the folder first, so that two never compute it.
  std::mutex shared;
  std::atomic<std::size_t> next{0}, held_elsewhere{0};
  std::exception_ptr failure;
  const auto sweep_start = std::chrono::steady_clock::now();
  auto compute = [&](std::size_t k, const PointStart& from) {
    const PointKey& key = keys[k];
    if (plan.point_lines) {
      std::cerr << "[" << k + 1 << "/" << keys.size() << "] mu_prep " << exact(key.friction) << ", p0 "
                << exact(key.pressure) << " Pa, seed " << key.seed << (from.packing ? ", " + from.name() : "") << '\n';
    }
    const std::string packing_path = plan.keep_packings ? folder.packing_file(key).string() : "";
    ordered_json point =
        compute_point(key, plan.particles, plan.scene, point_measures(plan), packing_path, plan.live_progress, from);
    point["settings"] = folder.settings();
    point["granmod_version"] = GRANMOD_VERSION;
    io::write_file_atomically(folder.point_file(key).string(), point.dump(1) + "\n");
    const std::lock_guard<std::mutex> lock(shared);
    folder.rebuild_tables();
    ++tally.computed;
    if (plan.point_lines) print_point_done(key, point, tally.computed, pending, seconds_since(sweep_start));
  };
  auto work = [&] {
    while (true) {
      {
        const std::lock_guard<std::mutex> lock(shared);
        if (failure) return;
      }
      const std::size_t next_own = next++;
      if (next_own >= own.size()) return;
      const WorkUnit& unit = units[own[next_own]];
      try {
        auto claim = io::FileClaim::try_claim(folder.claim_file(unit.name).string());
        if (!claim) {  // another task computes it now
          ++held_elsewhere;
          continue;
        }
        // The packing of the chain's previous point, always as read from its file, so that a
        // resumed chain loads what an uninterrupted one does (as `pack --from` would).
        Scene below;
        PointStart from;
        for (const std::size_t k : unit.points) {
          if (!finished(k)) compute(k, from);
          if (plan.load) {
            below = read_packing(folder.packing_file(keys[k]).string()).scene;
            from = {&below, keys[k].pressure, folder.packing_file(keys[k]).string()};
          }
        }
        claim->remove_and_release();
      } catch (...) {
        const std::lock_guard<std::mutex> lock(shared);
        if (!failure) failure = std::current_exception();
        return;
      }
    }
  };
  run_on_workers(plan.jobs, work);
  if (failure) std::rethrow_exception(failure);
  tally.held_elsewhere = held_elsewhere;
  return tally;
}

int run_sweep(const SweepArguments& a) {
  if (!a.merge.empty()) return run_merge(a);
  const SweepPlan plan = plan_sweep(a);
  const std::vector<PointKey> keys = sweep_keys(plan);
  const std::vector<WorkUnit> units = work_units(keys, plan);
  if (!plan.submit.empty()) return run_submission(plan, units);
  const ordered_json settings = sweep_settings(plan.particles, point_measures(plan), plan.load, plan.scene);
  const SweepFolder folder(plan.out, settings, plan.keep_packings);
  folder.write_manifest(manifest_json(plan, settings));
  write_theory_curve(plan.out);
  const Tally tally = compute_shard(plan, folder, keys, units);
  // The tables hold every point of the folder, this call's grid and any other (several calls on
  // parts of a grid, or the tasks of an array, make one table).
  const std::vector<ordered_json> points = folder.rebuild_tables();
  std::cout << "sweep: ";
  if (plan.shard.count > 1) std::cout << "shard " << plan.shard.index << "/" << plan.shard.count << ": ";
  std::cout << tally.points << " points (" << tally.reused << " already done, " << tally.computed << " computed here";
  if (tally.held_elsewhere) std::cout << ", " << tally.held_elsewhere << " units held by another task";
  std::cout << "); the tables in " << plan.out.string() << " (sweep.csv, sweep.md, ladder.csv, theory_curve.csv) hold "
            << points.size() << " points\n";
  return convergence_status(points);
}

}  // namespace

Command sweep_command() {
  auto a = std::make_shared<SweepArguments>();
  Command command("sweep",
                  "Theory against simulation over mu_prep x p0 x seed (issue 6): for each point a packing\n"
                  "(granmod pack), volume and shear probes (granmod probe) and the theory for its own Z*, phi\n"
                  "and p (average strain, pair fluctuation with exponential and with the measured forces), plus\n"
                  "the ladder of models unless --no-ladder. Each point is written atomically to OUT/points/, so\n"
                  "a killed sweep resumes where it stopped; OUT/sweep.csv, sweep.md, ladder.csv and\n"
                  "theory_curve.csv are rebuilt after every point. Presets: --scale small (N 1000, mu_prep\n"
                  "0,0.1,0.3,1, p0 1e5,1e6 Pa, seeds 1,2, each packing from the gas: a few minutes) and --scale\n"
                  "paper (N 10000, mu_prep 0,0.1,0.3,1, p0 5e4,1e6,1e7 Pa, seeds 1,2,3, --protocol load);\n"
                  "--n, --mu-prep, --p0, --seeds and --protocol override them. On a cluster: --submit slurm\n"
                  "(a job array, one --shard per task, and a merge job after it); --merge OUT rebuilds the tables.");
  command.option("--scale", a->scale, "small or paper").show_default();
  command.option("--n", a->particles, "Particles per packing (default: the scale's)");
  command.option("--mu-prep", a->frictions, "Preparation frictions, a list or A:B:STEP ranges (default: the scale's)");
  command.option("--p0", a->pressures, "Pressures in Pa, a list or ranges (default: the scale's)");
  command.option("--seeds", a->seeds, "Seeds, one packing each: replicas give the error bars (default: the scale's)");
  command.option("--threads", a->threads, "OpenMP threads for every simulation").show_default();
  command
      .option("--jobs", a->jobs,
              "Points computed at once (each with --threads threads, reduced so that jobs x threads fits the\n"
              "machine); the point files are the same for any count")
      .show_default();
  command.option("--tolerance", a->tolerance, "Probe relaxation: largest backbone force / mean contact force")
      .show_default();
  command.option("--out", a->out, "Folder for the point files and the tables (created; reused to resume)");
  command.flag("--no-ladder", a->no_ladder, "Leave out the ladder of models (it costs a linear response per point)");
  command.flag("--keep-packings", a->keep_packings, "Also write each packing to OUT/packings/");
  command.flag("--modes", a->modes,
               "Also the kinematic columns of granmod modes (no-slip mechanisms, rollers, self-stresses, the "
               "generalised isostatic Z, negative modes among the 20 lowest; docs/modes.md): about 3x the linear "
               "response per point");
  command.option("--protocol", a->protocol,
                 "gas: every packing from a random gas; load: for each mu_prep and seed the lowest p0 from the\n"
                 "gas and each higher one from the packing below it (granmod pack --from; kept in\n"
                 "OUT/packings/), as a laboratory loads a sample (default: the scale's)");
  command.option("--shard", a->shard,
                 "I/N: compute only the units of work u with u mod N = I (a unit is a point, or with\n"
                 "--protocol load a chain of one mu_prep and seed), 0 <= I < N, e.g.\n"
                 "\"$SLURM_ARRAY_TASK_ID/N\"; each unit is claimed in OUT first, so tasks never compute one twice");
  command.option("--submit", a->submit,
                 "slurm: write OUT/slurm/sweep.sbatch, a job array of one task per shard, and submit it with a\n"
                 "merge job after it; script: write the script only");
  command.option("--tasks", a->tasks, "With --submit: array tasks (default: one per unit of work)");
  command.option("--time-limit", a->time_limit,
                 "With --submit: minutes per task (default: 3x an estimate from N and the task's points, +2)");
  command.option("--sbatch-options", a->sbatch_options,
                 "With --submit: more sbatch options, space-separated, e.g. \"--partition=short --account=X\"");
  command.option("--merge", a->merge,
                 "Rebuild the tables of the sweep in this folder from its point files and name the grid's\n"
                 "points still missing (status 1 if any); no other option");
  add_scene_flags(command, a->scene);
  command.takes_scene_file(a->scene_file);
  command.flag("--progress", a->progress, "A line per point on stderr even when it is not a terminal (batch logs)");
  command.flag("--quiet", a->quiet, "No progress on stderr");
  command.run = [a] { return run_sweep(*a); };
  return command;
}

}  // namespace granmod::cli
