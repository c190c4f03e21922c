#include "dem/vtk_output.hpp"

#include <fmt/format.h>

#include <fstream>

#include "core/error.hpp"
#include "io/csv.hpp"

namespace liquefy::dem {

VtkSeries::VtkSeries(std::filesystem::path directory) : directory_(std::move(directory)) {
  std::filesystem::create_directories(directory_);
}

void VtkSeries::write(const Simulation& sim, std::uint64_t index) {
  const Particles& P = sim.particles;
  const auto& Q = sim.pairs();
  const std::size_t n = P.size();
  std::vector<int> count(n, 0);
  std::size_t lines = 0;
  for (std::size_t k = 0; k < Q.size(); ++k)
    if (Q.state[k] & Simulation::touching_bit) {
      ++count[Q.i[k]];
      ++count[Q.j[k]];
      ++lines;
    }
  const std::string pname = fmt::format("particles_{:06d}.vtk", index);
  const std::string cname = fmt::format("contacts_{:06d}.vtk", index);
  std::string points;
  points.reserve(n * 60);
  for (std::size_t i = 0; i < n; ++i)
    points += fmt::format("{:.9g} {:.9g} {:.9g}\n", P.position[i].x, P.position[i].y, P.position[i].z);
  {
    std::string s = fmt::format("# vtk DataFile Version 3.0\nliquefy dem particles t={:.9g}\nASCII\nDATASET POLYDATA\nPOINTS {} double\n",
                                sim.time, n);
    s += points;
    s += fmt::format("VERTICES {} {}\n", n, 2 * n);
    for (std::size_t i = 0; i < n; ++i) s += fmt::format("1 {}\n", i);
    s += fmt::format("POINT_DATA {}\nSCALARS radius double 1\nLOOKUP_TABLE default\n", n);
    for (std::size_t i = 0; i < n; ++i) s += fmt::format("{:.9g}\n", P.radius[i]);
    s += "SCALARS contacts int 1\nLOOKUP_TABLE default\n";
    for (std::size_t i = 0; i < n; ++i) s += fmt::format("{}\n", count[i]);
    s += "VECTORS velocity double\n";
    for (std::size_t i = 0; i < n; ++i)
      s += fmt::format("{:.9g} {:.9g} {:.9g}\n", P.velocity[i].x, P.velocity[i].y, P.velocity[i].z);
    io::write_file_atomically(directory_ / pname, s);
  }
  {
    std::string s = fmt::format("# vtk DataFile Version 3.0\nliquefy dem contact network t={:.9g}\nASCII\nDATASET POLYDATA\nPOINTS {} double\n",
                                sim.time, n);
    s += points;
    s += fmt::format("LINES {} {}\n", lines, 3 * lines);
    for (std::size_t k = 0; k < Q.size(); ++k)
      if (Q.state[k] & Simulation::touching_bit) s += fmt::format("2 {} {}\n", Q.i[k], Q.j[k]);
    s += fmt::format("CELL_DATA {}\nSCALARS normal_force double 1\nLOOKUP_TABLE default\n", lines);
    for (std::size_t k = 0; k < Q.size(); ++k)
      if (Q.state[k] & Simulation::touching_bit) s += fmt::format("{:.9g}\n", Q.normal_force[k]);
    s += "SCALARS force_magnitude double 1\nLOOKUP_TABLE default\n";
    for (std::size_t k = 0; k < Q.size(); ++k)
      if (Q.state[k] & Simulation::touching_bit) s += fmt::format("{:.9g}\n", norm(Q.force_i[k]));
    io::write_file_atomically(directory_ / cname, s);
  }
  particles_.emplace_back(sim.time, pname);
  contacts_.emplace_back(sim.time, cname);
  write_pvd("particles.pvd", particles_);
  write_pvd("contacts.pvd", contacts_);
}

void VtkSeries::write_pvd(const std::string& name, const std::vector<std::pair<double, std::string>>& entries) const {
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, file] : entries) s += fmt::format("  <DataSet timestep=\"{:.9g}\" file=\"{}\"/>\n", t, file);
  s += "</Collection>\n</VTKFile>\n";
  io::write_file_atomically(directory_ / name, s);
}

}  // namespace liquefy::dem
