// granmod sweep: packings over mu_prep x p0 x seed, each probed in volume and shear and set
// against the theory (issue 6). Every finished point is one file written atomically, so a killed
// sweep restarts where it stopped; the tables are rebuilt from the point files after each point.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/base/errors.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/probe.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/writable.hpp"
#include "granmod/workflows/preparation_flags.hpp"
#include "sweep_point.hpp"
#include "sweep_tables.hpp"

namespace granmod::cli {
namespace {

using nlohmann::ordered_json;
using namespace granmod::dem;
namespace fs = std::filesystem;

struct SweepArguments {
  std::string scale = "small";
  std::string particles;
  std::string frictions;
  std::string pressures;
  std::string seeds;
  std::string threads = "1";
  std::string jobs = "1";
  std::string tolerance = exact(ProbeOptions{}.unbalanced_tolerance);
  std::string out;
  bool no_ladder = false;
  bool keep_packings = false;
  bool quiet = false;
  std::string protocol;  // gas or load (default: the scale's)
};

// The two presets of the issue: small (a few minutes, what CI runs) and paper (N = 10,000).
struct Grid {
  std::size_t particles;
  std::vector<double> frictions;
  std::vector<double> pressures;
  std::vector<double> seeds;
  std::string protocol;
};

Grid preset(const std::string& scale) {
  if (scale == "paper") return {10'000, {0.0, 0.1, 0.3, 1.0}, {5e4, 1e6, 1e7}, {1, 2, 3}, "load"};
  return {1000, {0.0, 0.1, 0.3, 1.0}, {1e5, 1e6}, {1, 2}, "gas"};
}

// What makes two points comparable: a finished point made with other settings is not reused.
// (Points from the gas carry no protocol, as before there was a choice.)
ordered_json settings_json(std::size_t particles, double tolerance, bool ladder, bool load) {
  ordered_json settings = {{"n", particles}, {"probe_tolerance", tolerance}, {"ladder", ladder}};
  if (load) settings["protocol"] = "load";
  return settings;
}

// A finished point file, checked against this sweep's settings (never mixed with others).
ordered_json read_point(const fs::path& file, const ordered_json& settings) {
  ordered_json point = ordered_json::parse(read_input_file(file.string()), nullptr, false);
  if (point.is_discarded() || !point.contains("settings") || !point.contains("row")) {
    throw UsageError(file.string() + ": not a sweep point file; remove it or choose another --out");
  }
  if (point["settings"] != settings) {
    throw UsageError(file.string() + ": made with other settings (" + point["settings"].dump() + ", now " +
                     settings.dump() + "); choose another --out");
  }
  return point;
}

std::vector<ordered_json> folder_points(const fs::path& points_dir, const ordered_json& settings) {
  std::vector<ordered_json> points;
  for (const auto& entry : fs::directory_iterator(points_dir)) {
    if (entry.path().extension() == ".json") points.push_back(read_point(entry.path(), settings));
  }
  return points;
}

// The option's values (or the preset's); a value given twice would name one point twice.
std::vector<double> values_or(const std::string& option, const std::string& text, const std::vector<double>& fallback) {
  const std::vector<double> values = text.empty() ? fallback : parse_value_list(option, text);
  for (std::size_t k = 0; k < values.size(); ++k) {
    for (std::size_t j = 0; j < k; ++j) {
      if (values[j] == values[k]) throw UsageError(option + ": " + exact(values[k]) + " given twice");
    }
  }
  return values;
}

// What a sweep is asked for, read and checked before any work.
struct SweepPlan {
  std::string scale;
  std::size_t particles;
  std::vector<double> frictions, pressures, seeds;
  int jobs, threads;
  double tolerance;
  bool with_ladder, load, keep_packings, show_progress;
  std::filesystem::path out;
};

SweepPlan plan_sweep(const SweepArguments& a) {
  SweepPlan plan;
  plan.scale = parse_choice("--scale", a.scale, {"small", "paper"});
  const Grid grid = preset(plan.scale);
  plan.particles = a.particles.empty() ? grid.particles : parse_count("--n", a.particles);
  plan.frictions = values_or("--mu-prep", a.frictions, grid.frictions);
  plan.pressures = values_or("--p0", a.pressures, grid.pressures);
  plan.seeds = values_or("--seeds", a.seeds, grid.seeds);
  for (double s : plan.seeds)
    if (s < 0 || s != std::floor(s) || s > largest_exact_whole)
      throw UsageError("--seeds: whole numbers >= 0, got " + exact(s));
  plan.jobs = parse_thread_count("--jobs", a.jobs);
  plan.threads = parse_thread_count("--threads", a.threads);
  if (const int processors = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
      plan.jobs * plan.threads > processors) {
    plan.threads = std::max(1, processors / plan.jobs);
    std::cerr << "granmod sweep: --jobs " << plan.jobs << " x --threads would oversubscribe this machine's "
              << processors << " processors: " << plan.threads << " thread" << (plan.threads > 1 ? "s" : "")
              << " per point\n";
  }
  // Every point's preparation checked before any work, as `pack` checks its own.
  for (double mu : plan.frictions)
    for (double p : plan.pressures) {
      workflows::validate_preparation(
          point_preparation({mu, p, 0}, plan.particles, plan.threads), [](const std::string& option) {
            return option == "seed" ? std::string("--seeds") : workflows::preparation_flag(option);
          });
    }
  plan.tolerance = parse_in_open_interval("--tolerance", a.tolerance, 0.0, 1.0, "(0, 1)");
  if (a.out.empty()) throw UsageError("--out: required (the folder for the point files and tables)");
  plan.out = a.out;
  plan.with_ladder = !a.no_ladder;
  plan.load = parse_choice("--protocol", a.protocol.empty() ? grid.protocol : a.protocol, {"gas", "load"}) == "load";
  // Loading further needs the packing below each point, after a kill too.
  plan.keep_packings = a.keep_packings || plan.load;
  plan.show_progress = !a.quiet && isatty(STDERR_FILENO);
  return plan;
}

// The units of work over `keys`: one point each, or with --protocol load one chain per mu_prep
// and seed, in rising p0, each point loaded from the packing of the one before it.
std::vector<std::vector<std::size_t>> work_units(const std::vector<PointKey>& keys, const SweepPlan& plan) {
  std::vector<std::vector<std::size_t>> units;
  if (!plan.load) {
    for (std::size_t k = 0; k < keys.size(); ++k) units.push_back({k});
    return units;
  }
  for (double mu : plan.frictions)
    for (double s : plan.seeds) {
      std::vector<std::size_t> chain;
      for (std::size_t k = 0; k < keys.size(); ++k)
        if (keys[k].friction == mu && keys[k].seed == static_cast<std::uint64_t>(s)) chain.push_back(k);
      std::sort(chain.begin(), chain.end(),
                [&](std::size_t x, std::size_t y) { return keys[x].pressure < keys[y].pressure; });
      units.push_back(chain);
    }
  return units;
}

// The folder's points: the tables rebuilt from all of them, the manifest told which, and the
// summary line; status 1 if any point missed its tolerances.
int finish_sweep(const SweepPlan& plan, const fs::path& points_dir, const ordered_json& settings,
                 ordered_json& manifest, std::size_t grid_points, std::size_t reused) {
  // The tables hold every point of the folder, this call's grid and any other (several calls on
  // parts of a grid, side by side, make one table).
  const std::vector<ordered_json> points = folder_points(points_dir, settings);
  write_tables(plan.out, points);
  ordered_json names = ordered_json::array();
  for (const auto& p : points) {
    const auto& r = p["row"];
    names.push_back(PointKey{r["mu_prep"].get<double>(), r["p0"].get<double>(), r["seed"].get<std::uint64_t>()}.name());
  }
  std::sort(names.begin(), names.end());
  manifest["points_in_tables"] = names;
  io::write_file_atomically((plan.out / "sweep.json").string(), manifest.dump(2) + "\n");
  std::cout << "sweep: " << grid_points << " points (" << reused << " already done); the tables in "
            << plan.out.string() << " (sweep.csv, sweep.md, ladder.csv, theory_curve.csv) hold " << points.size()
            << " points\n";
  bool converged = true;
  for (const auto& p : points) converged = converged && p["row"]["converged"].get<bool>();
  if (!converged) {
    std::cerr << "granmod sweep: some points did not reach the tolerances (column 'converged')\n";
    return 1;
  }
  return 0;
}

// OUT/points (and OUT/packings where they are kept), without what a killed sweep left half
// written.
fs::path make_folders(const SweepPlan& plan) {
  const fs::path points_dir = plan.out / "points";
  std::error_code error;
  fs::create_directories(points_dir, error);
  if (error) throw UsageError("--out: cannot create " + points_dir.string() + ": " + error.message());
  if (plan.keep_packings) fs::create_directories(plan.out / "packings");
  // The tables are written after the work: a name that cannot take them is refused before it.
  for (const char* table : {"sweep.json", "sweep.csv", "sweep.md", "ladder.csv", "theory_curve.csv"}) {
    io::require_writable_file("--out", (plan.out / table).string());
  }
  // A killed sweep may leave a temporary point file behind; it was never a point.
  for (const auto& entry : fs::directory_iterator(points_dir)) {
    if (entry.path().filename().string().find(".json.tmp.") != std::string::npos) fs::remove(entry.path());
  }
  return points_dir;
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

// OUT/sweep.json: the grid and the settings every point file must share.
ordered_json write_manifest(const SweepPlan& plan, const ordered_json& settings) {
  const ordered_json manifest = {
      {"scale", plan.scale},       {"settings", settings}, {"protocol", plan.load ? "load" : "gas"},
      {"mu_prep", plan.frictions}, {"p0", plan.pressures}, {"seeds", plan.seeds},
      {"threads", plan.threads},   {"jobs", plan.jobs},    {"granmod_version", GRANMOD_VERSION}};
  io::write_file_atomically((plan.out / "sweep.json").string(), manifest.dump(2) + "\n");
  return manifest;
}

// Every point of the grid, mu_prep slowest, then p0, then the seed.
std::vector<PointKey> sweep_keys(const SweepPlan& plan) {
  std::vector<PointKey> keys;
  for (double mu : plan.frictions)
    for (double p : plan.pressures)
      for (double s : plan.seeds) keys.push_back({mu, p, static_cast<std::uint64_t>(s)});
  return keys;
}

int run_sweep(const SweepArguments& a) {
  const SweepPlan plan = plan_sweep(a);
  const fs::path& out = plan.out;
  const fs::path points_dir = make_folders(plan);
  const ordered_json settings = settings_json(plan.particles, plan.tolerance, plan.with_ladder, plan.load);
  ordered_json manifest = write_manifest(plan, settings);
  write_theory_curve(out);

  const std::vector<PointKey> keys = sweep_keys(plan);
  const auto units = work_units(keys, plan);
  auto point_file = [&](std::size_t k) { return points_dir / (keys[k].name() + ".json"); };
  auto packing_file = [&](std::size_t k) { return out / "packings" / (keys[k].name() + ".json"); };
  // A finished point is reused; loading further also needs its packing (else it is made again).
  auto finished = [&](std::size_t k) {
    return fs::exists(point_file(k)) && (!plan.load || fs::exists(packing_file(k)));
  };
  std::size_t reused = 0;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (!finished(k)) continue;
    read_point(point_file(k), settings);  // refuses a point of other settings
    ++reused;
  }
  const std::size_t pending = keys.size() - reused;
  // Units are independent and each is deterministic, so J workers give the same point files
  // as one; they share the tables (rebuilt after each point) and the progress lines.
  std::mutex shared;
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::exception_ptr failure;
  const auto sweep_start = std::chrono::steady_clock::now();
  const bool point_progress = plan.show_progress && plan.jobs == 1;  // one preparation's progress line at a time
  auto compute = [&](std::size_t k, const PointStart& from) {
    const PointKey& key = keys[k];
    if (point_progress) {
      std::cerr << "[" << k + 1 << "/" << keys.size() << "] mu_prep " << exact(key.friction) << ", p0 "
                << exact(key.pressure) << " Pa, seed " << key.seed << (from.packing ? ", " + from.name() : "") << '\n';
    }
    const std::string packing_path = plan.keep_packings ? packing_file(k).string() : "";
    ordered_json point = compute_point(key, plan.particles, plan.tolerance, plan.with_ladder, plan.threads,
                                       packing_path, point_progress, from);
    point["settings"] = settings;
    point["granmod_version"] = GRANMOD_VERSION;
    io::write_file_atomically(point_file(k).string(), point.dump(1) + "\n");
    const std::lock_guard<std::mutex> lock(shared);
    write_tables(out, folder_points(points_dir, settings));
    ++done;
    if (plan.show_progress) print_point_done(key, point, done, pending, seconds_since(sweep_start));
  };
  auto work = [&] {
    while (true) {
      {
        const std::lock_guard<std::mutex> lock(shared);
        if (failure) return;
      }
      const std::size_t u = next++;
      if (u >= units.size()) return;
      try {
        // The packing of the chain's previous point, always as read from its file, so that a
        // resumed chain loads what an uninterrupted one does (as `pack --from` would).
        Scene below;
        PointStart from;
        for (const std::size_t k : units[u]) {
          if (!finished(k)) compute(k, from);
          if (plan.load) {
            below = read_packing(packing_file(k).string()).scene;
            from = {&below, keys[k].pressure, packing_file(k).string()};
          }
        }
      } catch (...) {
        const std::lock_guard<std::mutex> lock(shared);
        if (!failure) failure = std::current_exception();
        return;
      }
    }
  };
  run_on_workers(plan.jobs, work);
  if (failure) std::rethrow_exception(failure);
  return finish_sweep(plan, points_dir, settings, manifest, keys.size(), reused);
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
                  "--n, --mu-prep, --p0, --seeds and --protocol override them.");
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
  command.option("--protocol", a->protocol,
                 "gas: every packing from a random gas; load: for each mu_prep and seed the lowest p0 from the\n"
                 "gas and each higher one from the packing below it (granmod pack --from; kept in\n"
                 "OUT/packings/), as a laboratory loads a sample (default: the scale's)");
  command.flag("--quiet", a->quiet, "No progress on stderr");
  command.run = [a] { return run_sweep(*a); };
  return command;
}

}  // namespace granmod::cli
