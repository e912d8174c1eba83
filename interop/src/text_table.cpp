#include "granmod/interop/text_table.hpp"

#include <algorithm>
#include <array>

#include "granmod/base/errors.hpp"
#include "lammps_box.hpp"
#include "text_lines.hpp"

namespace granmod::interop {

dem::Mat3 lattice_from_numbers(const std::vector<double>& numbers) {
  if (numbers.size() != 3 && numbers.size() != 9) {
    throw InvalidArgument("the cell needs 3 edge lengths or 9 numbers (a, b, c), got " +
                          std::to_string(numbers.size()));
  }
  dem::Mat3 lattice{};
  for (int col = 0; col < 3; ++col) {
    for (int row = 0; row < 3; ++row) {
      lattice.m[row][col] = numbers.size() == 3 ? (row == col ? numbers[col] : 0.0) : numbers[3 * col + row];
    }
  }
  return lattice;
}

ImportedParticles read_text_table(const std::string& path, const dem::Mat3& lattice, const dem::Vec3& origin,
                                  double length_scale) {
  const auto f = detail::TextFile::read(path);
  ImportedParticles out;
  out.format = "text table";
  auto& p = out.particles;
  bool header_seen = false;
  // Without a header a row is x y z r exactly: a fifth number is not silently dropped. A header
  // that names x, y, z and r (or radius) picks them, and a YADE "#format x_y_z_r_..." line
  // announces the columns after r; their other columns are left out.
  std::size_t columns = 4;
  std::array<std::size_t, 4> at{0, 1, 2, 3};
  for (std::size_t i = 0; i < f.lines.size(); ++i) {
    const auto w = f.words(i);
    // YADE's export.textExt announces its columns: "#format x_y_z_r_matId" (x y z r first).
    if (const std::string said = f.comment(i); w.empty() && said.rfind("format x_y_z_r", 0) == 0) {
      columns = static_cast<std::size_t>(std::count(said.begin(), said.end(), '_')) + 1;
      continue;
    }
    if (w.empty()) continue;
    if (!detail::is_number(w[0])) {
      if (header_seen || p.size() > 0) f.fail(i, "not a number: '" + w[0] + "' (rows are x y z r)");
      header_seen = true;  // a header line of column names
      columns = w.size();
      const char* names[] = {"x", "y", "z", "r"};
      for (std::size_t c = 0; c < 4; ++c) {
        const auto found = std::find_if(w.begin(), w.end(), [&](const std::string& name) {
          return name == names[c] || (c == 3 && name == "radius");
        });
        if (found == w.end() && columns != 4) {
          f.fail(i, "the header has " + std::to_string(columns) + " columns and no '" + names[c] +
                        "': name the columns x y z r (or radius), or write only those four");
        }
        if (found != w.end()) at[c] = static_cast<std::size_t>(found - w.begin());
      }
      continue;
    }
    if (w.size() != columns) {
      f.fail(i, std::to_string(w.size()) + " columns; a row is x y z r" +
                    (header_seen ? " with the header's " + std::to_string(columns) + " columns" : std::string()));
    }
    const std::size_t k = p.size();
    p.resize(k + 1);
    p.id[k] = k + 1;
    p.position[k] =
        length_scale * dem::Vec3{f.real(i, w[at[0]], "x"), f.real(i, w[at[1]], "y"), f.real(i, w[at[2]], "z")};
    const double r = f.real(i, w[at[3]], "r");
    if (!(r > 0)) f.fail(i, "r: must be > 0, got " + w[3]);
    p.radius[k] = length_scale * r;
  }
  return detail::finish_import(f, std::move(out), {length_scale * lattice, length_scale * origin});
}

}  // namespace granmod::interop
