#pragma once
// ParaView snapshots of a DEM run through the project's VTK writer (io/vtk.hpp): particles
// as points with radius, velocity and contact count; the contact network as lines between
// centres with the normal and total force magnitudes; one .pvd series for each.

#include <cstdint>
#include <filesystem>

#include "dem/simulation.hpp"
#include "io/vtk.hpp"

namespace liquefy::dem {

class VtkSeries {
 public:
  explicit VtkSeries(std::filesystem::path directory);
  /// Writes particles_<index>.vtu and contacts_<index>.vtu and rewrites both .pvd files.
  void write(const Simulation& sim, std::uint64_t index);

 private:
  std::filesystem::path directory_;
  io::PvdCollection particles_;
  io::PvdCollection contacts_;
};

}  // namespace liquefy::dem
