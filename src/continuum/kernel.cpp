#include "continuum/kernel.hpp"

#include <algorithm>
#include <cmath>

namespace liquefy::continuum {

QuadGeometry quad_geometry(const std::array<Point2, 4>& p) {
  QuadGeometry g;
  for (int t = 0; t < 4; ++t) {
    const auto& c = kTriangleCorners[t];
    const Point2 a = p[c[0]], b = p[c[1]], d = p[c[2]];
    const double twice = (b.x - a.x) * (d.z - a.z) - (d.x - a.x) * (b.z - a.z);
    g.triangle_area[t] = 0.5 * twice;
    // Linear triangle: ∇N_i = (z_j − z_k, x_k − x_j) / 2A for (i, j, k) cyclic.
    g.gradient[t][0] = {(b.z - d.z) / twice, (d.x - b.x) / twice};
    g.gradient[t][1] = {(d.z - a.z) / twice, (a.x - d.x) / twice};
    g.gradient[t][2] = {(a.z - b.z) / twice, (b.x - a.x) / twice};
    for (int k = 0; k < 3; ++k) g.corner_area[c[k]] += 0.5 * g.triangle_area[t] / 3.0;
  }
  g.area = g.triangle_area[0] + g.triangle_area[1];
  g.max_diagonal = std::max(std::hypot(p[2].x - p[0].x, p[2].z - p[0].z),
                            std::hypot(p[3].x - p[1].x, p[3].z - p[1].z));
  return g;
}

void mixed_strain_increments(const QuadGeometry& g, const std::array<std::array<double, 2>, 4>& v,
                             double dt, std::array<InPlane, 4>& strain,
                             std::array<double, 4>& volumetric) {
  for (int t = 0; t < 4; ++t) {
    const auto& c = kTriangleCorners[t];
    double dvx_dx = 0, dvx_dz = 0, dvz_dx = 0, dvz_dz = 0;
    for (int k = 0; k < 3; ++k) {
      const auto& grad = g.gradient[t][k];
      const auto& vel = v[c[k]];
      dvx_dx += vel[0] * grad[0];
      dvx_dz += vel[0] * grad[1];
      dvz_dx += vel[1] * grad[0];
      dvz_dz += vel[1] * grad[1];
    }
    strain[t] = {dvx_dx * dt, dvz_dz * dt, 0.5 * (dvx_dz + dvz_dx) * dt};
  }
  for (int overlay = 0; overlay < 2; ++overlay) {
    const int t1 = 2 * overlay, t2 = t1 + 1;
    const double a1 = g.triangle_area[t1], a2 = g.triangle_area[t2];
    const double v1 = strain[t1].xx + strain[t1].zz, v2 = strain[t2].xx + strain[t2].zz;
    const double mean = (a1 * v1 + a2 * v2) / (a1 + a2);
    // Plane strain keeps ε_yy = 0, so the in-plane normal components share the correction.
    for (int t : {t1, t2}) {
      const double shift = 0.5 * (mean - (strain[t].xx + strain[t].zz));
      strain[t].xx += shift;
      strain[t].zz += shift;
      volumetric[t] = mean;
    }
  }
}

void mixed_nodal_forces(const QuadGeometry& g, const std::array<InPlane, 4>& s,
                        std::array<std::array<double, 2>, 4>& force) {
  for (auto& f : force) f = {0.0, 0.0};
  for (int t = 0; t < 4; ++t) {
    const auto& c = kTriangleCorners[t];
    const double w = 0.5 * g.triangle_area[t];
    for (int k = 0; k < 3; ++k) {
      const auto& grad = g.gradient[t][k];
      force[c[k]][0] -= w * (s[t].xx * grad[0] + s[t].xz * grad[1]);
      force[c[k]][1] -= w * (s[t].xz * grad[0] + s[t].zz * grad[1]);
    }
  }
}

}  // namespace liquefy::continuum
