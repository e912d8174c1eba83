#include "sweep_plan.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <thread>

#include "granmod/workflows/preparation_flags.hpp"

namespace granmod::cli {
namespace {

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

// "I/N" with 0 <= I < N: the shard of an array task (I is Slurm's $SLURM_ARRAY_TASK_ID for an
// array --array=0-(N-1)).
Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  const std::string why =
      "--shard: I/N with N in [1, 100000] and 0 <= I < N (I as Slurm's $SLURM_ARRAY_TASK_ID "
      "for --array=0-(N-1)), got '" +
      text + "'";
  if (slash == std::string::npos) throw UsageError(why);
  Shard shard;
  try {
    shard.count = parse_whole_number("--shard", text.substr(slash + 1), 1, 100'000);
    shard.index = parse_whole_number("--shard", text.substr(0, slash), 0, 99'999);
  } catch (const UsageError&) {
    throw UsageError(why);
  }
  if (shard.index >= shard.count) throw UsageError(why);
  return shard;
}

// --submit's own options: refused without it, and what it cannot be combined with.
void plan_submission(const SweepArguments& a, SweepPlan& plan) {
  if (a.submit.empty()) {
    for (const auto& [option, text] : {std::pair{"--tasks", a.tasks}, std::pair{"--time-limit", a.time_limit},
                                       std::pair{"--sbatch-options", a.sbatch_options}})
      if (!text.empty()) throw UsageError(std::string(option) + ": only with --submit slurm or --submit script");
    return;
  }
  plan.submit = parse_choice("--submit", a.submit, {"slurm", "script"});
  if (!a.shard.empty()) throw UsageError("--shard: not with --submit (each array task gets its own)");
  if (!a.tasks.empty()) plan.tasks = parse_whole_number("--tasks", a.tasks, 1, 100'000);
  if (!a.time_limit.empty()) {
    plan.minutes_per_task = static_cast<int>(parse_whole_number("--time-limit", a.time_limit, 1, 525'600));
  }
  std::istringstream words(a.sbatch_options);
  for (std::string word; words >> word;) plan.sbatch_options.push_back(word);
}

}  // namespace

SweepPlan plan_sweep(const SweepArguments& a) {
  SweepPlan plan;
  plan.scale = parse_choice("--scale", a.scale, {"small", "paper"});
  const Grid grid = preset(plan.scale);
  plan.particles = a.particles.empty() ? grid.particles : parse_count("--n", a.particles);
  {
    dem::PreparationOptions grains;
    grains.particles = plan.particles;
    apply_scene_flags(a.scene, grains, !a.particles.empty());
    plan.particles = grains.particles;  // --radii's count
    plan.scene = {grains.material, grains.sizes};
    plan.scene_flags = a.scene;
  }
  plan.frictions = values_or("--mu-prep", a.frictions, grid.frictions);
  plan.pressures = values_or("--p0", a.pressures, grid.pressures);
  plan.seeds = values_or("--seeds", a.seeds, grid.seeds);
  for (double s : plan.seeds)
    if (s < 0 || s != std::floor(s) || s > largest_exact_whole)
      throw UsageError("--seeds: whole numbers >= 0, got " + exact(s));
  plan_submission(a, plan);
  plan.jobs = parse_thread_count("--jobs", a.jobs);
  plan.threads = parse_thread_count("--threads", a.threads);
  // (A submission's tasks get jobs x threads processors each from the scheduler.)
  if (const int processors = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
      plan.submit.empty() && plan.jobs * plan.threads > processors) {
    plan.threads = std::max(1, processors / plan.jobs);
    std::cerr << "granmod sweep: --jobs " << plan.jobs << " x --threads would oversubscribe this machine's "
              << processors << " processors: " << plan.threads << " thread" << (plan.threads > 1 ? "s" : "")
              << " per point\n";
  }
  // Every point's preparation checked before any work, as `pack` checks its own.
  for (double mu : plan.frictions)
    for (double p : plan.pressures) {
      workflows::validate_preparation(
          point_preparation({mu, p, 0}, plan.particles, plan.threads, plan.scene), [](const std::string& option) {
            return option == "seed" ? std::string("--seeds") : workflows::preparation_flag(option);
          });
    }
  plan.tolerance = parse_in_open_interval("--tolerance", a.tolerance, 0.0, 1.0, "(0, 1)");
  if (a.out.empty()) throw UsageError("--out: required (the folder for the point files and tables)");
  plan.out = a.out;
  plan.scene_file = a.scene_file;
  plan.with_ladder = !a.no_ladder;
  plan.with_modes = a.modes;
  plan.load = parse_choice("--protocol", a.protocol.empty() ? grid.protocol : a.protocol, {"gas", "load"}) == "load";
  // Loading further needs the packing below each point, after a kill too.
  plan.keep_packings = a.keep_packings || plan.load;
  const bool terminal = isatty(STDERR_FILENO);
  plan.point_lines = !a.quiet && (terminal || a.progress);
  plan.live_progress = !a.quiet && terminal && plan.jobs == 1;  // one preparation's line at a time
  if (!a.shard.empty()) plan.shard = parse_shard(a.shard);
  return plan;
}

std::vector<PointKey> sweep_keys(const SweepPlan& plan) {
  std::vector<PointKey> keys;
  for (double mu : plan.frictions)
    for (double p : plan.pressures)
      for (double s : plan.seeds) keys.push_back({mu, p, static_cast<std::uint64_t>(s)});
  return keys;
}

std::vector<WorkUnit> work_units(const std::vector<PointKey>& keys, const SweepPlan& plan) {
  std::vector<WorkUnit> units;
  if (!plan.load) {
    for (std::size_t k = 0; k < keys.size(); ++k) units.push_back({keys[k].name(), {k}});
    return units;
  }
  for (double mu : plan.frictions)
    for (double s : plan.seeds) {
      WorkUnit chain{"chain_mu_" + exact(mu) + "_seed_" + exact(s), {}};
      for (std::size_t k = 0; k < keys.size(); ++k)
        if (keys[k].friction == mu && keys[k].seed == static_cast<std::uint64_t>(s)) chain.points.push_back(k);
      std::sort(chain.points.begin(), chain.points.end(),
                [&](std::size_t x, std::size_t y) { return keys[x].pressure < keys[y].pressure; });
      units.push_back(chain);
    }
  return units;
}

std::vector<std::string> task_arguments(const SweepPlan& plan) {
  auto list = [](const std::vector<double>& values) {
    std::string text;
    for (double v : values) text += (text.empty() ? "" : ",") + exact(v);
    return text;
  };
  std::vector<std::string> arguments = {"--out",       std::filesystem::absolute(plan.out).string(),
                                        "--scale",     plan.scale,
                                        "--n",         std::to_string(plan.particles),
                                        "--mu-prep",   list(plan.frictions),
                                        "--p0",        list(plan.pressures),
                                        "--seeds",     list(plan.seeds),
                                        "--protocol",  plan.load ? "load" : "gas",
                                        "--tolerance", exact(plan.tolerance),
                                        "--threads",   std::to_string(plan.threads),
                                        "--jobs",      std::to_string(plan.jobs),
                                        "--progress"};
  for (auto& flag : scene_flag_arguments(plan.scene_flags)) arguments.push_back(std::move(flag));
  if (!plan.with_ladder) arguments.push_back("--no-ladder");
  if (plan.with_modes) arguments.push_back("--modes");
  if (plan.keep_packings) arguments.push_back("--keep-packings");
  return arguments;
}

}  // namespace granmod::cli
