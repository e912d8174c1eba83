#pragma once
// The one reader of whole input files (packings, checkpoints, JSON documents, LAMMPS and text
// tables): bounded, so that a device such as /dev/zero or a mistaken huge file is refused
// instead of filling the memory.
#include <cstdint>
#include <string>

namespace granmod::io {

/// The most one input file may hold: 4 GiB, past the largest packing this machine's 24 GiB can
/// simulate (about 10^7 spheres, 3 GB of granmod's JSON or LAMMPS's dump text).
inline constexpr std::uintmax_t largest_input_bytes = std::uintmax_t{4} << 30;

/// The whole of `path`: a file, or anything readable such as a pipe; "-" is standard input (read
/// whole once, then the same text each time it is asked for). granmod's inputs are text:
/// a NUL byte means another kind of file. Throws std::runtime_error beginning with the path:
/// "PATH: a folder, not a file", "PATH: cannot read: REASON",
/// "PATH: holds a NUL byte at byte N: not a text file", "PATH: larger than LIMIT bytes ...".
std::string read_text_file(const std::string& path, std::uintmax_t limit = largest_input_bytes);

/// read_text_file for a file a user named: its errors are granmod::InputError "PREFIXPATH: why"
/// (`prefix` names the option it came from, "--brackets: ").
std::string read_input_file(const std::string& path, const std::string& prefix = "");

/// The same for a file that may hold any bytes (a checkpoint).
std::string read_file(const std::string& path, std::uintmax_t limit = largest_input_bytes);

/// The first `bytes` of `path` (all of it if shorter), with the same checks and errors: enough to
/// tell a file's format by.
std::string read_text_head(const std::string& path, std::size_t bytes);

}  // namespace granmod::io
