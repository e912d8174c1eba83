// granmod fit-forces: fit the contact-force distribution of a file and hand its stiffness
// factor to the theory (SPEC 3).
#include <unistd.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/base/errors.hpp"
#include "granmod/base/limits.hpp"
#include "granmod/interop/force_column.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/writable.hpp"
#include "granmod/stats/goodness.hpp"
#include "granmod/stats/histogram.hpp"
#include "granmod/theory/force_average.hpp"
#include "granmod/workflows/force_fit_report.hpp"

namespace granmod::cli {
namespace {

using nlohmann::ordered_json;
using namespace granmod::stats;

struct FitForcesArguments {
  std::string file;
  std::string column;
  std::string models = "exponential,gamma,weibull,lognormal,mueth";
  std::string tail_min = "1";
  std::string bootstrap = "100";
  std::string seed = "1";
  std::string histogram_path;
  std::string bins = "40";
  std::string format = "table";
  bool quiet = false;
  bool progress = false;
};

std::vector<Family> parse_models(const std::string& text) {
  std::vector<Family> families;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    const std::string name = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    with_option("--models", [&] { families.push_back(parse_family(name)); });
    for (std::size_t k = 0; k + 1 < families.size(); ++k) {
      if (families[k] == families.back()) throw UsageError("--models: '" + name + "' given twice");
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return families;
}

void write_histogram(const std::string& path, const ForceSample& sample, std::size_t bins,
                     const std::vector<ModelFit>& fits) {
  std::vector<std::string> columns{"binning", "left", "right", "center", "count", "density"};
  for (const auto& f : fits) columns.push_back("pdf_" + std::string(to_string(family_of(f.law))));
  Table table(columns);
  for (Binning binning : {Binning::linear, Binning::logarithmic}) {
    for (const auto& bin : histogram(sample.sorted(), bins, binning)) {
      std::vector<std::string> row{binning == Binning::linear ? "linear" : "log",
                                   exact(bin.left),
                                   exact(bin.right),
                                   exact(bin.center),
                                   std::to_string(bin.count),
                                   exact(bin.density)};
      for (const auto& f : fits) row.push_back(exact(pdf(f.law, bin.center)));
      table.add_row(row);
    }
  }
  std::ostringstream csv;
  table.write_csv(csv);
  try {
    io::write_file_atomically(path, csv.str());
  } catch (const std::runtime_error& error) {
    throw UsageError(std::string("--histogram: ") + error.what());
  }
}

// One row a model: its parameters (with their intervals), scores and factor; "*" for the best,
// "out of range" for a fit outside its family's range.
void write_model_table(const std::vector<ModelFit>& fits, std::optional<std::size_t> best) {
  Table table({"model", "parameters", "loglik", "AIC", "BIC", "KS_D", "KS_p", "<f^1/3>", "best"});
  for (std::size_t i = 0; i < fits.size(); ++i) {
    const auto& f = fits[i];
    std::string params;
    for (const auto& p : parameters(f.law)) {
      params += (params.empty() ? "" : " ") + p.name + "=" + rounded(p.value, 5);
      for (const auto& interval : f.intervals) {
        if (interval.name != p.name) continue;
        // Appended piece by piece: GCC 12 warns (-Wrestrict, falsely) on "[" + std::string here.
        params.append("[").append(rounded(interval.low, 4)).append(",").append(rounded(interval.high, 4)).append("]");
      }
    }
    table.add_row({std::string(to_string(family_of(f.law))), params, rounded(f.log_likelihood, 8), rounded(f.aic, 8),
                   rounded(f.bic, 8), rounded(f.ks.statistic, 4), rounded(f.ks.p_value, 3),
                   rounded(stiffness_factor(f.law), 6),
                   best == i ? "*" : (f.outside_range.empty() ? "" : "out of range")});
  }
  table.write_aligned(std::cout);
}

int run_fit_forces(const FitForcesArguments& arguments) {
  const std::string format = parse_choice("--format", arguments.format, {"table", "json"});
  const std::vector<Family> families = parse_models(arguments.models);
  const double tail_min = parse_number("--tail-min", arguments.tail_min);
  if (tail_min < 0) throw UsageError("--tail-min: must be >= 0, got '" + arguments.tail_min + "'");
  BootstrapOptions bootstrap;
  bootstrap.replicas = parse_whole_number("--bootstrap", arguments.bootstrap, 0,
                                          static_cast<double>(limits::largest_bootstrap_replicas));
  bootstrap.seed = parse_seed("--seed", arguments.seed);
  const std::size_t bins = parse_whole_number("--bins", arguments.bins, 1, 1e6);
  if (!arguments.histogram_path.empty()) io::require_writable_file("--histogram", arguments.histogram_path);

  const interop::ColumnData data = interop::read_force_column(arguments.file, arguments.column);
  std::unique_ptr<ForceSample> sample;
  with_option(arguments.file, [&] { sample = std::make_unique<ForceSample>(data.values); });
  if (sample->size() < 2 || sample->degenerate()) {
    throw UsageError(arguments.file + ": column '" + data.column + "' has " + std::to_string(sample->size()) +
                     " positive force(s), all equal; fitting needs at least two different forces");
  }
  const bool terminal = isatty(STDERR_FILENO);
  const bool show_progress = !arguments.quiet && (terminal || arguments.progress) && bootstrap.replicas > 0;
  if (show_progress) {
    // On a terminal one line rewritten; in a batch log a line each tenth.
    bootstrap.progress = [terminal](std::size_t done, std::size_t total) {
      if (terminal && (done % 5 == 0 || done == total)) {
        std::cerr << "\rbootstrap " << done << "/" << total << (done == total ? "\n" : "") << std::flush;
      } else if (!terminal && (done * 10 / total != (done - 1) * 10 / total || done == total)) {
        std::cerr << "bootstrap " << done << "/" << total << "\n";
      }
    };
  }
  const workflows::ForceFitReport report =
      workflows::fit_force_sample(*sample, data.values, families, bootstrap, tail_min);
  const std::vector<ModelFit>& fits = report.fits;
  const std::optional<std::size_t> best = report.best;
  const std::vector<std::string>& warnings = report.warnings;
  const double sample_factor = report.sample_factor;
  if (!arguments.histogram_path.empty()) write_histogram(arguments.histogram_path, *sample, bins, fits);

  if (format == "json") {
    ordered_json out = {{"file", arguments.file}, {"file_format", data.file_format}, {"column", data.column}};
    out.update(workflows::force_fit_json(*sample, report));
    out["parameters"] = {{"models", arguments.models},
                         {"tail_min", tail_min},
                         {"bootstrap", bootstrap.replicas},
                         {"seed", bootstrap.seed},
                         {"ci_level", bootstrap.level},
                         {"histogram", arguments.histogram_path},
                         {"bins", bins},
                         {"granmod_version", GRANMOD_VERSION}};
    std::cout << out.dump(2) << '\n';
    return 0;
  }
  for (const auto& warning : warnings) std::cerr << "warning: " << warning << '\n';
  std::cout << "# " << arguments.file << " (" << data.file_format << "), column '" << data.column
            << "': n = " << sample->size() << " positive forces, mean " << exact(sample->mean_force())
            << " (file units); fits are of f = P / mean\n";
  std::cout << "# KS p-values use fitted parameters and are conservative (Lilliefors)";
  if (bootstrap.replicas > 0) {
    std::cout << "; intervals: 95 % percentile bootstrap, " << bootstrap.replicas << " replicas, seed "
              << bootstrap.seed;
  }
  std::cout << "\n";
  write_model_table(fits, best);
  if (const auto& tail = report.tail) {
    std::cout << "tail f > " << exact(tail->f_min) << ": beta = " << rounded(tail->beta, 5) << " +- "
              << rounded(tail->standard_error, 3) << " (n = " << tail->count << ")\n";
  }
  std::cout << "stiffness factor <f^1/3>: sample " << rounded(sample_factor, 6) << ", best model "
            << (best ? rounded(stiffness_factor(fits[*best].law), 6) : std::string("none (every fit out of range)"))
            << ", exponential " << rounded(theory::stiffness_factor_exponential(), 6) << "\n";
  return 0;
}

}  // namespace

Command fit_forces_command() {
  auto arguments = std::make_shared<FitForcesArguments>();
  Command command(
      "fit-forces",
      "Fit the distribution of normal contact forces in FILE. Forces are normalised by their\n"
      "mean, f = P / Pbar; exact zeros are counted and left out. Each model is fitted by maximum\n"
      "likelihood and scored by log-likelihood, AIC, BIC and Kolmogorov-Smirnov; the lowest AIC\n"
      "within its family's range is 'best'. Its stiffness factor <f^1/3> is what `granmod predict` averages K_N with\n"
      "(SPEC 3; exponential forces give Gamma(4/3) = 0.89298).");
  command
      .option("FILE", arguments->file,
              "CSV or whitespace-separated text with a header line ('#' lines skipped), or a "
              "LAMMPS 'dump local' file (its last snapshot)")
      .required();
  command.option("--column", arguments->column,
                 "Column by header name or 1-based index; default: the first whose name holds 'force' (or is fn, "
                 "f_n, p); in a LAMMPS dump local of [index] patom1 patom2 force p1 p2 p3 (what import --contacts "
                 "reads), its force; else the first numeric column not of whole numbers only (ids). A dump local's "
                 "column of whole numbers only is refused");
  command
      .option("--models", arguments->models,
              "Comma-separated: exponential, gamma, weibull, lognormal, mueth "
              "(a (1 - b e^-f^2) e^-beta f, Mueth et al. 1998)")
      .show_default();
  command.option("--tail-min", arguments->tail_min, "Exponential tail fit over f > F (normalised force), F >= 0")
      .show_default();
  command.option("--bootstrap", arguments->bootstrap, "Bootstrap replicas for the 95 % parameter intervals (0: none)")
      .show_default();
  command.option("--seed", arguments->seed, "Seed of the bootstrap resampling (mt19937_64)").show_default();
  command.option("--histogram", arguments->histogram_path,
                 "Write a CSV of linear and logarithmic density histograms of f, with each fitted "
                 "density at the bin centres (columns binning,left,right,center,count,density,pdf_*)");
  command.option("--bins", arguments->bins, "Bins per histogram").show_default();
  command.option("--format", arguments->format, "table or json").show_default();
  command.flag("--quiet", arguments->quiet, "No progress on stderr (it shows on a terminal, or with --progress)");
  command.flag("--progress", arguments->progress,
               "Bootstrap progress on stderr even when it is not a terminal: a line each tenth (batch logs)");
  command.run = [arguments] { return run_fit_forces(*arguments); };
  return command;
}

}  // namespace granmod::cli
