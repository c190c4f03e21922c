#include "dem/protocol.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "dem/measures.hpp"

namespace liquefy::dem {

namespace {
enum StopCode : std::uint8_t { not_stopped, by_cycles, by_liquefactions, by_post_liquefaction, by_strain, by_time };
}

const char* to_string(Phase phase) {
  switch (phase) {
    case Phase::compress: return "compress";
    case Phase::equilibrate: return "equilibrate";
    case Phase::shear: return "shear";
    case Phase::done: return "done";
  }
  return "?";
}

std::string Protocol::stop_reason() const {
  switch (state_.stop_code) {
    case by_cycles: return fmt::format("reached max_cycles = {}", config_.max_cycles);
    case by_liquefactions: return fmt::format("reached max_liquefactions = {}", config_.max_liquefactions);
    case by_post_liquefaction: return fmt::format("{} cycles after the first liquefaction", config_.post_liquefaction_cycles);
    case by_strain: return fmt::format("|eps_q| reached max_strain = {}", config_.max_strain);
    case by_time: return "reached max_shear_time";
    default: return "running";
  }
}

void Protocol::begin(Simulation& sim) {
  if (state_.phase == Phase::compress && config_.skip_preparation) {
    enter(sim, Phase::shear);
    return;
  }
  if (state_.phase == Phase::compress || state_.phase == Phase::equilibrate) {
    ContactParams c = sim.contact_params();
    c.mu_s = config_.mu_compress;
    sim.set_contact(c);
    set_servo(sim);
  }
}

void Protocol::set_servo(Simulation& sim) {
  if (config_.servo_gain <= 0.0 && !(contact_duration_ > 0.0))
    throw Error(ErrorKind::internal, "adaptive servo needs the contact duration (Protocol::set_contact_duration)");
  for (Wall& w : sim.walls) {
    // The lower walls stay fixed; three moving walls are enough for an isotropic target and
    // keep the sample's corner at the origin.
    w.control = w.side == 1 ? WallControl::stress : WallControl::velocity;
    w.velocity = 0.0;
    w.target_stress = config_.sigma_w;
    w.servo_gain = config_.servo_gain;
    w.servo_relax_time = config_.servo_relaxation * contact_duration_;
    w.servo_max_speed = config_.servo_max_speed;
  }
}

void Protocol::enter(Simulation& sim, Phase phase) {
  state_.phase = phase;
  state_.phase_start_time = sim.time;
  state_.next_check_time = sim.time + config_.check_interval;
  if (phase == Phase::shear) {
    ContactParams c = sim.contact_params();
    c.mu_s = config_.mu_shear;
    sim.set_contact(c);
    for (Wall& w : sim.walls) {
      w.control = WallControl::velocity;
      w.velocity = 0.0;
    }
    for (int a = 0; a < 3; ++a) state_.length0[a] = sim.box_length(a);
    state_.volume0 = sim.box_volume();
    state_.p0 = (sim.wall_stress(0) + sim.wall_stress(1) + sim.wall_stress(2)) / 3.0;
    const Measures m = measure(sim);
    state_.e0 = m.void_ratio;
    state_.z0 = m.z[0];
    state_.shear_start_time = sim.time;
    state_.half_start_time = sim.time;
    state_.direction = -1;
    state_.p_wall = state_.p0;
    state_.q_wall = m.q_wall;
  }
  if (phase == Phase::done) {
    for (Wall& w : sim.walls) {
      w.control = WallControl::velocity;
      w.velocity = 0.0;
    }
  }
}

std::array<double, 3> Protocol::strains(const Simulation& sim) const {
  std::array<double, 3> e{};
  for (int a = 0; a < 3; ++a)
    e[a] = state_.length0[a] > 0.0 ? -(sim.box_length(a) - state_.length0[a]) / state_.length0[a] : 0.0;
  return e;
}

double Protocol::inertial_number(const Simulation& sim) const {
  if (sim.particles.size() == 0) return 0.0;
  const Measures m = measure(sim);
  const double rate = config_.v_z / sim.box_length(2);
  // Single-material samples: the grain density from any particle.
  const double r0 = sim.particles.radius[0];
  const double rho = sim.particles.mass(0) / (4.0 / 3.0 * M_PI * r0 * r0 * r0);
  return rate * m.mean_diameter * std::sqrt(rho / config_.sigma_w);
}

void Protocol::set_shear_wall_speeds(Simulation& sim) {
  const double dt = sim.dt();
  const double lx = sim.box_length(0), ly = sim.box_length(1), lz = sim.box_length(2);
  const double lz_next = lz + state_.direction * config_.v_z * dt;
  // Lateral lengths chosen so that lx ly lz = V0 exactly after the step: the first-order
  // rule dl_x/dt = -0.5 (l_x/l_z) v_z plus its second-order (and drift) correction.
  const double scale = std::sqrt(state_.volume0 / (lx * ly * lz_next));
  for (Wall& w : sim.walls) w.velocity = 0.0;
  sim.walls[1].velocity = (lx * scale - lx) / dt;
  sim.walls[3].velocity = (ly * scale - ly) / dt;
  sim.walls[5].velocity = (lz_next - lz) / dt;
}

bool Protocol::stresses_at_target(const Simulation& sim) const {
  for (int a = 0; a < 3; ++a)
    if (std::fabs(sim.wall_stress(a, 1) / config_.sigma_w - 1.0) > config_.stress_tolerance) return false;
  return true;
}

bool Protocol::static_criterion(const Simulation& sim) const {
  // Mean speeds over particles that touch something: a rattler spinning freely in its cage
  // carries no load and nothing would ever damp its rotation, so it cannot count against
  // the static state of the load-bearing skeleton.
  const Particles& P = sim.particles;
  const auto& Q = sim.pairs();
  std::vector<std::uint8_t> touching(P.size(), 0);
  std::size_t contacts = 0, sliding = 0;
  for (std::size_t k = 0; k < Q.size(); ++k) {
    if (!(Q.state[k] & Simulation::touching_bit)) continue;
    touching[Q.i[k]] = touching[Q.j[k]] = 1;
    ++contacts;
    sliding += (Q.state[k] & Simulation::sliding_bit) ? 1 : 0;
  }
  double speed = 0.0, spin = 0.0;
  std::size_t counted = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (!touching[i]) continue;
    speed += norm(P.velocity[i]);
    spin += norm(P.angular_velocity[i]);
    ++counted;
  }
  if (contacts == 0 || counted == 0) return false;
  const double n = static_cast<double>(counted);
  const double sliding_fraction = static_cast<double>(sliding) / static_cast<double>(contacts);
  return speed / n < config_.static_speed && spin / n < config_.static_angular_speed &&
         sliding_fraction < config_.static_sliding_fraction;
}

