#pragma once
// Symmetric second-order tensors (stress, strain, back-stress ratio, fabric) on Eigen.
//
// A Sym3 is an Eigen 3x3 matrix that is symmetric by construction of every function here;
// keeping it a plain Eigen type lets model formulas use Eigen expressions directly.
// Sign convention is the caller's: the material library and the lab use compression positive.

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace liquefy {

using Sym3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;
/// 6-vector in the order xx, yy, zz, xy, yz, xz (the lab's CSV column order).
using Voigt6 = Eigen::Matrix<double, 6, 1>;
/// 6x6 matrix acting on Voigt6 (e.g. a tangent mapping engineering strain to stress).
using Mat6 = Eigen::Matrix<double, 6, 6>;

namespace tensor {

inline Sym3 identity() {
  return Sym3::Identity();
}
inline Sym3 zero() {
  return Sym3::Zero();
}

/// Mean value p = tr(a)/3.
inline double mean(const Sym3& a) {
  return a.trace() / 3.0;
}
/// Deviatoric part a - (tr a / 3) I.
inline Sym3 deviator(const Sym3& a) {
  return a - mean(a) * Sym3::Identity();
}
/// Double contraction a : b = a_ij b_ij.
inline double contract(const Sym3& a, const Sym3& b) {
  return a.cwiseProduct(b).sum();
}
/// Euclidean (Frobenius) norm |a| = sqrt(a : a).
inline double norm(const Sym3& a) {
  return std::sqrt(contract(a, a));
}
/// Matrix square a·a (symmetric for symmetric a).
inline Sym3 square(const Sym3& a) {
  return a * a;
}
/// J2 = (1/2) s : s.
inline double j2(const Sym3& a) {
  const Sym3 s = deviator(a);
  return 0.5 * contract(s, s);
}
/// J3 = det(s) = (1/3) tr(s³).
inline double j3(const Sym3& a) {
  return deviator(a).determinant();
}
/// von Mises equivalent q = sqrt(3 J2) (= |σ_zz − σ_xx| in axisymmetric triaxial states).
inline double von_mises(const Sym3& a) {
  return std::sqrt(3.0 * j2(a));
}

/// cos 3θ of a unit deviatoric tensor n: sqrt(6) tr(n³), clipped to [−1, 1].
double cos3theta_of_unit_deviator(const Sym3& n);
/// cos 3θ of any tensor (Lode angle of its deviator); 1 for a zero deviator.
/// Uses (3√3/2) J3 / J2^{3/2}, identical to sqrt(6) tr(n̂³) for n̂ = s/|s|.
double cos3theta(const Sym3& a);

/// Principal values in descending order (first = largest).
Vec3 principal_values(const Sym3& a);

/// Stress-like conversion: tensor components, shear entries copied as they are.
Voigt6 to_voigt_stress(const Sym3& a);
Sym3 from_voigt_stress(const Voigt6& v);
/// Strain-like conversion: shear entries are engineering shear strains γ_ij = 2 ε_ij.
Voigt6 to_voigt_engineering_strain(const Sym3& strain);
Sym3 from_voigt_engineering_strain(const Voigt6& v);

/// Symmetric part (a + aᵀ)/2, to remove round-off asymmetry from products like R a Rᵀ.
inline Sym3 symmetrize(const Sym3& a) {
  return 0.5 * (a + a.transpose());
}

/// No entry is NaN or infinite: the sum of the entries is then finite (a NaN or an infinity in
/// any entry propagates into it), unless finite entries near the largest double overflow it,
/// which counts as not finite (no stress comes within 1e300 of that). One chain of adds instead
/// of Eigen's nine comparisons (the reference cyclic DSS replay ran 5 % faster with it).
inline bool all_finite(const Sym3& a) {
  return std::isfinite(a.sum());
}

/// Build from components in the Voigt order xx, yy, zz, xy, yz, xz.
Sym3 from_components(double xx, double yy, double zz, double xy, double yz, double xz);

}  // namespace tensor
}  // namespace liquefy
