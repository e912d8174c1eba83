#include "sweep_tables.hpp"

#include <algorithm>
#include <sstream>
#include <tuple>
#include <vector>

#include "cli_support.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/theory/fluctuation.hpp"
#include "granmod/theory/prediction.hpp"

namespace granmod::cli {

using nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {

std::string csv_cell(const ordered_json& value) {
  if (value.is_number_float()) return exact(value.get<double>());
  if (value.is_string()) {
    const std::string s = value.get<std::string>();
    return s.find_first_of(",\"\n") == std::string::npos ? s : "\"" + s + "\"";  // no quotes in our strings
  }
  return value.dump();
}

// A failed rung's moduli are NaN, which JSON stores as null: an empty CSV cell.
std::string number_or_empty(const ordered_json& value) { return value.is_number() ? exact(value.get<double>()) : ""; }

}  // namespace

// The tables, rebuilt from every point file present (sorted by mu_prep, p0, seed).
void write_tables(const fs::path& out, const std::vector<ordered_json>& points) {
  if (points.empty()) return;
  std::vector<const ordered_json*> sorted;
  for (const auto& p : points) sorted.push_back(&p);
  std::sort(sorted.begin(), sorted.end(), [](const ordered_json* a, const ordered_json* b) {
    const auto& x = (*a)["row"];
    const auto& y = (*b)["row"];
    return std::make_tuple(x["mu_prep"].get<double>(), x["p0_Pa"].get<double>(), x["seed"].get<std::uint64_t>()) <
           std::make_tuple(y["mu_prep"].get<double>(), y["p0_Pa"].get<double>(), y["seed"].get<std::uint64_t>());
  });
  std::vector<std::string> columns;
  for (const auto& [name, value] : (*sorted.front())["row"].items()) {
    if (name != "ladder_error") columns.push_back(name);
  }
  std::ostringstream csv;
  for (std::size_t c = 0; c < columns.size(); ++c) csv << (c ? "," : "") << columns[c];
  csv << '\n';
  for (const auto* p : sorted) {
    const auto& row = (*p)["row"];
    for (std::size_t c = 0; c < columns.size(); ++c)
      csv << (c ? "," : "") << (row.contains(columns[c]) ? csv_cell(row[columns[c]]) : "");
    csv << '\n';
  }
  io::write_file_atomically((out / "sweep.csv").string(), csv.str());

  std::ostringstream md;
  md << "| mu_prep | p0 (Pa) | seed | phi | Z* | x0 | bulk (MPa) | bulk / AS | bulk / FL exp | bulk / FL meas "
        "| shear_12 (MPa) | shear_12 / AS | shear_12 / FL exp | shear_12 / FL meas | zeta vol | chi vol | zeta shear "
        "| chi shear | s |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto* p : sorted) {
    const auto& r = (*p)["row"];
    auto v = [&](const char* key, int digits) { return rounded(r[key].get<double>(), digits); };
    md << "| " << v("mu_prep", 3) << " | " << v("p0_Pa", 3) << " | " << r["seed"].get<std::uint64_t>() << " | "
       << v("phi", 4) << " | " << v("Z_star", 4) << " | " << v("rattler_fraction", 3) << " | "
       << rounded(r["bulk_Pa"].get<double>() / 1e6, 4) << " | " << v("bulk_over_as", 3) << " | "
       << v("bulk_over_fl_exp", 3) << " | " << v("bulk_over_fl_measured", 3) << " | "
       << rounded(r["shear_12_Pa"].get<double>() / 1e6, 4) << " | " << v("shear_12_over_as", 3) << " | "
       << v("shear_12_over_fl_exp", 3) << " | " << v("shear_12_over_fl_measured", 3) << " | " << v("zeta_volume", 3)
       << " | " << v("chi_volume", 3) << " | " << v("zeta_shear", 3) << " | " << v("chi_shear", 3) << " | "
       << v("point_seconds", 3) << " |\n";
  }
  md << "\nAS: average strain, exponential forces (SPEC 2, 3). FL exp, FL meas: pair fluctuation (SPEC 4) with "
        "exponential forces and with the packing's own forces (an isotropic medium's shear). Measured bulk "
        "modulus from the volume probe, shear_12 (C66, dsigma_12/dgamma_12) from the shear probe (SPEC 5); zeta "
        "and chi as mean of ratios; s: wall seconds for the point.\n";
  io::write_file_atomically((out / "sweep.md").string(), md.str());

  std::ostringstream ladder;
  ladder << "mu_prep,p0_Pa,seed,Z_star,model,bulk_Pa,shear_iso_Pa,seconds,bulk_error,shear_iso_error\n";
  for (const auto* p : sorted) {
    const auto& r = (*p)["row"];
    for (const auto& rung : (*p)["ladder"]) {
      ladder << exact(r["mu_prep"].get<double>()) << ',' << exact(r["p0_Pa"].get<double>()) << ','
             << r["seed"].get<std::uint64_t>() << ',' << exact(r["Z_star"].get<double>()) << ','
             << rung["model"].get<std::string>() << ',' << number_or_empty(rung["bulk"]) << ','
             << number_or_empty(rung["shear_iso"]) << ',' << number_or_empty(rung["seconds"]) << ','
             << number_or_empty(rung["bulk_error"]) << ',' << number_or_empty(rung["shear_iso_error"]) << '\n';
    }
  }
  io::write_file_atomically((out / "ladder.csv").string(), ladder.str());
}

// The theory's normalised moduli over Z in [4, 22/3] (SPEC 2, 4), for the figures' curves.
void write_theory_curve(const fs::path& out) {
  std::ostringstream csv;
  csv << "Z,bulk_as,shear_iso_as,bulk_fl,shear_iso_fl\n";
  for (int k = 0; k <= 100; ++k) {
    theory::PredictionRequest request;
    const double z = theory::fluctuation_z_min + (theory::fluctuation_z_max - theory::fluctuation_z_min) * k / 100.0;
    request.packing = theory::PackingState::counting_every_particle(z, 0.6);
    const auto n = theory::predict(request).normalised;
    csv << exact(z) << ',' << exact(n.average_strain.bulk) << ',' << exact(n.average_strain.shear) << ','
        << exact(n.fluctuation.bulk) << ',' << exact(n.fluctuation.shear) << '\n';
  }
  io::write_file_atomically((out / "theory_curve.csv").string(), csv.str());
}

}  // namespace granmod::cli
