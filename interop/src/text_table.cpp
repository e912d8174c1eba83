#include "granmod/interop/text_table.hpp"

#include "granmod/theory/errors.hpp"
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
  for (std::size_t i = 0; i < f.lines.size(); ++i) {
    const auto w = f.words(i);
    if (w.empty()) continue;
    if (!detail::is_number(w[0])) {
      if (header_seen || p.size() > 0) f.fail(i, "not a number: '" + w[0] + "' (rows are x y z r)");
      header_seen = true;  // a header line of column names
      continue;
    }
    if (w.size() < 4) f.fail(i, std::to_string(w.size()) + " columns; a row is x y z r");
    const std::size_t k = p.size();
    p.resize(k + 1);
    p.id[k] = k + 1;
    p.position[k] = length_scale * dem::Vec3{f.real(i, w[0], "x"), f.real(i, w[1], "y"), f.real(i, w[2], "z")};
    const double r = f.real(i, w[3], "r");
    if (!(r > 0)) f.fail(i, "r: must be > 0, got " + w[3]);
    p.radius[k] = length_scale * r;
  }
  return detail::finish_import(f, std::move(out), {length_scale * lattice, length_scale * origin});
}

}  // namespace granmod::interop
