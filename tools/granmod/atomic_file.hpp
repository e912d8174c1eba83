#pragma once
// Files that are either absent or whole: a killed run never leaves half a result behind.
#include <string>

namespace granmod::cli {

/// Writes `contents` to `path` through a temporary file in the same folder: write, fsync,
/// rename over `path`, fsync the folder. Throws std::runtime_error naming the path on failure.
void write_file_atomically(const std::string& path, const std::string& contents);

/// Moves a finished file into place the same way (fsync it, rename, fsync the folder).
void publish_file(const std::string& temporary, const std::string& path);

/// Before a long run: throws UsageError ("OPTION: cannot write PATH: why") when `path` could
/// not be written at the end (its folder is missing or read-only, or it names a folder), so no
/// work is lost to a typo.
void require_writable_file(const std::string& option, const std::string& path);

/// The same for a folder to write files into: creates it (and its parents) if need be.
void require_writable_folder(const std::string& option, const std::string& path);

}  // namespace granmod::cli
