#include "core/sym3.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace liquefy::tensor {

double cos3theta_of_unit_deviator(const Sym3& n) {
  const double value = std::sqrt(6.0) * (n * n * n).trace();
  return std::clamp(value, -1.0, 1.0);
}

double cos3theta(const Sym3& a) {
  const double second = j2(a);
  if (second <= 0.0) return 1.0;
  const double value = 1.5 * std::sqrt(3.0) * j3(a) / std::pow(second, 1.5);
  return std::clamp(value, -1.0, 1.0);
}

Vec3 principal_values(const Sym3& a) {
  Eigen::SelfAdjointEigenSolver<Sym3> solver(a, Eigen::EigenvaluesOnly);
  const Vec3 ascending = solver.eigenvalues();
  return Vec3(ascending(2), ascending(1), ascending(0));
}

Sym3 from_components(double xx, double yy, double zz, double xy, double yz, double xz) {
  Sym3 a;
  a << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return a;
}

Voigt6 to_voigt_stress(const Sym3& a) {
  Voigt6 v;
  v << a(0, 0), a(1, 1), a(2, 2), a(0, 1), a(1, 2), a(0, 2);
  return v;
}

Sym3 from_voigt_stress(const Voigt6& v) {
  return from_components(v(0), v(1), v(2), v(3), v(4), v(5));
}

Voigt6 to_voigt_engineering_strain(const Sym3& strain) {
  Voigt6 v;
  v << strain(0, 0), strain(1, 1), strain(2, 2), 2.0 * strain(0, 1), 2.0 * strain(1, 2),
      2.0 * strain(0, 2);
  return v;
}

Sym3 from_voigt_engineering_strain(const Voigt6& v) {
  return from_components(v(0), v(1), v(2), 0.5 * v(3), 0.5 * v(4), 0.5 * v(5));
}

}  // namespace liquefy::tensor
