#include "sweep_slurm.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "granmod/io/atomic_file.hpp"

namespace granmod::cli {
namespace fs = std::filesystem;

double estimated_point_seconds(std::size_t particles, bool loaded, double size_ratio) {
  const double at_ten_thousand = loaded ? 27.0 : 151.0;
  const double spread = std::min(1.6, 1.0 + (size_ratio - 1.0) / 2);
  return spread * at_ten_thousand * std::pow(static_cast<double>(particles) / 1e4, 1.3);
}

int time_limit_minutes(double seconds) {
  const double minutes = std::ceil((3.0 * seconds + 120.0) / 60.0);
  return static_cast<int>(std::max(5.0, std::min(minutes, 525'600.0)));  // a year at most
}

std::string shell_quoted(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string sbatch_script(const SlurmArray& array) {
  std::ostringstream script;
  const fs::path logs = array.out / "slurm";
  script << "#!/bin/bash\n"
         << "# granmod sweep as a Slurm job array: task I computes shard I of " << array.tasks << " into\n"
         << "# " << array.out.string() << " (points are claimed, so a rerun of any task redoes only what is\n"
         << "# missing). Resubmit with `sbatch " << (logs / "sweep.sbatch").string() << "` (or --array=I for\n"
         << "# one task); rebuild the tables with `granmod sweep --merge " << array.out.string() << "`.\n"
         << "#SBATCH --job-name=granmod-sweep\n"
         << "#SBATCH --array=0-" << array.tasks - 1 << "\n"
         << "#SBATCH --ntasks=1\n"
         << "#SBATCH --cpus-per-task=" << array.cpus_per_task << "\n"
         << "#SBATCH --time=" << array.minutes_per_task << "\n"
         << "#SBATCH --output=" << (logs / "task_%A_%a.log").string() << "\n";
  for (const auto& option : array.sbatch_options) script << "#SBATCH " << option << "\n";
  script << "set -eu\nexec " << shell_quoted(array.granmod) << " sweep";
  for (const auto& argument : array.task_arguments) script << ' ' << shell_quoted(argument);
  script << " --shard \"${SLURM_ARRAY_TASK_ID}/" << array.tasks << "\"\n";
  return script.str();
}

fs::path write_sbatch_script(const SlurmArray& array) {
  const fs::path folder = array.out / "slurm";
  fs::create_directories(folder);
  const fs::path script = folder / "sweep.sbatch";
  io::write_file_atomically(script.string(), sbatch_script(array));
  fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  return script;
}

namespace {

// Runs `command` in a shell; its standard output, or std::runtime_error with what it said.
std::string run_sbatch(const std::string& command) {
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot run sbatch");
  std::string output;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe)) output += buffer;
  const int status = ::pclose(pipe);
  while (!output.empty() && (output.back() == '\n' || output.back() == ' ')) output.pop_back();
  if (status != 0) {
    const bool missing = WIFEXITED(status) && WEXITSTATUS(status) == 127;
    throw std::runtime_error(missing ? "sbatch: not found; --submit slurm needs Slurm's client commands on PATH "
                                       "(--submit script writes the script only)"
                                     : "sbatch refused the job: " + output);
  }
  // --parsable prints "jobid" or "jobid;cluster".
  return output.substr(0, output.find(';'));
}

}  // namespace

std::pair<std::string, std::string> submit_to_slurm(const fs::path& script, const SlurmArray& array) {
  const std::string array_job = run_sbatch("sbatch --parsable " + shell_quoted(script.string()));
  std::string merge = "sbatch --parsable --job-name=granmod-merge --ntasks=1 --cpus-per-task=1 --time=30";
  for (const auto& option : array.sbatch_options) merge += " " + shell_quoted(option);
  merge += " --dependency=afterany:" + array_job +
           " --output=" + shell_quoted((array.out / "slurm" / "merge_%j.log").string()) + " --wrap " +
           shell_quoted(shell_quoted(array.granmod) + " sweep --merge " + shell_quoted(array.out.string()));
  return {array_job, run_sbatch(merge)};
}

}  // namespace granmod::cli
