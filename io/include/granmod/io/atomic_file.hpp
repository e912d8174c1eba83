#pragma once
// Files that are either absent or whole: a killed run never leaves half a result behind. The
// one writer every file of granmod goes through (packings, sweep points, tables).
#include <string>

namespace granmod::io {

/// This process among the writers that may share a folder: "<pid>@<host>", since on a cluster's
/// shared file system two machines' processes can have one pid.
std::string writer_tag();

/// Writes `contents` to `path` through a temporary file in the same folder
/// (`path.tmp.<pid>@<host>`): write, fsync, rename over `path`, fsync the folder. Throws
/// std::runtime_error naming the path and the system's reason on failure, and removes the
/// temporary file then. Temporaries of `path` left by writers of this host that were killed
/// (`path.tmp.<pid>@<host>`, or `path.tmp.<pid>`, of a process that no longer runs) are removed
/// first; another host's are its own to judge. "-" writes to standard output.
void write_file_atomically(const std::string& path, const std::string& contents);

/// Removes the entries of `folder` named PREFIX<pid>@<this host> or PREFIX<pid> (files or
/// folders) whose process no longer runs: what killed writers left, never a result.
void remove_left_by_gone_writers(const std::string& folder, const std::string& prefix);

/// Removes every temporary of write_file_atomically in `folder` (`NAME.tmp.<pid>@<this host>` or
/// `NAME.tmp.<pid>`) whose writer no longer runs, whichever file it was for.
void remove_temporaries_of_gone_writers(const std::string& folder);

/// Moves a finished file into place the same way (fsync it, rename, fsync the folder).
void publish_file(const std::string& temporary, const std::string& path);

}  // namespace granmod::io
