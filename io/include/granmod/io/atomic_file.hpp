#pragma once
// Files that are either absent or whole: a killed run never leaves half a result behind. The
// one writer every file of granmod goes through (packings, sweep points, tables).
#include <string>

namespace granmod::io {

/// Writes `contents` to `path` through a temporary file in the same folder
/// (`path.tmp.<pid>`): write, fsync, rename over `path`, fsync the folder. Throws
/// std::runtime_error naming the path and the system's reason on failure, and removes the
/// temporary file then. Temporaries of `path` left by writers that were killed (`path.tmp.<pid>`
/// of a process that no longer runs) are removed first.
void write_file_atomically(const std::string& path, const std::string& contents);

/// Removes the entries of `folder` named PREFIX<pid> (files or folders) whose process no longer
/// runs: what killed writers left, never a result.
void remove_left_by_gone_writers(const std::string& folder, const std::string& prefix);

/// Moves a finished file into place the same way (fsync it, rename, fsync the folder).
void publish_file(const std::string& temporary, const std::string& path);

}  // namespace granmod::io
