#include "granmod/dem/cell.hpp"

#include "granmod/base/errors.hpp"

namespace granmod::dem {

Cell::Cell(const Mat3& lattice) : lattice_(lattice), inverse_(), volume_(determinant(lattice)) {
  require_positive("cell volume (m^3)", volume_);
  inverse_ = inverse(lattice_);
}

Cell Cell::cube(double edge) {
  require_positive("cell edge (m)", edge);
  return Cell(Mat3::diagonal(edge, edge, edge));
}

Vec3 Cell::face_distances() const {
  const Vec3 a{lattice_.m[0][0], lattice_.m[1][0], lattice_.m[2][0]};
  const Vec3 b{lattice_.m[0][1], lattice_.m[1][1], lattice_.m[2][1]};
  const Vec3 c{lattice_.m[0][2], lattice_.m[1][2], lattice_.m[2][2]};
  return {volume_ / norm(cross(b, c)), volume_ / norm(cross(c, a)), volume_ / norm(cross(a, b))};
}

Vec3 Cell::wrap(const Vec3& x) const {
  Vec3 s = to_fractional(x);
  for (int k = 0; k < 3; ++k) {
    s[k] -= std::floor(s[k]);
    if (s[k] >= 1.0) s[k] = 0.0;  // -tiny wraps to 1 - eps rounding up
  }
  return to_cartesian(s);
}

Vec3 Cell::minimum_image(const Vec3& separation) const {
  Vec3 s = to_fractional(separation);
  for (int k = 0; k < 3; ++k) s[k] -= std::nearbyint(s[k]);
  return to_cartesian(s);
}

void Cell::deform(const Mat3& displacement_gradient) {
  const Mat3 map = Mat3::identity() + displacement_gradient;
  *this = Cell(map * lattice_);
}

}  // namespace granmod::dem
