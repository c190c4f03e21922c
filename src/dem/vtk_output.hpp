#pragma once
// ParaView snapshots written by the DEM module itself (legacy VTK, ASCII): particles as
// points with radius, velocity and contact count; the contact network as lines between
// centres with the normal-force magnitude; a .pvd series file listing both over time.

#include <filesystem>
#include <string>
#include <vector>

#include "dem/simulation.hpp"

namespace liquefy::dem {

class VtkSeries {
 public:
  explicit VtkSeries(std::filesystem::path directory);
  /// Writes particles_<index>.vtk and contacts_<index>.vtk and rewrites the .pvd files.
  void write(const Simulation& sim, std::uint64_t index);

 private:
  void write_pvd(const std::string& name, const std::vector<std::pair<double, std::string>>& entries) const;
  std::filesystem::path directory_;
  std::vector<std::pair<double, std::string>> particles_, contacts_;
};

}  // namespace liquefy::dem
