// The DEM snapshot writer: particles and the contact network as .vtu with their .pvd series.
#include <gtest/gtest.h>

#include <unistd.h>
#include <fstream>
#include <sstream>
#include <string>

#include "dem/simulation.hpp"
#include "dem/vtk_output.hpp"

using namespace liquefy::dem;

namespace {
std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}
}  // namespace

TEST(VtkOutput, SnapshotListsEveryParticleAndOneLinePerTouchingContact) {
  constexpr double R = 1e-3;
  ContactParams params;
  Simulation sim(params, {.dt = 1e-8, .skin = 2e-4, .threads = 1});
  sim.set_box({-1, -1, -1}, {1, 1, 1});
  sim.particles.add({-0.99 * R, 0, 0}, R, 2650.0, {0, 0, 0});  // overlaps the next one
  sim.particles.add({0.99 * R, 0, 0}, R, 2650.0, {0, 0, 0});
  sim.particles.add({0, 10 * R, 0}, R, 2650.0, {0, 0.01, 0});  // a floater
  sim.initialize();
  sim.step();
  ASSERT_EQ(sim.contact_count(), 1u);

  const auto dir = std::filesystem::temp_directory_path() /
                   ("liquefy_test_dem_vtk_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  VtkSeries series(dir);
  series.write(sim, 0);
  series.write(sim, 1);

  const std::string particles = read_text(dir / "particles_000001.vtu");
  EXPECT_NE(particles.find("NumberOfPoints=\"3\""), std::string::npos) << particles.substr(0, 400);
  EXPECT_NE(particles.find("NumberOfCells=\"3\""), std::string::npos);
  for (const char* name : {"radius_m", "contacts", "velocity_m_per_s"}) {
    EXPECT_NE(particles.find(std::string("Name=\"") + name + "\""), std::string::npos) << name;
  }
  const std::string contacts = read_text(dir / "contacts_000001.vtu");
  EXPECT_NE(contacts.find("NumberOfCells=\"1\""), std::string::npos) << contacts.substr(0, 400);
  EXPECT_NE(contacts.find("Name=\"normal_force_n\""), std::string::npos);

  const std::string pvd = read_text(dir / "particles.pvd");
  EXPECT_NE(pvd.find("particles_000000.vtu"), std::string::npos);
  EXPECT_NE(pvd.find("particles_000001.vtu"), std::string::npos);
  EXPECT_NE(read_text(dir / "contacts.pvd").find("contacts_000001.vtu"), std::string::npos);
  std::filesystem::remove_all(dir);
}
