#pragma once
// The frame of a preparation's checkpoint (prepare.hpp, PreparationCheckpoints): a header, the
// options it was made with, then what the preparation writes (where it stands, the engine's
// state), and a checksum of all that (FNV-1a), so that a file cut short or changed is refused
// rather than resumed.
#include <string>

#include "granmod/dem/preparation_options.hpp"
#include "granmod/dem/state_stream.hpp"

namespace granmod::dem {

/// Starts a checkpoint: the header and every option the run's bits depend on (threads aside).
void write_checkpoint_header(StateWriter& state, const PreparationOptions& options);

/// The checkpoint's bytes with their checksum appended.
std::string sealed(const StateWriter& state);

/// The reader of a checkpoint after its header, once its checksum, build and options are
/// checked; throws InvalidArgument naming `source` and what differs. `bytes` must outlive it.
StateReader open_checkpoint(const std::string& bytes, const std::string& source, const PreparationOptions& options);

}  // namespace granmod::dem
