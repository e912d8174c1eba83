#pragma once
// Minimal 3-vector and 3x3 matrix for the DEM's inner loops: plain aggregates, inlined, no
// expression templates (the force kernel wants predictable code, not generality).
#include <cmath>
#include <type_traits>

namespace granmod::dem {

/// Three components of type T: double everywhere, dem::Lanes in the force kernel (several
/// contacts side by side). The scalar factor of a product does not take part in deduction, so
/// 2 * v and 0.5 * lanes both convert it to T.
template <class T>
struct Vector3 {
  T x{}, y{}, z{};

  Vector3& operator+=(const Vector3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  Vector3& operator-=(const Vector3& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
  Vector3& operator*=(std::type_identity_t<T> s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
  T operator[](int k) const { return k == 0 ? x : (k == 1 ? y : z); }
  T& operator[](int k) { return k == 0 ? x : (k == 1 ? y : z); }
};
using Vec3 = Vector3<double>;

template <class T>
Vector3<T> operator+(Vector3<T> a, const Vector3<T>& b) {
  return a += b;
}
template <class T>
Vector3<T> operator-(Vector3<T> a, const Vector3<T>& b) {
  return a -= b;
}
template <class T>
Vector3<T> operator-(const Vector3<T>& a) {
  return {-a.x, -a.y, -a.z};
}
template <class T>
Vector3<T> operator*(std::type_identity_t<T> s, Vector3<T> a) {
  return a *= s;
}
template <class T>
Vector3<T> operator*(Vector3<T> a, std::type_identity_t<T> s) {
  return a *= s;
}
template <class T>
T dot(const Vector3<T>& a, const Vector3<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
Vector3<T> cross(const Vector3<T>& a, const Vector3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T>
T norm_squared(const Vector3<T>& a) {
  return dot(a, a);
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

/// Row-major 3x3 matrix; m[r][c].
struct Mat3 {
  double m[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};

  static Mat3 identity() {
    Mat3 a;
    a.m[0][0] = a.m[1][1] = a.m[2][2] = 1.0;
    return a;
  }
  static Mat3 diagonal(double a, double b, double c) {
    Mat3 d;
    d.m[0][0] = a;
    d.m[1][1] = b;
    d.m[2][2] = c;
    return d;
  }
  double trace() const { return m[0][0] + m[1][1] + m[2][2]; }
};

inline Vec3 operator*(const Mat3& a, const Vec3& v) {
  return {a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z, a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
          a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z};
}
inline Mat3 operator*(const Mat3& a, const Mat3& b) {
  Mat3 c;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      for (int s = 0; s < 3; ++s) c.m[r][k] += a.m[r][s] * b.m[s][k];
  return c;
}
inline Mat3 operator+(Mat3 a, const Mat3& b) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.m[r][c] += b.m[r][c];
  return a;
}
inline Mat3 operator*(double s, Mat3 a) {
  for (auto& row : a.m)
    for (double& v : row) v *= s;
  return a;
}
inline Mat3 outer(const Vec3& a, const Vec3& b) {
  Mat3 o;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) o.m[r][c] = a[r] * b[c];
  return o;
}
inline double determinant(const Mat3& a) {
  const auto& m = a.m;
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}
inline Mat3 inverse(const Mat3& a) {
  const auto& m = a.m;
  const double det = determinant(a);
  Mat3 b;
  b.m[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) / det;
  b.m[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / det;
  b.m[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / det;
  b.m[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) / det;
  b.m[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
  b.m[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / det;
  b.m[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) / det;
  b.m[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / det;
  b.m[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;
  return b;
}

}  // namespace granmod::dem
