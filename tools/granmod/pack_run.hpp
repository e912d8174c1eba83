#pragma once
// What `granmod pack` does once its options are checked: prepare the packing, write it with its
// provenance, and return the summary it prints as JSON. Shared by the command and the Python
// module, so that both write the same file.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "granmod/dem/measure.hpp"
#include "granmod/dem/prepare.hpp"
#include "granmod/interop/import.hpp"

namespace granmod::cli {

/// The state's measures as `pack` and `advance` report them.
nlohmann::ordered_json measurement_json(const dem::Measurement& m);

/// What setting springs from a contact dump found, as `import` and the Python module report it.
nlohmann::ordered_json spring_report_json(const interop::SpringReport& report);

/// The options of a preparation as the provenance of its packing file records them (`pack`'s
/// "parameters"; `sweep` writes the same).
nlohmann::ordered_json preparation_parameters_json(const dem::PreparationOptions& options);

/// Prepares the packing and writes it to `out` (atomically); returns the summary (measures,
/// steps, seconds, parameters), which the file's provenance holds too. On a blow-up the last
/// good state is saved to OUT.last-good.json and std::runtime_error says so. `checkpoints`
/// (prepare.hpp): where its checkpoints go, and the one it resumes from.
nlohmann::ordered_json make_packing(const dem::PreparationOptions& options, const std::string& out,
                                    const std::function<void(const dem::PreparationProgress&)>& progress = {},
                                    const dem::PreparationCheckpoints& checkpoints = {});

}  // namespace granmod::cli
