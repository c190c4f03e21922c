#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <limits>
#include <random>

#include "core/sym3.hpp"

using namespace liquefy;
using namespace liquefy::tensor;

namespace {
Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return q.normalized().toRotationMatrix();
}
Sym3 random_sym(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  return from_components(u(rng), u(rng), u(rng), u(rng), u(rng), u(rng));
}
}  // namespace

TEST(Sym3, HandComputedInvariants) {
  // Triaxial compression state: σ_zz = 300, σ_xx = σ_yy = 100.
  const Sym3 a = from_components(100, 100, 300, 0, 0, 0);
  EXPECT_DOUBLE_EQ(mean(a), 500.0 / 3.0);
  const Sym3 s = deviator(a);
  EXPECT_NEAR(s(2, 2), 400.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.trace(), 0.0, 1e-12);
  // J2 = q²/3, q = 200.
  EXPECT_NEAR(j2(a), 40000.0 / 3.0, 1e-9);
  EXPECT_NEAR(von_mises(a), 200.0, 1e-10);
  // J3 = det diag(-200/3, -200/3, 400/3) = 16e6/27.
  EXPECT_NEAR(j3(a), 16.0e6 / 27.0, 1e-6);
  // Triaxial compression is a Lode angle of 0: cos 3θ = 1; extension gives −1.
  EXPECT_NEAR(cos3theta(a), 1.0, 1e-12);
  EXPECT_NEAR(cos3theta(from_components(300, 300, 100, 0, 0, 0)), -1.0, 1e-12);
  EXPECT_NEAR(cos3theta(from_components(100, 200, 300, 0, 0, 0)), 0.0, 1e-12);
  const Sym3 n = s / norm(s);
  EXPECT_NEAR(cos3theta_of_unit_deviator(n), 1.0, 1e-12);
  EXPECT_NEAR(contract(a, identity()), a.trace(), 1e-12);
  EXPECT_NEAR(norm(from_components(1, 0, 0, 1, 0, 0)), std::sqrt(3.0), 1e-15);
  EXPECT_TRUE(square(a).isApprox(a * a));
}

TEST(Sym3, PrincipalValuesDescending) {
  const Sym3 a = from_components(2, 2, 5, 1, 0, 0);  // eigenvalues 5, 3, 1
  const Vec3 v = principal_values(a);
  EXPECT_NEAR(v(0), 5.0, 1e-12);
  EXPECT_NEAR(v(1), 3.0, 1e-12);
  EXPECT_NEAR(v(2), 1.0, 1e-12);
}

TEST(Sym3, InvariantsAreRotationInvariant) {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 1000; ++trial) {
    const Sym3 a = random_sym(rng);
    const Eigen::Matrix3d r = random_rotation(rng);
    const Sym3 b = symmetrize(r * a * r.transpose());
    const double scale = norm(a);
    EXPECT_NEAR(mean(b), mean(a), 1e-12 * scale);
    EXPECT_NEAR(j2(b), j2(a), 1e-11 * scale * scale);
    EXPECT_NEAR(j3(b), j3(a), 1e-10 * scale * scale * scale);
    EXPECT_NEAR(cos3theta(b), cos3theta(a), 1e-9);
    EXPECT_NEAR(norm(b), norm(a), 1e-12 * scale);
    EXPECT_TRUE(principal_values(b).isApprox(principal_values(a), 1e-10));
  }
}

TEST(Sym3, UnitDeviatorCos3ThetaMatchesInvariantForm) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Sym3 s = deviator(random_sym(rng));
    EXPECT_NEAR(cos3theta_of_unit_deviator(s / norm(s)), cos3theta(s), 1e-10);
  }
}

TEST(Sym3, VoigtRoundTrips) {
  const Sym3 strain = from_components(1e-3, 2e-3, 3e-3, 4e-4, 5e-4, 6e-4);
  const Voigt6 v = to_voigt_engineering_strain(strain);
  EXPECT_DOUBLE_EQ(v(3), 8e-4);    // γ_xy = 2 ε_xy
  EXPECT_DOUBLE_EQ(v(4), 1e-3);    // γ_yz
  EXPECT_DOUBLE_EQ(v(5), 1.2e-3);  // γ_xz
  EXPECT_TRUE(from_voigt_engineering_strain(v).isApprox(strain, 1e-15));
  const Voigt6 s = to_voigt_stress(strain);
  EXPECT_DOUBLE_EQ(s(5), 6e-4);
  EXPECT_TRUE(from_voigt_stress(s).isApprox(strain, 1e-15));
  // Work conjugacy: σ : ε equals the Voigt dot product of stress and engineering strain.
  const Sym3 stress = from_components(10, 20, 30, 4, 5, 6);
  EXPECT_NEAR(contract(stress, strain),
              to_voigt_stress(stress).dot(to_voigt_engineering_strain(strain)), 1e-15);
}

TEST(Sym3, AllFiniteAgreesWithEigenOnEveryEntry) {
  // The material's hot path checks finiteness by one sum; it must say what Eigen's allFinite
  // says for a NaN or an infinity in any single entry, and for opposite infinities that cancel
  // to NaN in the sum.
  std::mt19937_64 rng(7);
  const double specials[] = {std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity()};
  for (int trial = 0; trial < 100; ++trial) {
    const Sym3 finite = 1e5 * random_sym(rng);
    EXPECT_TRUE(all_finite(finite));
    EXPECT_EQ(all_finite(finite), finite.allFinite());
    for (int entry = 0; entry < 9; ++entry) {
      for (const double special : specials) {
        Sym3 a = finite;
        a(entry / 3, entry % 3) = special;
        EXPECT_FALSE(all_finite(a));
        EXPECT_EQ(all_finite(a), a.allFinite());
      }
    }
  }
  Sym3 opposite = Sym3::Zero();
  opposite(0, 0) = std::numeric_limits<double>::infinity();
  opposite(1, 1) = -std::numeric_limits<double>::infinity();
  EXPECT_FALSE(all_finite(opposite));
  // Entries near the largest double overflow the sum: counted as not finite (documented).
  EXPECT_FALSE(all_finite(Sym3::Constant(std::numeric_limits<double>::max())));
}
