#pragma once
// A plain table of spheres, one per line: x y z r (YADE's export.text, a numpy savetxt, a
// spreadsheet's CSV), with the periodic cell given apart.
#include <string>
#include <vector>

#include "granmod/dem/cell.hpp"
#include "granmod/interop/imported.hpp"

namespace granmod::interop {

/// A cell from 3 edge lengths (an orthogonal box) or 9 numbers (a, b, c, each x y z), as the
/// lattice's columns. Throws granmod::InvalidArgument for another count.
dem::Mat3 lattice_from_numbers(const std::vector<double>& numbers);

/// Rows of exactly 4 numbers (x y z r), or of a header line's columns when it names x, y, z and r
/// (or radius) among others, or of the columns a YADE comment "#format x_y_z_r_matId" announces;
/// columns other than x y z r are then left out. Separated by spaces, tabs or
/// commas; lines starting with `#` are comments, one header line of words is allowed. Lengths
/// are multiplied by `length_scale` (m per unit). The cell is `lattice` (columns a, b, c, m)
/// from `origin`. Ids are the row numbers from 1. Errors name the file and line.
ImportedParticles read_text_table(const std::string& path, const dem::Mat3& lattice, const dem::Vec3& origin,
                                  double length_scale = 1.0);

}  // namespace granmod::interop
