#include "continuum/grid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace liquefy::continuum {

double Polyline::at(double x) const {
  if (vertices.empty()) throw Error(ErrorKind::internal, "empty polyline");
  if (x <= vertices.front().x) return vertices.front().z;
  if (x >= vertices.back().x) return vertices.back().z;
  for (std::size_t i = 1; i < vertices.size(); ++i) {
    if (x <= vertices[i].x) {
      const Point2& a = vertices[i - 1];
      const Point2& b = vertices[i];
      const double t = (x - a.x) / (b.x - a.x);
      return a.z + t * (b.z - a.z);
    }
  }
  return vertices.back().z;
}

int Grid::add_node(Point2 p) {
  nodes.push_back(p);
  return static_cast<int>(nodes.size()) - 1;
}

int Grid::add_zone(std::array<int, 4> corners) {
  zones.push_back(corners);
  return static_cast<int>(zones.size()) - 1;
}

namespace {
double signed_area(Point2 a, Point2 b, Point2 c) {
  return 0.5 * ((b.x - a.x) * (c.z - a.z) - (c.x - a.x) * (b.z - a.z));
}
}  // namespace

void Grid::validate() const {
  for (std::size_t z = 0; z < zones.size(); ++z) {
    const auto& c = zones[z];
    for (int id : c) {
      if (id < 0 || id >= static_cast<int>(nodes.size())) {
        throw input_error(fmt::format("zone {} refers to node {} which does not exist", z, id),
                          {.key = "mesh", .value = std::to_string(id)});
      }
    }
    double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, z_lo = x_lo, z_hi = -x_lo;
    for (int id : c) {
      x_lo = std::min(x_lo, nodes[id].x);
      x_hi = std::max(x_hi, nodes[id].x);
      z_lo = std::min(z_lo, nodes[id].z);
      z_hi = std::max(z_hi, nodes[id].z);
    }
    const double box = (x_hi - x_lo) * (z_hi - z_lo);
    // Each of the four corner triangles belongs to one of the two overlays; a non-positive
    // one means an inverted, degenerate or non-convex zone.
    for (int k = 0; k < 4; ++k) {
      const double a = signed_area(nodes[c[k]], nodes[c[(k + 1) % 4]], nodes[c[(k + 2) % 4]]);
      if (!(a > 1e-12 * box) || !(box > 0.0)) {
        throw input_error(
            fmt::format("zone {} is inverted or degenerate (corner triangle area {:.3g} m² at "
                        "node {}, nodes must be counter-clockwise)",
                        z, a, c[(k + 1) % 4]),
            {.key = "mesh",
             .value = fmt::format("zone {}", z),
             .allowed = "convex, counter-clockwise quads"});
      }
    }
  }
}

double Grid::zone_area(int zone) const {
  const auto& c = zones[zone];
  return signed_area(nodes[c[0]], nodes[c[1]], nodes[c[2]]) +
         signed_area(nodes[c[0]], nodes[c[2]], nodes[c[3]]);
}

Point2 Grid::zone_centroid(int zone) const {
  Point2 m;
  for (int id : zones[zone]) {
    m.x += 0.25 * nodes[id].x;
    m.z += 0.25 * nodes[id].z;
  }
  return m;
}

