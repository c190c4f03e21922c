#pragma once
// Quadrilateral grid of the continuum platform: grid points (nodes) in the x–z plane (z up)
// and four-node zones listed counter-clockwise, with named node and zone groups.
//
// The grid holds geometry and topology only; fields (velocities, stresses, pore pressures)
// live in the Model. A 3D hexahedral grid would be a sibling type with 8 nodes per zone.

#include <array>
#include <map>
#include <string>
#include <vector>

namespace liquefy::continuum {

struct Point2 {
  double x = 0.0;
  double z = 0.0;
};

/// A polyline z(x) given by vertices with increasing x; evaluated by linear interpolation
/// and held constant beyond its ends.
struct Polyline {
  std::vector<Point2> vertices;
  double at(double x) const;
};

class Grid {
 public:
  std::vector<Point2> nodes;
  std::vector<std::array<int, 4>> zones;  ///< node indices, counter-clockwise
  std::map<std::string, std::vector<int>> node_groups;
  std::map<std::string, std::vector<int>> zone_groups;

  int add_node(Point2 p);
  int add_zone(std::array<int, 4> corners);

  /// Throws an input error naming the zone when a zone is inverted or degenerate
  /// (any of its four corner triangles with area ≤ 1e-12 of the zone's bounding box).
  void validate() const;

  double zone_area(int zone) const;
  Point2 zone_centroid(int zone) const;

  /// Nearest node / zone (centroid) to a point; ties resolved to the lowest index.
  int nearest_node(Point2 p) const;
  int nearest_zone(Point2 p) const;

  /// Named group lookup; throws an input error listing the known groups.
  const std::vector<int>& node_group(const std::string& name) const;
  const std::vector<int>& zone_group(const std::string& name) const;

  /// Adds a node group of the nodes whose coordinates satisfy `inside` (box test helper).
  void add_node_group_in_box(const std::string& name, Point2 lo, Point2 hi);
};

/// One layer of the layered mesh: the region between the previous interface (or the base)
/// and `top`, split into `zones_high` zones vertically.
struct MeshLayer {
  std::string name;
  Polyline top;
  int zones_high = 1;
};

/// A structured mesh of columns between a flat base and layer interfaces given as
/// polylines; the last layer's top is the ground surface. A sloping surface over a flat base
/// is one layer whose top polyline is the slope.
struct LayeredMeshSpec {
  double x_min = 0.0;
  double x_max = 1.0;
  int zones_wide = 1;
  double z_base = 0.0;
  std::vector<MeshLayer> layers;
};

/// Builds the grid with groups: nodes "base", "left", "right", "surface"; zones
/// "layer.<name>" for each layer and "all". Throws an input error (key "mesh.…") when a layer
/// top lies at or below the previous interface.
Grid layered_mesh(const LayeredMeshSpec& spec);

}  // namespace liquefy::continuum
