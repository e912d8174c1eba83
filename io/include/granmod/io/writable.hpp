#pragma once
// Checks, before a long run, that its output can be written at the end; the writing itself is
// atomic_file.hpp.
#include <string>

namespace granmod::io {

/// Before a long run: throws granmod::InputError ("OPTION: cannot write PATH: why") when `path` could
/// not be written at the end (its folder is missing or read-only, or it names a folder), so no
/// work is lost to a typo. "-" (standard output) passes.
void require_writable_file(const std::string& option, const std::string& path);

/// The same for a folder to write files into: creates it (and its parents) if need be; "-" is
/// refused.
void require_writable_folder(const std::string& option, const std::string& path);

}  // namespace granmod::io
