#pragma once
// Periodic cell: a general 3x3 matrix whose columns are the lattice vectors, so a sheared cell is
// just another matrix. Positions are Cartesian; fractional s = H^-1 x.
#include "granmod/dem/vec3.hpp"

namespace granmod::dem {

class Cell {
 public:
  /// Columns of `lattice` are the cell vectors a, b, c (m). Throws granmod::InvalidArgument
  /// unless the volume is positive and finite.
  explicit Cell(const Mat3& lattice);
  static Cell cube(double edge);

  const Mat3& lattice() const { return lattice_; }
  const Mat3& inverse_lattice() const { return inverse_; }
  double volume() const { return volume_; }
  /// Distance between opposite faces along each lattice direction (m): the largest cutoff the
  /// minimum-image convention supports is half of the smallest.
  Vec3 face_distances() const;

  Vec3 to_fractional(const Vec3& x) const { return inverse_ * x; }
  Vec3 to_cartesian(const Vec3& s) const { return lattice_ * s; }
  /// The image of x inside the cell (fractional coordinates in [0, 1)).
  Vec3 wrap(const Vec3& x) const;
  /// Nearest periodic image of a separation vector (rounding in fractional coordinates; exact
  /// for separations below half the smallest face distance).
  Vec3 minimum_image(const Vec3& separation) const;
  /// x -> (I + strain) x for the cell: H -> (I + strain) H.
  void deform(const Mat3& displacement_gradient);

 private:
  Mat3 lattice_;
  Mat3 inverse_;
  double volume_;
};

}  // namespace granmod::dem
