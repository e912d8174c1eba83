#pragma once
// A plain table of spheres, one per line: x y z r (YADE's export.text, a numpy savetxt, a
// spreadsheet's CSV), with the periodic cell given apart.
#include <string>

#include "granmod/dem/cell.hpp"
#include "granmod/interop/imported.hpp"

namespace granmod::interop {

/// Rows of at least 4 numbers (x y z r; later columns are ignored), separated by spaces, tabs or
/// commas; lines starting with `#` are comments, one header line of words is allowed. Lengths
/// are multiplied by `length_scale` (m per unit). The cell is `lattice` (columns a, b, c, m)
/// from `origin`. Ids are the row numbers from 1. Errors name the file and line.
ImportedParticles read_text_table(const std::string& path, const dem::Mat3& lattice, const dem::Vec3& origin,
                                  double length_scale = 1.0);

}  // namespace granmod::interop
