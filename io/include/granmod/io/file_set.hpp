#pragma once
// Files of one result written into a folder as a set (a LAMMPS deck and its probe.json, a
// packing's VTK files): staged in full, then moved in together, so that a reader never finds a
// new file beside an old one of another run. While they move, a marker file says so.
#include <string>
#include <utility>
#include <vector>

namespace granmod::io {

/// The marker a set's commit leaves in its folder until every file is in place; a reader that
/// finds it is looking at a set cut short (a killed writer) and should refuse it.
inline constexpr const char* incomplete_set_marker = ".granmod-incomplete";

class FileSet {
 public:
  /// `folder` need not exist: commit creates it. `family` names every file a writer of this kind
  /// may leave there; those of an earlier set that this one does not rewrite are removed with it.
  explicit FileSet(std::string folder, std::vector<std::string> family = {});

  void add(const std::string& name, std::string contents);

  /// Writes each file in a staging folder inside `folder` (fsynced), places the marker, removes
  /// the family's files that this set lacks, renames each staged file into place, then removes
  /// the marker and the staging folder. Throws std::runtime_error naming the path and the
  /// system's reason; the files already there stay as they were unless the renames had begun.
  void commit();

 private:
  std::string folder_;
  std::vector<std::string> family_;
  std::vector<std::pair<std::string, std::string>> files_;
};

/// True when `folder` holds the marker of a set whose commit did not finish.
bool holds_incomplete_set(const std::string& folder);

}  // namespace granmod::io
