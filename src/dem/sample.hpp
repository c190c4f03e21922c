#pragma once
// Initial packings: the source's lattice generator and particle files (`x y z radius`
// per line, SI units, optionally followed by `vx vy vz`), with the input checks every
// run needs before the first step.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/rng.hpp"
#include "dem/simulation.hpp"

namespace liquefy::dem {

struct LatticeSpec {
  int nx = 17, ny = 17, nz = 17;
  double r_min = 0.4e-3;          ///< [m]
  double r_max = 1.2e-3;          ///< [m]
  double spacing_factor = 2.12;   ///< lattice spacing / r_max
  double density = 2650.0;        ///< [kg/m^3]
  double max_speed = 0.1;         ///< initial speeds uniform in [0, max_speed] [m/s]
};

/// Radius with equal mass per size interval: R = R_min / sqrt(1 - u (1 - (R_min/R_max)^2)).
double sample_radius(double r_min, double r_max, double u);

/// Places nx*ny*nz spheres on the lattice nodes ((k + 1/2) spacing), random velocity
/// directions and speeds, and sets the box to the lattice's bounding cube.
void generate_lattice(Simulation& sim, const LatticeSpec& spec, Rng& rng);

struct ParticleRecord {
  double x, y, z, radius, vx = 0, vy = 0, vz = 0;
};
/// Reads a particle file; throws input errors naming the file and line.
std::vector<ParticleRecord> read_particle_file(const std::filesystem::path& path);
void write_particle_file(const std::filesystem::path& path, const Simulation& sim);

/// Checks before a run: every box length exceeds the largest diameter, every particle lies
/// inside the box, and (unless `allowed_overlap` > 0) no two particles overlap by more than
/// `allowed_overlap` times the smaller radius. Throws input errors that name the particles.
void validate_initial_state(const Simulation& sim, double allowed_overlap, const std::string& source);

}  // namespace liquefy::dem
