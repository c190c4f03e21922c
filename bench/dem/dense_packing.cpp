#include "dense_packing.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "dem/protocol.hpp"
#include "dem/run.hpp"
#include "dem/sample.hpp"

namespace liquefy::dem::bench {

ContactParams benchmark_contact() {
  ContactParams c;
  c.k_n = 1e7;
  c.e_n = 0.2;
  c.mu_s = 0.5;
  c.mu_r = 0.05;
  c.rolling = c.torsion = true;
  return c;
}

Packing dense_packing(const std::filesystem::path& dir) {
  const auto file = dir / "dense_4913.txt";
  const auto box = dir / "dense_4913.box";
  if (!std::filesystem::exists(file) || !std::filesystem::exists(box)) {
    std::filesystem::create_directories(dir);
    std::fprintf(stderr, "bench_dem: preparing the dense 4913-sphere packing (once) into %s\n", file.c_str());
    ContactParams soft = benchmark_contact();
    soft.k_n = 1e4;
    soft.mu_s = 0.2;
    Simulation sim(soft, {.dt = 1e-7, .skin = 2e-4, .threads = 0});
    Rng rng(2026);
    LatticeSpec spec;  // the source's 17^3 lattice, R in [0.4, 1.2] mm
    spec.max_speed = 0.0;  // at 1/1000 of the stress, the gas's kinetic pressure would pass for load
    generate_lattice(sim, spec, rng);
    const double t_c = shortest_contact_duration(soft, sim.particles);
    sim.set_dt(t_c / 50.0);
    ProtocolConfig config;
    config.sigma_w = 100.0;  // x1000 softer grains at 1/1000 of 100 kPa
    config.mu_compress = 0.2;
    sim.initialize();
    // Affine compression of positions and walls (strain per step proportional to the
    // remaining stress error) instead of walls pushing a gas: every grain moves with the
    // strain field, so the packing jams in ~10^4 steps rather than ~10^6 of wall travel.
    auto solid_fraction = [&] {
      double v = 0;
      for (double r : sim.particles.radius) v += 4.0 / 3.0 * M_PI * r * r * r;
      return v / sim.box_volume();
    };
    // A floor on the rate keeps the approach from stalling as p nears the target; the
    // walls stay fixed (the benchmark steps the packing between fixed walls).
    // Load measured on the grain skeleton only (sum f_n |d| / 3V over particle contacts):
    // wall stresses of a compressed gas mostly measure impacts, not load.
    auto skeleton_pressure = [&] {
      const auto& Q = sim.pairs();
      double sum = 0.0;
      for (std::size_t k = 0; k < Q.size(); ++k)
        if (Q.state[k] & Simulation::touching_bit)
          sum += Q.normal_force[k] * norm(sim.particles.position[Q.i[k]] - sim.particles.position[Q.j[k]]);
      return sum / (3.0 * sim.box_volume());
    };
    double p = 0.0;
    for (int s = 0; s < 150000 && p < config.sigma_w; ++s) {
      if (s % 20 == 0) p = skeleton_pressure();
      const double shrink = 1.0 - 1.2e-5 * std::max(0.05, 1.0 - p / config.sigma_w);
      for (V3& x : sim.particles.position) x *= shrink;
      for (Wall& w : sim.walls) w.position *= shrink;
      sim.step();
      if (s % 5000 == 0)
        std::fprintf(stderr, "  step %d: skeleton pressure %.4g Pa, box %.4g mm, solid fraction %.4f\n", s, p,
                     sim.box_length(0) * 1e3, solid_fraction());
    }
    for (int s = 0; s < 2000; ++s) sim.step();  // let the last increments relax
    std::fprintf(stderr, "  prepared: wall stresses %.4g %.4g %.4g Pa (target 100), solid fraction %.4f, %zu contacts\n",
                 sim.wall_stress(0, 1), sim.wall_stress(1, 1), sim.wall_stress(2, 1),
                 solid_fraction(),
                 sim.contact_count());
    for (auto& v : sim.particles.velocity) v = {};
    for (auto& w : sim.particles.angular_velocity) w = {};
    write_particle_file(file, sim);
    std::ofstream(box) << sim.walls[0].position << ' ' << sim.walls[2].position << ' ' << sim.walls[4].position << ' '
                       << sim.walls[1].position << ' ' << sim.walls[3].position << ' ' << sim.walls[5].position << '\n';
  }
  Packing p;
  for (const ParticleRecord& r : read_particle_file(file)) {
    p.position.push_back({r.x, r.y, r.z});
    p.radius.push_back(r.radius);
  }
  std::ifstream in(box);
  in >> p.lo.x >> p.lo.y >> p.lo.z >> p.hi.x >> p.hi.y >> p.hi.z;
  return p;
}

Packing tiled(const Packing& p, int copies) {
  Packing out;
  const V3 size = p.hi - p.lo;
  for (int k = 0; k < copies; ++k)
    for (int j = 0; j < copies; ++j)
      for (int i = 0; i < copies; ++i) {
        const V3 shift{i * size.x, j * size.y, k * size.z};
        for (std::size_t n = 0; n < p.position.size(); ++n) {
          out.position.push_back(p.position[n] + shift);
          out.radius.push_back(p.radius[n]);
        }
      }
  out.lo = p.lo;
  out.hi = p.lo + static_cast<double>(copies) * size;
  return out;
}

Simulation benchmark_simulation(const Packing& p, int threads) {
  Simulation sim(benchmark_contact(), {.dt = 1e-8, .skin = 2e-4, .threads = threads});
  for (std::size_t n = 0; n < p.position.size(); ++n) sim.particles.add(p.position[n], p.radius[n], 2650.0);
  sim.set_box(p.lo, p.hi);
  sim.initialize();
  return sim;
}

}  // namespace liquefy::dem::bench
