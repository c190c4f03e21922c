#pragma once
// A 3-vector that is a plain aggregate (trivially copyable, no alignment padding), so the
// contact history built from it is a byte copy in checkpoints and the kernels inline fully.

#include <cmath>

namespace liquefy::dem {

struct V3 {
  double x = 0.0, y = 0.0, z = 0.0;

  constexpr V3& operator+=(const V3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  constexpr V3& operator-=(const V3& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
  constexpr V3& operator*=(double s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
  constexpr double operator[](int k) const { return k == 0 ? x : (k == 1 ? y : z); }
};

constexpr V3 operator+(const V3& a, const V3& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
constexpr V3 operator-(const V3& a, const V3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
constexpr V3 operator-(const V3& a) {
  return {-a.x, -a.y, -a.z};
}
constexpr V3 operator*(double s, const V3& a) {
  return {s * a.x, s * a.y, s * a.z};
}
constexpr V3 operator*(const V3& a, double s) {
  return s * a;
}
constexpr double dot(const V3& a, const V3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
constexpr V3 cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const V3& a) {
  return std::sqrt(dot(a, a));
}

}  // namespace liquefy::dem
