#pragma once
// Element kernel of the FLAC-style mixed discretization (Marti & Cundall 1982) for a
// plane-strain quadrilateral: two overlays of two constant-strain triangles.
//
// Overlay A splits the quad along diagonal 0–2, overlay B along 1–3. Within an overlay the
// in-plane volumetric strain increment is replaced by the area-weighted mean of its two
// triangles (this removes the volumetric locking of constant-strain triangles); the
// deviatoric part stays per triangle. Nodal forces are the triangle forces with each
// overlay weighted 1/2. An axisymmetric or hexahedral kernel would offer the same three
// operations (geometry, strain increments, nodal forces) over its own corner count.

#include <array>

#include "continuum/grid.hpp"

namespace liquefy::continuum {

/// Triangles 0 and 1 form overlay A, 2 and 3 overlay B.
inline constexpr std::array<std::array<int, 3>, 4> kTriangleCorners{
    {{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}}};

/// In-plane tensor components of a plane-strain quantity (xx, zz, xz), tension positive.
struct InPlane {
  double xx = 0.0;
  double zz = 0.0;
  double xz = 0.0;
};

struct QuadGeometry {
  std::array<double, 4> triangle_area{};
  /// Shape-function gradients (∂N/∂x, ∂N/∂z) of each triangle's three corners.
  std::array<std::array<std::array<double, 2>, 3>, 4> gradient{};
  double area = 0.0;
  double max_diagonal = 0.0;
  /// Lumped share of the zone's area per corner: 1/2 Σ_overlays Σ_triangles A_t / 3.
  std::array<double, 4> corner_area{};
};

QuadGeometry quad_geometry(const std::array<Point2, 4>& corners);

/// Strain increments (tension positive) of the four triangles from corner velocities and Δt,
/// with the overlay-averaged volumetric part. `volumetric[t]` receives the overlay mean.
void mixed_strain_increments(const QuadGeometry& geometry,
                             const std::array<std::array<double, 2>, 4>& velocity, double dt,
                             std::array<InPlane, 4>& strain, std::array<double, 4>& volumetric);

/// Corner forces (x, z) that the zone exerts on its nodes from the triangle stresses
/// (tension positive, in-plane components), each overlay weighted 1/2: f = −½ Σ A_t σ_t ∇N.
void mixed_nodal_forces(const QuadGeometry& geometry, const std::array<InPlane, 4>& stress,
                        std::array<std::array<double, 2>, 4>& force);

}  // namespace liquefy::continuum
