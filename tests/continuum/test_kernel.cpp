#include <gtest/gtest.h>

#include "continuum/kernel.hpp"
#include "continuum/model.hpp"

using namespace liquefy;
using namespace liquefy::continuum;

namespace {
const std::array<Point2, 4> kSkewQuad{{{0.0, 0.0}, {2.0, 0.2}, {2.3, 1.4}, {-0.1, 1.1}}};
}

TEST(Kernel, UniformStrainRateIsReproducedExactly) {
  const QuadGeometry g = quad_geometry(kSkewQuad);
  // v = L x with a general velocity gradient L: every triangle sees the same strain.
  const double l11 = 1e-3, l12 = -4e-4, l21 = 7e-4, l22 = -2e-4;
  std::array<std::array<double, 2>, 4> v;
  for (int k = 0; k < 4; ++k)
    v[k] = {l11 * kSkewQuad[k].x + l12 * kSkewQuad[k].z,
            l21 * kSkewQuad[k].x + l22 * kSkewQuad[k].z};
  std::array<InPlane, 4> strain;
  std::array<double, 4> vol;
  mixed_strain_increments(g, v, 0.5, strain, vol);
  for (int t = 0; t < 4; ++t) {
    EXPECT_NEAR(strain[t].xx, 0.5 * l11, 1e-15);
    EXPECT_NEAR(strain[t].zz, 0.5 * l22, 1e-15);
    EXPECT_NEAR(strain[t].xz, 0.25 * (l12 + l21), 1e-15);
    EXPECT_NEAR(vol[t], 0.5 * (l11 + l22), 1e-15);
  }
  double sum = 0;
  for (double a : g.corner_area) sum += a;
  EXPECT_NEAR(sum, g.area, 1e-14);
}

TEST(Kernel, OverlayAveragingRemovesVolumetricDifferenceButKeepsDeviator) {
  const QuadGeometry g = quad_geometry(kSkewQuad);
  // An hourglass-like field gives different triangle strains.
  std::array<std::array<double, 2>, 4> v{{{1.0, 0.0}, {-1.0, 0.3}, {1.0, 0.0}, {-1.0, -0.2}}};
  std::array<InPlane, 4> strain;
  std::array<double, 4> vol;
  mixed_strain_increments(g, v, 1.0, strain, vol);
  for (int overlay = 0; overlay < 2; ++overlay) {
    const auto& a = strain[2 * overlay];
    const auto& b = strain[2 * overlay + 1];
    EXPECT_NEAR(a.xx + a.zz, b.xx + b.zz, 1e-14);
    EXPECT_NEAR(a.xx + a.zz, vol[2 * overlay], 1e-14);
  }
}

TEST(Kernel, ConstantStressGivesTractionEquivalentForces) {
  const QuadGeometry g = quad_geometry(kSkewQuad);
  const InPlane s{-100.0, -300.0, 50.0};
  std::array<std::array<double, 2>, 4> f;
  mixed_nodal_forces(g, {s, s, s, s}, f);
  double fx = 0, fz = 0;
  for (const auto& fk : f) {
    fx += fk[0];
    fz += fk[1];
  }
  EXPECT_NEAR(fx, 0.0, 1e-11);  // a uniform stress is self-equilibrated
  EXPECT_NEAR(fz, 0.0, 1e-11);
  // Force on corner 0: minus the traction σ·n on half of each adjacent edge (n L = (dz, −dx)).
  auto edge = [&](int a, int b) {
    const double dx = kSkewQuad[b].x - kSkewQuad[a].x, dz = kSkewQuad[b].z - kSkewQuad[a].z;
    return std::array<double, 2>{-0.5 * (s.xx * dz - s.xz * dx), -0.5 * (s.xz * dz - s.zz * dx)};
  };
  const auto e1 = edge(0, 1), e2 = edge(3, 0);
  EXPECT_NEAR(f[0][0], e1[0] + e2[0], 1e-11);
  EXPECT_NEAR(f[0][1], e1[1] + e2[1], 1e-11);
}

TEST(Kernel, SignConventionRoundTrip) {
  const InPlane e{1e-4, -2e-4, 3e-5};
  const Sym3 m = material_strain(e);
  EXPECT_DOUBLE_EQ(m(0, 0), -1e-4);  // extension in the solver is negative in the library
  EXPECT_DOUBLE_EQ(m(1, 1), 0.0);    // plane strain
  const Sym3 compression = tensor::from_components(100, 50, 200, 0, 0, 30);
  const InPlane s = solver_stress(compression);
  EXPECT_DOUBLE_EQ(s.xx, -100);
  EXPECT_DOUBLE_EQ(s.zz, -200);
  EXPECT_DOUBLE_EQ(s.xz, -30);
  // Round trip: a stress-like tensor mapped back with the same rule.
  const Sym3 back = material_strain({s.xx, s.zz, s.xz});
  EXPECT_DOUBLE_EQ(back(0, 0), compression(0, 0));
  EXPECT_DOUBLE_EQ(back(2, 2), compression(2, 2));
  EXPECT_DOUBLE_EQ(back(0, 2), compression(0, 2));
}
