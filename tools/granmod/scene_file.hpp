#pragma once
// A scene file (issue 43): the options a run needs, written once in TOML and given to any
// command with --scene FILE; the command line's flags override it. Keys are the options' names
// ("size_ratio" for --size-ratio), in any table ([material], [sizes], [preparation],
// [probe], [sweep], for the reader's sake); two read otherwise: [material] preset (--material)
// and [sizes] kind (--sizes). Arrays are comma lists (sweep's mu_prep = [0, 0.3]); a path
// (radii, brackets, from) is relative to the file's folder.
#include <string>
#include <vector>

#include "commands.hpp"

namespace granmod::cli {

/// --scene FILE or --config FILE (the same reader, the name every command takes) as given.
struct SceneFileArgument {
  std::string option;  // "--scene" or "--config"; empty when neither is given
  std::string path;
};
/// Where --scene FILE or --config FILE sits on the command line after the command's name.
/// Throws UsageError for one with no value.
SceneFileArgument scene_file_argument(int argc, char** argv);

/// Sets the options of `command` that `path` gives (before the command line is parsed, so
/// that its flags win). A key that names an option of some other command is left for it; a key
/// that names none, a value of the wrong kind, or a file TOML cannot read is a UsageError
/// naming FILE:LINE and the key.
void apply_scene_file(const SceneFileArgument& file, Command& command, const std::vector<Command>& commands);

}  // namespace granmod::cli
