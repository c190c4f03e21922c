#include <gtest/gtest.h>

#include "continuum/grid.hpp"
#include "core/error.hpp"

using namespace liquefy;
using namespace liquefy::continuum;

namespace {
LayeredMeshSpec slope_spec() {
  // The LEAP-UCD-2017 geometry: 20 m long, 5° slope, 4 m deep at the centre.
  LayeredMeshSpec spec{.x_min = 0, .x_max = 20, .zones_wide = 40, .z_base = 0};
  spec.layers.push_back({"sand", Polyline{{{0.0, 4.875}, {20.0, 3.125}}}, 8});
  return spec;
}
}  // namespace

TEST(Grid, SlopeMeshHasTheLeapCounts) {
  const Grid grid = layered_mesh(slope_spec());
  EXPECT_EQ(grid.zones.size(), 320u);
  EXPECT_EQ(grid.nodes.size(), 369u);
  EXPECT_EQ(grid.node_group("surface").size(), 41u);
  EXPECT_EQ(grid.node_group("left").size(), 9u);
  EXPECT_EQ(grid.zone_group("layer.sand").size(), 320u);
  // Surface follows the polyline: 4 m at the centre.
  const int centre = grid.nearest_node({10.0, 4.5});
  EXPECT_NEAR(grid.nodes[centre].z, 4.0, 1e-12);
  double area = 0;
  for (std::size_t z = 0; z < grid.zones.size(); ++z) area += grid.zone_area(static_cast<int>(z));
  EXPECT_NEAR(area, 20.0 * 4.0, 1e-9);  // trapezoid
}

TEST(Grid, LayersStackAndNameTheirZones) {
  LayeredMeshSpec spec{.x_min = 0, .x_max = 1, .zones_wide = 1, .z_base = 0};
  spec.layers.push_back({"clay", Polyline{{{0.0, 2.0}}}, 4});
  spec.layers.push_back({"sand", Polyline{{{0.0, 3.0}}}, 2});
  const Grid grid = layered_mesh(spec);
  EXPECT_EQ(grid.zones.size(), 6u);
  EXPECT_EQ(grid.zone_group("layer.sand").size(), 2u);
  EXPECT_NEAR(grid.zone_centroid(grid.zone_group("layer.sand").front()).z, 2.25, 1e-12);
  EXPECT_EQ(grid.nearest_zone({0.5, 0.1}), 0);
}

TEST(Grid, RejectsBadGeometryWithTheKey) {
  LayeredMeshSpec spec{.x_min = 0, .x_max = 1, .zones_wide = 2, .z_base = 0};
  spec.layers.push_back({"sand", Polyline{{{0.0, -1.0}}}, 2});
  try {
    layered_mesh(spec);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_EQ(e.context().key, "mesh.layer.top");
  }
  Grid inverted;
  inverted.add_node({0, 0});
  inverted.add_node({1, 0});
  inverted.add_node({1, 1});
  inverted.add_node({0, 1});
  inverted.add_zone({0, 3, 2, 1});  // clockwise
  EXPECT_THROW(inverted.validate(), Error);
  EXPECT_THROW(inverted.node_group("nope"), Error);
}
