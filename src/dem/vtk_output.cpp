#include "dem/vtk_output.hpp"

#include <fmt/format.h>

#include <vector>

namespace liquefy::dem {
namespace {
Vec3 to_eigen(const V3& v) {
  return {v.x, v.y, v.z};
}
}  // namespace

VtkSeries::VtkSeries(std::filesystem::path directory)
    : directory_(std::move(directory)),
      particles_(directory_ / "particles.pvd"),
      contacts_(directory_ / "contacts.pvd") {
  std::filesystem::create_directories(directory_);
}

void VtkSeries::write(const Simulation& sim, std::uint64_t index) {
  const Particles& particles = sim.particles;
  const auto& pairs = sim.pairs();
  const std::size_t n = particles.size();

  std::vector<Vec3> centres(n);
  std::vector<Vec3> velocities(n);
  for (std::size_t i = 0; i < n; ++i) {
    centres[i] = to_eigen(particles.position[i]);
    velocities[i] = to_eigen(particles.velocity[i]);
  }

  io::VtkUnstructuredGrid network;
  network.points = centres;
  std::vector<double> contact_count(n, 0.0);
  std::vector<double> normal_force;
  std::vector<double> force_magnitude;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if ((pairs.state[k] & Simulation::touching_bit) == 0) continue;
    contact_count[pairs.i[k]] += 1.0;
    contact_count[pairs.j[k]] += 1.0;
    network.add_cell(io::VtkCellType::line, {static_cast<std::int64_t>(pairs.i[k]),
                                             static_cast<std::int64_t>(pairs.j[k])});
    normal_force.push_back(pairs.normal_force[k]);
    force_magnitude.push_back(norm(pairs.force_i[k]));
  }
  network.add_cell_scalar("normal_force_n", std::move(normal_force));
  network.add_cell_scalar("force_magnitude_n", std::move(force_magnitude));

  io::VtkUnstructuredGrid spheres;
  spheres.points = std::move(centres);
  spheres.add_vertex_cells();
  spheres.add_point_scalar("radius_m", particles.radius);
  spheres.add_point_scalar("contacts", std::move(contact_count));
  spheres.add_point_vector("velocity_m_per_s", velocities);

  const auto particles_file = directory_ / fmt::format("particles_{:06d}.vtu", index);
  const auto contacts_file = directory_ / fmt::format("contacts_{:06d}.vtu", index);
  spheres.write(particles_file);
  network.write(contacts_file);
  particles_.add(sim.time, particles_file);
  contacts_.add(sim.time, contacts_file);
}

}  // namespace liquefy::dem