StepEvents Protocol::advance(Simulation& sim) {
  StepEvents ev;
  if (state_.phase == Phase::done) return ev;
  if (state_.phase == Phase::shear) set_shear_wall_speeds(sim);
  sim.step();
  state_.p_wall = (sim.wall_stress(0) + sim.wall_stress(1) + sim.wall_stress(2)) / 3.0;
  state_.q_wall = sim.wall_stress(2) - 0.5 * (sim.wall_stress(0) + sim.wall_stress(1));

  if (state_.phase == Phase::compress || state_.phase == Phase::equilibrate) {
    if (sim.time - state_.phase_start_time > config_.max_preparation_time)
      throw Error(ErrorKind::numerical,
                  fmt::format("sample preparation did not reach the static state within {} s of simulated {} "
                              "(wall stresses {:.4g}, {:.4g}, {:.4g} kPa)",
                              config_.max_preparation_time, to_string(state_.phase), sim.wall_stress(0) / 1e3,
                              sim.wall_stress(1) / 1e3, sim.wall_stress(2) / 1e3),
                  {.key = "protocol.max_preparation_time", .value = fmt::format("{}", config_.max_preparation_time),
                   .allowed = "a longer time, a faster servo or looser static thresholds"});
    if (sim.time >= state_.next_check_time) {
      state_.next_check_time = sim.time + config_.check_interval;
      if (state_.phase == Phase::compress && stresses_at_target(sim)) {
        enter(sim, Phase::equilibrate);
        ev.phase_changed = true;
      } else if (state_.phase == Phase::equilibrate && stresses_at_target(sim) && static_criterion(sim)) {
        enter(sim, Phase::shear);
        ev.phase_changed = true;
      }
    }
    return ev;
  }

  // Shearing.
  const std::array<double, 3> e = strains(sim);
  state_.eps_q = (2.0 / 3.0) * (e[2] - 0.5 * (e[0] + e[1]));
  state_.max_abs_volume_error = std::max(state_.max_abs_volume_error, std::fabs(sim.box_volume() / state_.volume0 - 1.0));
  if (state_.p_wall < config_.p_th) {
    state_.semifluid_time += sim.dt();
    state_.semifluid_strain += std::fabs(state_.eps_q - state_.last_eps_q);
  }
  state_.last_eps_q = state_.eps_q;

  if (state_.liquefaction_armed && state_.p_wall <= config_.liquefaction_ratio * state_.p0) {
    state_.liquefaction_armed = false;
    ++state_.liquefactions;
    ev.liquefied = true;
    if (state_.first_liquefaction_cycles < 0.0) {
      state_.first_liquefaction_cycles = cycles();
      state_.first_liquefaction_time = sim.time;
    }
  } else if (!state_.liquefaction_armed && state_.p_wall > 10.0 * config_.liquefaction_ratio * state_.p0) {
    state_.liquefaction_armed = true;  // a new event needs a recovery first (hysteresis)
  }

  const bool reverse = (state_.direction < 0 && state_.q_wall >= config_.q_amp) ||
                       (state_.direction > 0 && state_.q_wall <= -config_.q_amp);
  if (reverse) {
    ev.half_cycle_finished = true;
    ev.half_cycle = {state_.half_cycles, state_.half_start_time, sim.time, state_.eps_q - state_.half_start_eps_q,
                     state_.semifluid_time, state_.semifluid_strain};
    ++state_.half_cycles;
    state_.direction = static_cast<std::int8_t>(-state_.direction);
    state_.half_start_time = sim.time;
    state_.half_start_eps_q = state_.eps_q;
    state_.semifluid_time = 0.0;
    state_.semifluid_strain = 0.0;
  }

  std::uint8_t stop = not_stopped;
  if (config_.max_cycles > 0 && state_.half_cycles >= 2 * config_.max_cycles) stop = by_cycles;
  else if (config_.max_liquefactions > 0 && state_.liquefactions >= config_.max_liquefactions) stop = by_liquefactions;
  else if (config_.post_liquefaction_cycles >= 0 && state_.first_liquefaction_cycles >= 0.0 &&
           cycles() >= state_.first_liquefaction_cycles + config_.post_liquefaction_cycles)
    stop = by_post_liquefaction;
  else if (config_.max_strain > 0.0 && std::fabs(state_.eps_q) >= config_.max_strain) stop = by_strain;
  else if (sim.time - state_.shear_start_time >= config_.max_shear_time) stop = by_time;
  if (stop != not_stopped) {
    state_.stop_code = stop;
    enter(sim, Phase::done);
    ev.phase_changed = true;
  }
  return ev;
}

}  // namespace liquefy::dem