int Grid::nearest_node(Point2 p) const {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const double d = std::hypot(nodes[i].x - p.x, nodes[i].z - p.z);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

int Grid::nearest_zone(Point2 p) const {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < zones.size(); ++i) {
    const Point2 c = zone_centroid(static_cast<int>(i));
    const double d = std::hypot(c.x - p.x, c.z - p.z);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

namespace {
template <class Map>
const std::vector<int>& find_group(const Map& groups, const std::string& name, const char* what) {
  auto it = groups.find(name);
  if (it == groups.end()) {
    std::string known;
    for (const auto& [k, v] : groups) known += (known.empty() ? "" : ", ") + k;
    throw input_error(fmt::format("unknown {} group '{}'", what, name),
                      {.key = "group", .value = name, .allowed = known});
  }
  return it->second;
}
}  // namespace

const std::vector<int>& Grid::node_group(const std::string& name) const {
  return find_group(node_groups, name, "node");
}
const std::vector<int>& Grid::zone_group(const std::string& name) const {
  return find_group(zone_groups, name, "zone");
}

void Grid::add_node_group_in_box(const std::string& name, Point2 lo, Point2 hi) {
  std::vector<int>& g = node_groups[name];
  g.clear();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Point2& p = nodes[i];
    if (p.x >= lo.x && p.x <= hi.x && p.z >= lo.z && p.z <= hi.z) g.push_back(static_cast<int>(i));
  }
}

Grid layered_mesh(const LayeredMeshSpec& spec) {
  if (!(spec.x_max > spec.x_min)) {
    throw input_error("mesh x_max must exceed x_min", {.key = "mesh.x_max",
                                                       .value = fmt::format("{}", spec.x_max),
                                                       .allowed = fmt::format("> {}", spec.x_min)});
  }
  if (spec.zones_wide < 1) {
    throw input_error(
        "mesh needs at least one zone across",
        {.key = "mesh.zones_wide", .value = std::to_string(spec.zones_wide), .allowed = ">= 1"});
  }
  if (spec.layers.empty())
    throw input_error("mesh needs at least one layer", {.key = "mesh.layer"});
  const int nx = spec.zones_wide;
  const int columns = nx + 1;
  int rows = 1;
  for (const MeshLayer& layer : spec.layers) {
    if (layer.zones_high < 1) {
      throw input_error(fmt::format("layer '{}' needs at least one zone in height", layer.name),
                        {.key = "mesh.layer.zones_high",
                         .value = std::to_string(layer.zones_high),
                         .allowed = ">= 1"});
    }
    if (layer.top.vertices.empty()) {
      throw input_error(fmt::format("layer '{}' has no top polyline", layer.name),
                        {.key = "mesh.layer.top"});
    }
    rows += layer.zones_high;
  }

  Grid grid;
  grid.nodes.reserve(static_cast<std::size_t>(columns * rows));
  // Node (i, j) = column i, row j from the base; index j * columns + i.
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < columns; ++i) grid.add_node({});
  }
  for (int i = 0; i < columns; ++i) {
    const double x = spec.x_min + (spec.x_max - spec.x_min) * i / nx;
    double below = spec.z_base;
    int row = 0;
    grid.nodes[static_cast<std::size_t>(i)] = {x, spec.z_base};
    for (const MeshLayer& layer : spec.layers) {
      const double top = layer.top.at(x);
      if (!(top > below)) {
        throw input_error(
            fmt::format("layer '{}' top z = {} at x = {} is not above the layer below (z = {})",
                        layer.name, top, x, below),
            {.key = "mesh.layer.top",
             .value = fmt::format("{}", top),
             .allowed = fmt::format("> {}", below)});
      }
      for (int k = 1; k <= layer.zones_high; ++k) {
        grid.nodes[static_cast<std::size_t>((row + k) * columns + i)] = {
            x, below + (top - below) * k / layer.zones_high};
      }
      row += layer.zones_high;
      below = top;
    }
  }
  int row = 0;
  for (const MeshLayer& layer : spec.layers) {
    std::vector<int>& group = grid.zone_groups["layer." + layer.name];
    for (int j = row; j < row + layer.zones_high; ++j) {
      for (int i = 0; i < nx; ++i) {
        const int a = j * columns + i;
        const int zone = grid.add_zone({a, a + 1, a + 1 + columns, a + columns});
        group.push_back(zone);
        grid.zone_groups["all"].push_back(zone);
      }
    }
    row += layer.zones_high;
  }
  for (int i = 0; i < columns; ++i) {
    grid.node_groups["base"].push_back(i);
    grid.node_groups["surface"].push_back((rows - 1) * columns + i);
  }
  for (int j = 0; j < rows; ++j) {
    grid.node_groups["left"].push_back(j * columns);
    grid.node_groups["right"].push_back(j * columns + nx);
  }
  grid.validate();
  return grid;
}

}  // namespace liquefy::continuum
