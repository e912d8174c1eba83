#pragma once
// What `granmod pack` does once its options are checked: prepare the packing, write it with its
// provenance, and return the summary it prints as JSON. Shared by the command and the Python
// module, so that both write the same file.
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "granmod/dem/measurement.hpp"
#include "granmod/dem/prepare.hpp"
#include "granmod/interop/import.hpp"

namespace granmod::workflows {

/// The state's measures as `pack` and `advance` report them.
nlohmann::ordered_json measurement_json(const dem::Measurement& m);

/// What setting springs from a contact dump found, as `import` and the Python module report it.
nlohmann::ordered_json spring_report_json(const interop::SpringReport& report);

/// A size distribution as the provenance records it: its kind, its parameters and its range (m).
nlohmann::ordered_json sizes_json(const dem::SizeDistribution& sizes);
/// A grain material: its preset's name ("custom" for none), shear modulus (Pa), Poisson ratio,
/// density (kg/m^3).
nlohmann::ordered_json material_json(const dem::GrainMaterial& material);

/// The options of a preparation as the provenance of its packing file records them (`pack`'s
/// "parameters"; `sweep` writes the same).
nlohmann::ordered_json preparation_parameters_json(const dem::PreparationOptions& options);

/// A packing made and written: the preparation's outcome, the options as its file records them,
/// and the seed of its gas (none for a preparation from a given state).
struct MadePacking {
  dem::PreparationResult result;
  nlohmann::ordered_json parameters;  // preparation_parameters_json of the options
  std::optional<std::uint64_t> seed;
  std::string file_text;  // the packing file (dem::packing_text), written to `out` where given
};

/// The summary `pack --format json` prints and the packing file's provenance holds: the
/// measures, converged, the counts, the seconds, the seed, the law and the parameters.
nlohmann::ordered_json to_json(const MadePacking& made);

/// The packing file's provenance: the command and to_json(made).
std::string provenance_json(const MadePacking& made);

/// Prepares the packing and writes it to `out` (atomically; not written when `out` is empty)
/// with provenance_json(made). On a blow-up the last good state is saved to
/// OUT.last-good.json and std::runtime_error says so. `checkpoints` (prepare.hpp): where its checkpoints go, and the
/// one it resumes from.
MadePacking make_packing(const dem::PreparationOptions& options, const std::string& out,
                         const std::function<void(const dem::PreparationProgress&)>& progress = {},
                         const dem::PreparationCheckpoints& checkpoints = {});

}  // namespace granmod::workflows
