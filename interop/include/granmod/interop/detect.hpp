#pragma once
// Which of the formats interop reads a file is, from its first lines.
#include <string>

namespace granmod::interop {

/// "lammps-dump" (a line starting with ITEM:), "lammps-data" (a LAMMPS or LIGGGHTS title, an
/// "N atoms" or "xlo xhi" header line among the first 50) or "table". Throws
/// granmod::InvalidArgument when the file cannot be read.
std::string detect_format(const std::string& path);

}  // namespace granmod::interop
