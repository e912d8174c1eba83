// granmod fit-theory: the closed form recalibrated on a sweep's packings (issue 25; stats/theory_fit.hpp).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/base/errors.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/writable.hpp"
#include "granmod/stats/theory_fit.hpp"
#include "granmod/workflows/refit_file.hpp"
#include "sweep_point.hpp"

namespace granmod::cli {
namespace {

using nlohmann::ordered_json;
using stats::CalibrationPoint;
using theory::RefitForm;

struct FitTheoryArguments {
  std::string folder;
  std::string form = "paper";
  bool constrained = false;
  std::string bootstrap = "1000";
  std::string seed = "1";
  std::string out;
  std::string format = "table";
};

struct SweepPoint {
  std::string name;  // the point file's stem
  CalibrationPoint calibration;
};

struct SweepData {
  std::vector<SweepPoint> points;     // converged ones
  std::vector<std::string> excluded;  // not converged
  ordered_json settings;              // sweep.json's, when there
};

double row_number(const ordered_json& row, const char* key, const std::string& file) {
  if (!row.contains(key) || !row[key].is_number()) {
    throw UsageError("SWEEP_DIR: " + file + ": the row has no number '" + key + "'");
  }
  return row[key].get<double>();
}

// A row's number in its physical range [low, high] (open below when `open_low`), named on refusal.
double row_number_in(const ordered_json& row, const char* key, const std::string& file, double low, double high,
                     bool open_low) {
  const double value = row_number(row, key, file);
  if (!(std::isfinite(value) && (open_low ? value > low : value >= low) && value <= high)) {
    throw UsageError("SWEEP_DIR: " + file + ": '" + key + "' is " + exact(value) + ", outside " +
                     (open_low ? "(" : "[") + exact(low) + ", " + exact(high) + "]");
  }
  return value;
}

// The packings of a sweep: its point files (DIR/points/*.json, as `granmod sweep` writes them).
SweepData read_sweep(const std::string& folder) {
  namespace fs = std::filesystem;
  const fs::path points_folder = fs::path(folder) / "points";
  std::error_code error;
  if (!fs::is_directory(folder, error)) throw UsageError("SWEEP_DIR: " + folder + " is not a folder");
  if (!fs::is_directory(points_folder, error)) {
    throw UsageError("SWEEP_DIR: " + folder + " has no points/ folder (the point files granmod sweep writes)");
  }
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(points_folder)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  SweepData data;
  for (const auto& path : files) {
    const std::string text = read_input_file(path.string(), "SWEEP_DIR: ");
    ordered_json document;
    try {
      document = with_current_names(ordered_json::parse(text));
    } catch (const nlohmann::json::exception&) {
      throw UsageError("SWEEP_DIR: " + path.string() + " is not JSON");
    }
    if (!document.is_object() || !document.contains("row") || !document["row"].is_object()) {
      throw UsageError("SWEEP_DIR: " + path.string() + " is not a sweep point file (no 'row')");
    }
    const ordered_json& row = document["row"];
    const std::string file = path.string();
    if (row.contains("converged") && row["converged"] == false) {
      data.excluded.push_back(path.stem().string());
      continue;
    }
    const double scale = row_number(row, "modulus_scale_Pa", file);
    if (!(scale > 0)) throw UsageError("SWEEP_DIR: " + file + ": modulus_scale_Pa must be > 0");
    CalibrationPoint point;
    point.z_star = row_number(row, "Z_star", file);
    point.bulk = row_number(row, "bulk_Pa", file) / scale;
    point.shear = row_number(row, "shear_12_Pa", file) / scale;
    point.stiffness_ratio = row_number_in(row, "stiffness_ratio", file, 0, 1, true);
    point.pressure = row_number_in(row, "p0_Pa", file, 0, INFINITY, true);
    point.friction = row_number_in(row, "mu_prep", file, 0, INFINITY, false);
    const double seed = row_number_in(row, "seed", file, 0, largest_exact_whole, false);
    if (seed != std::floor(seed)) throw UsageError("SWEEP_DIR: " + file + ": 'seed' is " + exact(seed) + ", not whole");
    point.seed = static_cast<std::uint64_t>(seed);
    data.points.push_back({path.stem().string(), point});
  }
  if (data.points.empty()) throw UsageError("SWEEP_DIR: " + points_folder.string() + " holds no converged point");
  std::ifstream settings((fs::path(folder) / "sweep.json").string());
  if (settings) {
    try {
      const auto sweep = ordered_json::parse(settings);
      if (sweep.contains("settings")) data.settings = sweep["settings"];
    } catch (const nlohmann::json::exception&) {
    }
  }
  return data;
}

ordered_json summary_json(const stats::ErrorSummary& s) {
  return {{"median", s.median}, {"worst", s.worst}, {"points", s.points}};
}
ordered_json errors_json(const stats::ModuliErrors& e) {
  return {{"bulk", summary_json(e.bulk)}, {"shear", summary_json(e.shear)}};
}

// One model's errors: in sample, and held out by seed and by p0.
struct ModelReport {
  std::string name;
  std::size_t coefficients;
  stats::ModuliErrors in_sample;
  std::optional<stats::CrossValidation> by_seed, by_pressure;  // none for the published coefficients
  std::string failure;  // why a form other than the chosen one could not be fitted
};

ModelReport refit_report(const std::vector<CalibrationPoint>& points, RefitForm form, bool constrained,
                         const stats::ModuliErrors& in_sample) {
  ModelReport report{std::string(theory::refit_form_name(form)) + "_refit",
                     theory::refit_coefficient_count(form) - (constrained ? 1 : 0),
                     in_sample,
                     {},
                     {},
                     {}};
  report.by_seed = stats::cross_validate(points, form, constrained, stats::GroupBy::seed);
  report.by_pressure = stats::cross_validate(points, form, constrained, stats::GroupBy::pressure);
  return report;
}

ordered_json report_json(const ModelReport& r) {
  if (!r.failure.empty()) return {{"model", r.name}, {"failure", r.failure}};
  ordered_json out = {
      {"model", r.name}, {"free_coefficients", r.coefficients}, {"in_sample", errors_json(r.in_sample)}};
  for (const auto& [key, cv] : {std::pair{"held_out_by_seed", r.by_seed}, std::pair{"held_out_by_p0", r.by_pressure}}) {
    if (!cv) continue;
    out[key] = errors_json(cv->held_out);
    out[key]["folds"] = cv->folds;
    out[key]["skipped_folds"] = cv->skipped_folds;
  }
  return out;
}

std::string percent(const stats::ErrorSummary& s) {
  if (s.points == 0) return "-";
  return rounded(100 * s.median, 3) + " / " + rounded(100 * s.worst, 3);
}

// The refit of the chosen form (with its bootstrap), and the error reports of every model: the
// published coefficients, then the paper and scaling refits (the one not chosen for comparison).
struct FitOutcome {
  stats::TheoryFit fit;
  std::vector<ModelReport> reports;
};

FitOutcome fit_with_reports(const std::vector<CalibrationPoint>& points, RefitForm form, bool constrained,
                            const stats::TheoryFitOptions& options, const std::string& folder) {
  FitOutcome outcome;
  stats::TheoryFit& fit = outcome.fit;
  std::vector<ModelReport>& reports = outcome.reports;
  as_input_error(
      [&] {
        fit = stats::fit_theory(points, options);
        const auto published = theory::paper_coefficients(points.front().stiffness_ratio, fit.theory.range);
        reports.push_back(
            {"paper_published", 0, stats::summarise(stats::relative_residuals(published, points)), {}, {}, {}});
        for (const RefitForm other : {RefitForm::paper, RefitForm::scaling}) {
          if (other == form) {
            reports.push_back(refit_report(points, other, constrained, fit.in_sample));
            continue;
          }
          try {  // the other form is for comparison: too few packings for it is no error
            const auto in_sample = stats::summarise(
                stats::relative_residuals(stats::fit_coefficients(points, other, constrained), points));
            reports.push_back(refit_report(points, other, constrained, in_sample));
          } catch (const InvalidArgument& error) {
            reports.push_back({std::string(theory::refit_form_name(other)) + "_refit", 0, {}, {}, {}, error.what()});
          }
        }
      },
      "SWEEP_DIR " + folder + ": ");
  return outcome;
}

// The document of `--format json` and `--out`: the refit file that `predict --brackets` reads,
// with its intervals, errors, points and band.
ordered_json fit_theory_json(const SweepData& data, const std::vector<CalibrationPoint>& points,
                             const FitOutcome& outcome, bool constrained, const stats::TheoryFitOptions& options,
                             const std::string& folder) {
  const stats::TheoryFit& fit = outcome.fit;
  ordered_json document = workflows::refit_json(fit.theory);
  document["constrained"] = constrained;
  document["normalisation"] =
      "phi (1 - x0) <K_N> / (pi d), <K_N> with exponential forces (the sweep's modulus_scale); Z = Z*";
  auto modulus_json = [&](const std::vector<double>& c, const stats::CoefficientIntervals& intervals) {
    return ordered_json{{"coefficients", c}, {"low", intervals.low}, {"high", intervals.high}};
  };
  document["bulk"] = modulus_json(fit.theory.bulk, fit.bulk_intervals);
  document["shear"] = modulus_json(fit.theory.shear, fit.shear_intervals);
  document["bootstrap"] = {{"replicas", options.bootstrap_replicas},
                           {"fitted", fit.bulk_intervals.replicas},
                           {"seed", options.seed},
                           {"interval", "95 %, percentiles 2.5 and 97.5 over packings drawn with replacement"}};
  ordered_json models = ordered_json::array();
  for (const auto& r : outcome.reports) models.push_back(report_json(r));
  document["errors"] = models;
  ordered_json rows = ordered_json::array();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const auto fitted = theory::refit_normalised(fit.theory, p.z_star);
    rows.push_back({{"point", data.points[i].name},
                    {"mu_prep", p.friction},
                    {"p0", p.pressure},
                    {"seed", p.seed},
                    {"Z_star", p.z_star},
                    {"bulk_measured", p.bulk},
                    {"bulk_fit", fitted.bulk},
                    {"bulk_error", fit.residuals[i].bulk},
                    {"shear_measured", p.shear},
                    {"shear_fit", fitted.shear},
                    {"shear_error", fit.residuals[i].shear}});
  }
  document["data"] = {{"sweep", folder},
                      {"points", points.size()},
                      {"excluded_not_converged", data.excluded},
                      {"settings", data.settings}};
  document["points"] = rows;
  ordered_json band = ordered_json::array();
  for (const auto& b : fit.band) {
    band.push_back({{"Z_star", b.z},
                    {"bulk_fit", b.fit.bulk},
                    {"bulk_low", b.low.bulk},
                    {"bulk_high", b.high.bulk},
                    {"shear_fit", b.fit.shear},
                    {"shear_low", b.low.shear},
                    {"shear_high", b.high.shear}});
  }
  document["band"] = band;
  document["granmod_version"] = GRANMOD_VERSION;
  return document;
}

// The table of `--format table`.
void print_fit_theory(const SweepData& data, const std::vector<CalibrationPoint>& points, const FitOutcome& outcome,
                      RefitForm form, bool constrained, const stats::TheoryFitOptions& options,
                      const std::string& folder) {
  const stats::TheoryFit& fit = outcome.fit;
  const auto& range = fit.theory.range;
  std::cout << "# granmod fit-theory " << folder << ": " << points.size() << " packings"
            << (data.excluded.empty() ? "" : " (" + std::to_string(data.excluded.size()) + " not converged, left out)")
            << ", Z* " << rounded(range.z_min, 4) << " to " << rounded(range.z_max, 4) << ", p0 "
            << rounded(range.pressure_min, 3) << " to " << rounded(range.pressure_max, 3) << " Pa, mu_prep "
            << rounded(range.friction_min, 3) << " to " << rounded(range.friction_max, 3) << ", K_T/K_N "
            << rounded(fit.theory.stiffness_ratio, 4) << (constrained ? ", held to average strain at Z = 22/3" : "")
            << "\n# |fit - measured| / measured in %, median / worst; held out: leave-one-group-out "
               "(each seed, each p0, predicted by a fit to the rest)\n";
  Table errors({"model", "coefficients", "bulk_in_sample", "bulk_held_out_seed", "bulk_held_out_p0", "shear_in_sample",
                "shear_held_out_seed", "shear_held_out_p0"});
  for (const auto& r : outcome.reports) {
    if (!r.failure.empty()) {
      errors.add_row({r.name, "not fitted", "-", "-", "-", "-", "-", "-"});
      continue;
    }
    auto held = [](const std::optional<stats::CrossValidation>& cv, bool bulk) {
      if (!cv) return std::string("-");
      if (cv->folds == 0) return std::string("(no fold)");
      return percent(bulk ? cv->held_out.bulk : cv->held_out.shear);
    };
    errors.add_row({r.name, r.name == "paper_published" ? "published" : std::to_string(r.coefficients),
                    percent(r.in_sample.bulk), held(r.by_seed, true), held(r.by_pressure, true),
                    percent(r.in_sample.shear), held(r.by_seed, false), held(r.by_pressure, false)});
  }
  errors.write_aligned(std::cout);
  for (const auto& r : outcome.reports)
    if (!r.failure.empty()) std::cout << "# " << r.name << " not fitted: " << r.failure << '\n';
  std::cout << "\n# " << theory::refit_form_name(form) << "_refit coefficients over phi (1 - x0) <K_N> / (pi d), "
            << "95 % bootstrap intervals (" << fit.bulk_intervals.replicas << " of " << options.bootstrap_replicas
            << " replicas fitted, seed " << options.seed << ")\n";
  Table coefficients({"modulus", "term", "value", "low", "high"});
  const auto terms = workflows::refit_term_names(form);
  for (const auto& [name, c, intervals] : {std::tuple{"bulk", &fit.theory.bulk, &fit.bulk_intervals},
                                           std::tuple{"shear", &fit.theory.shear, &fit.shear_intervals}}) {
    for (std::size_t k = 0; k < c->size(); ++k) {
      const bool has = k < intervals->low.size();
      coefficients.add_row({name, terms[k], rounded((*c)[k], 6), has ? rounded(intervals->low[k], 4) : "-",
                            has ? rounded(intervals->high[k], 4) : "-"});
    }
  }
  coefficients.write_aligned(std::cout);
}

int run_fit_theory(const FitTheoryArguments& a) {
  const RefitForm form = theory::refit_form_from_name(parse_choice("--form", a.form, {"paper", "scaling"}));
  stats::TheoryFitOptions options;
  options.form = form;
  options.constrained = a.constrained;
  options.bootstrap_replicas = static_cast<int>(parse_whole_number("--bootstrap", a.bootstrap, 0, 1e6));
  options.seed = parse_seed("--seed", a.seed);
  const std::string format = parse_choice("--format", a.format, {"table", "json"});
  if (!a.out.empty()) io::require_writable_file("--out", a.out);
  const SweepData data = read_sweep(a.folder);
  std::vector<CalibrationPoint> points;
  for (const auto& p : data.points) points.push_back(p.calibration);
  const FitOutcome outcome = fit_with_reports(points, form, a.constrained, options, a.folder);
  const ordered_json document = fit_theory_json(data, points, outcome, a.constrained, options, a.folder);
  if (!a.out.empty()) io::write_file_atomically(a.out, document.dump(2) + "\n");
  if (format == "json") {
    std::cout << document.dump(2) << '\n';
    return 0;
  }
  print_fit_theory(data, points, outcome, form, a.constrained, options, a.folder);
  if (!a.out.empty()) std::cout << "# written to " << a.out << '\n';
  return 0;
}

}  // namespace

