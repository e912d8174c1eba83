#pragma once
// `granmod sweep --submit slurm`: the grid as a Slurm job array (issue 40). Each array task runs
// `granmod sweep ... --shard $SLURM_ARRAY_TASK_ID/N` into the shared folder, and a merge job
// (`granmod sweep --merge OUT`) runs after the array, whatever became of its tasks.
#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace granmod::cli {

struct SlurmArray {
  std::string granmod;                      // this executable, an absolute path
  std::vector<std::string> task_arguments;  // each task's `granmod sweep` arguments, but --shard
  std::filesystem::path out;                // the sweep's folder, absolute
  std::size_t tasks = 1;
  int cpus_per_task = 1;
  int minutes_per_task = 10;
  std::vector<std::string> sbatch_options;  // more #SBATCH lines, as the user gave them
};

/// A conservative wall time, in s on one thread, for one point of `particles` spheres: data/paper's
/// slowest points at 10,000 spheres (151 s from the gas, 27 s loaded from the packing below,
/// ladder included) scaled as N^1.3, the exact rung's growth (bench/README.md), and for unequal
/// spheres by 1 + (ratio - 1) / 2, at most 1.6, with ratio the largest over the smallest
/// diameter (data/scenes' points took 1.0-1.25x at 1.4, 1.4-1.6x at 2, 1.3-1.5x at 3). The
/// material enters through E* / p0 alone (frictionless: exactly; bench/README.md "Scenes"),
/// whose effect over the paper's 200-fold range of p0 is inside the 3x margin of the limit.
double estimated_point_seconds(std::size_t particles, bool loaded, double size_ratio = 1.0);

/// A task's time limit in minutes for `seconds` of estimated work: three times it, plus two
/// minutes to start, at least 5.
int time_limit_minutes(double seconds);

/// The batch script: #SBATCH lines for the array, then the task's command.
std::string sbatch_script(const SlurmArray& array);

/// Writes OUT/slurm/sweep.sbatch and returns its path.
std::filesystem::path write_sbatch_script(const SlurmArray& array);

/// Submits the script's array and a merge job that depends on it (afterany); returns the two job
/// ids. Throws std::runtime_error with sbatch's message if either is refused.
std::pair<std::string, std::string> submit_to_slurm(const std::filesystem::path& script, const SlurmArray& array);

/// `text` quoted for a POSIX shell.
std::string shell_quoted(const std::string& text);

}  // namespace granmod::cli
