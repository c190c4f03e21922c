#pragma once
// The benchmark's dense state: the 17^3 = 4913-sphere source sample compressed to a jammed
// packing. It is prepared with grains 1000x softer at a 1000x lower wall stress (same
// k_n/(sigma d), hence the same geometry and overlaps as k_n = 1e7 N/m at 100 kPa) so that
// the preparation takes ~30x fewer steps; the benchmark then steps it with the stiff
// parameters. Cached as a particle file (+ box) so peers run the very same packing.

#include <filesystem>

#include "dem/simulation.hpp"

namespace liquefy::dem::bench {

struct Packing {
  std::vector<V3> position;
  std::vector<double> radius;
  V3 lo, hi;
};

/// Loads `<dir>/dense_4913.txt` (+ `.box`), preparing and writing it first when absent.
Packing dense_packing(const std::filesystem::path& dir);
/// `copies`^3 translated copies of the packing side by side (fixed density, N x copies^3).
Packing tiled(const Packing& p, int copies);
/// The benchmark law: k_n = 1e7 N/m, e_n = 0.2, mu_s = 0.5, rolling and torsion on.
ContactParams benchmark_contact();
/// A simulation of the packing with fixed walls, dt = 1e-8 s, skin 0.2 mm, initialized.
Simulation benchmark_simulation(const Packing& p, int threads);

}  // namespace liquefy::dem::bench
