#pragma once
// The tables `granmod sweep` writes into its folder: from the point files (sweep.csv, sweep.md,
// ladder.csv) and from the theory alone (theory_curve.csv).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

namespace granmod::cli {

/// sweep.csv, sweep.md and ladder.csv from `points` (each {"row": ..., "ladder": [...]}), sorted
/// by mu_prep, p0 and seed; written atomically; nothing when there are no points.
void write_tables(const std::filesystem::path& out, const std::vector<nlohmann::ordered_json>& points);

/// theory_curve.csv: the normalised moduli of SPEC 2 and 4 over Z in [4, 22/3], for the figures.
void write_theory_curve(const std::filesystem::path& out);

}  // namespace granmod::cli