Command fit_theory_command() {
  auto a = std::make_shared<FitTheoryArguments>();
  Command command("fit-theory",
                  "Fit the closed form to a sweep's packings (SWEEP_DIR/points/*.json from granmod sweep): the\n"
                  "measured Theta and G over phi (1 - x0) <K_N> / (pi d) against each packing's Z*, by least\n"
                  "squares on relative errors. Forms: paper (the pair-fluctuation brackets' a Z + b/Z^3 + c/Z^2\n"
                  "+ d/Z + e, bulk and shear), scaling (average strain times k0 + k1 (Z* - 4)). Reports both\n"
                  "forms and the paper's published coefficients side by side: in-sample error and the error on\n"
                  "held-out packings (leave one seed out, leave one p0 out); the chosen form's coefficients with\n"
                  "95 % bootstrap intervals over packings. --out writes the refit file for predict --brackets\n"
                  "and probe --ladder --brackets.");
  command.option("SWEEP_DIR", a->folder, "Folder of a granmod sweep (its points/ are read)").required();
  command.option("--form", a->form, "paper or scaling: the form written to --out and given coefficients")
      .show_default();
  command.flag("--constrained", a->constrained,
               "Hold both moduli to their average-strain values at Z = 22/3 (one coefficient fewer each)");
  command.option("--bootstrap", a->bootstrap, "Bootstrap replicas for the intervals, in [0, 1e6]").show_default();
  command.option("--seed", a->seed, "Seed of the bootstrap").show_default();
  command.option("--out", a->out, "Refit file to write (JSON)");
  command.option("--format", a->format, "table or json (the refit file's document on stdout)").show_default();
  command.run = [a] { return run_fit_theory(*a); };
  return command;
}

}  // namespace granmod::cli
