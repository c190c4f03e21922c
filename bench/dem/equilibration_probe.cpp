// Where the agitation of a packing held at sigma_w sits and how fast it decays (the study
// of docs/dem.md "Why equilibration is slow"): loads a checkpoint of a preparation, steps
// it under one wall treatment and prints, every `report` steps, the kinetic energies, the
// mean speeds over all and over touching particles, split by the particles' contact
// counts (particle and wall contacts), the share of the translational energy held by the
// fastest 1 % of particles, the wall stresses and the largest wall speed.
//   equilibration_probe CHECKPOINT MODE STEPS REPORT [MU_S] [WAVE_CROSSINGS]
// MODE: servo  (the preparation's six-wall bulk-stiffness servo, n = WAVE_CROSSINGS)
//       frozen (walls held where they are: velocity control at rest)
//       servo-quench, frozen-quench: the same, and every REPORT steps the particles
//       without any contact (rattlers) are set at rest
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "dem/checkpoint.hpp"
#include "dem/protocol.hpp"
#include "dem/simulation.hpp"

using namespace liquefy;
using namespace liquefy::dem;

namespace {

struct Classes {
  static constexpr int n = 5;  // 0, 1, 2, 3, >= 4 contacts
  std::array<int, n> count{};
  std::array<double, n> speed{}, spin{};
};

void quench_rattlers(Simulation& sim) {
  Particles& P = sim.particles;
  const auto& Q = sim.pairs();
  std::vector<std::uint8_t> touching(P.size(), 0);
  for (std::size_t k = 0; k < Q.size(); ++k)
    if (Q.state[k] & Simulation::touching_bit) touching[Q.i[k]] = touching[Q.j[k]] = 1;
  for (std::size_t i = 0; i < P.size(); ++i)
    for (const Wall& w : sim.walls) {
      const double x = w.axis == 0   ? P.position[i].x
                       : w.axis == 1 ? P.position[i].y
                                     : P.position[i].z;
      if (std::abs(x - w.position) < P.radius[i]) touching[i] = 1;
    }
  for (std::size_t i = 0; i < P.size(); ++i)
    if (!touching[i]) P.velocity[i] = P.angular_velocity[i] = V3{};
}

void report(const Simulation& sim) {
  const Particles& P = sim.particles;
  const auto& Q = sim.pairs();
  const std::size_t N = P.size();
  const double particle_count = static_cast<double>(N);
  std::vector<int> contacts(N, 0);
  for (std::size_t k = 0; k < Q.size(); ++k) {
    if (!(Q.state[k] & Simulation::touching_bit)) continue;
    ++contacts[Q.i[k]];
    ++contacts[Q.j[k]];
  }
  for (std::size_t i = 0; i < N; ++i)
    for (const Wall& w : sim.walls) {
      const double x = w.axis == 0   ? P.position[i].x
                       : w.axis == 1 ? P.position[i].y
                                     : P.position[i].z;
      if (std::abs(x - w.position) < P.radius[i]) ++contacts[i];
    }
  Classes c;
  double ke_t = 0.0, ke_r = 0.0, speed_all = 0.0, spin_all = 0.0, speed_touch = 0.0,
         spin_touch = 0.0;
  int touching = 0;
  std::vector<double> ke(N);
  for (std::size_t i = 0; i < N; ++i) {
    const double v = norm(P.velocity[i]), w = norm(P.angular_velocity[i]);
    ke[i] = 0.5 * P.mass(i) * v * v;
    ke_t += ke[i];
    ke_r += 0.5 / P.inv_inertia[i] * w * w;
    speed_all += v;
    spin_all += w;
    if (contacts[i] > 0) {
      speed_touch += v;
      spin_touch += w;
      ++touching;
    }
    const int k = std::min(contacts[i], Classes::n - 1);
    ++c.count[k];
    c.speed[k] += v;
    c.spin[k] += w;
  }
  std::sort(ke.begin(), ke.end(), std::greater<>());
  double top = 0.0;
  for (std::size_t i = 0; i < N / 100; ++i) top += ke[i];
  double wall_speed = 0.0;
  for (const Wall& w : sim.walls) wall_speed = std::max(wall_speed, std::abs(w.velocity));
  std::string classes;
  for (int k = 0; k < Classes::n; ++k)
    classes += fmt::format(" c{}:{} {:.3g} {:.3g}", k, c.count[k],
                           c.count[k] ? c.speed[k] / c.count[k] : 0.0,
                           c.count[k] ? c.spin[k] / c.count[k] : 0.0);
  fmt::print(
      "t {:.6f} KEt {:.4g} KEr {:.4g} v_all {:.4g} w_all {:.4g} v_touch {:.4g} w_touch {:.4g} "
      "top1% {:.3f} walls {:.5g} {:.5g} {:.5g} kPa vwall {:.3g}{}\n",
      sim.time, ke_t, ke_r, speed_all / particle_count, spin_all / particle_count,
      speed_touch / std::max(touching, 1), spin_touch / std::max(touching, 1),
      ke_t > 0 ? top / ke_t : 0.0, sim.wall_stress(0) / 1e3, sim.wall_stress(1) / 1e3,
      sim.wall_stress(2) / 1e3, wall_speed, classes);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    fmt::print(stderr, "usage: {} CHECKPOINT servo|frozen STEPS REPORT [MU_S] [WAVE_CROSSINGS]\n",
               argv[0]);
    return 2;
  }
  try {
    const std::string mode = argv[2];
    const long steps = std::atol(argv[3]), every = std::atol(argv[4]);
    ContactParams params;
    Simulation sim(params, EngineOptions{.dt = 1e-8, .skin = 1e-4, .threads = 1});
    CheckpointExtras extras;
    load_checkpoint(argv[1], sim, extras);
    // Experiments on the contact law and the step (environment, unset = the checkpoint's):
    // PROBE_DT_SCALE scales the time step, PROBE_GAMMA_R / PROBE_GAMMA_T set gamma_r = gamma_o
    // and gamma_t as ratios of gamma_n.
    if (const char* s = std::getenv("PROBE_DT_SCALE")) sim.set_dt(sim.dt() * std::atof(s));
    {
      ContactParams c = sim.contact_params();
      if (const char* s = std::getenv("PROBE_GAMMA_R"))
        c.gamma_r_ratio = c.gamma_o_ratio = std::atof(s);
      if (const char* s = std::getenv("PROBE_GAMMA_T")) c.gamma_t_ratio = std::atof(s);
      sim.set_contact(c);
    }
    // PROBE_OFFSET [m] moves the whole sample and its walls by the same vector (1, 1, 1)
    // times it: the physics is translation invariant, the positions' rounding is not.
    if (const char* s = std::getenv("PROBE_OFFSET")) {
      const double offset = std::atof(s);
      for (std::size_t i = 0; i < sim.particles.size(); ++i)
        sim.particles.position[i] += V3{offset, offset, offset};
      for (Wall& w : sim.walls) w.position += offset;
    }
    fmt::print("dt {:.4g} s  gamma_t/n {:.3g}  gamma_r/n {:.3g}  mu_s {:.3g}\n", sim.dt(),
               sim.contact_params().gamma_t_ratio, sim.contact_params().gamma_r_ratio,
               sim.contact_params().mu_s);
    ProtocolConfig config;
    config.mu_compress = argc > 5 ? std::atof(argv[5]) : 0.15;
    config.servo_wave_crossings = argc > 6 ? std::atof(argv[6]) : 5.0;
    config.max_preparation_time = 1e9;
    config.static_average = StaticAverage::touching;
    Protocol protocol(config);
    protocol.state() = extras.protocol;
    protocol.begin(sim);
    const bool quench = mode.ends_with("-quench");
    const bool frozen = mode.starts_with("frozen");
    if (frozen)
      for (Wall& w : sim.walls) {
        w.control = WallControl::velocity;
        w.velocity = 0.0;
      }
    if (quench) quench_rattlers(sim);
    report(sim);
    for (long s = 1; s <= steps; ++s) {
      if (frozen)
        sim.step();
      else
        protocol.advance(sim);
      if (s % every == 0) {
        report(sim);
        if (quench) quench_rattlers(sim);
      }
    }
  } catch (const Error& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 2;
  }
  return 0;
}
