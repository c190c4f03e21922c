#include "dem/protocol.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "dem/measures.hpp"

namespace liquefy::dem {

namespace {
enum StopCode : std::uint8_t {
  not_stopped,
  by_cycles,
  by_liquefactions,
  by_post_liquefaction,
  by_strain,
  by_time,
  by_preparation
};
}

const char* to_string(Phase phase) {
  switch (phase) {
    case Phase::compress:
      return "compress";
    case Phase::equilibrate:
      return "equilibrate";
    case Phase::shear:
      return "shear";
    case Phase::done:
      return "done";
  }
  return "?";
}

std::string Protocol::stop_reason() const {
  switch (state_.stop_code) {
    case by_cycles:
      return fmt::format("reached max_cycles = {}", config_.max_cycles);
    case by_liquefactions:
      return fmt::format("reached max_liquefactions = {}", config_.max_liquefactions);
    case by_post_liquefaction:
      return fmt::format("{} cycles after the first liquefaction",
                         config_.post_liquefaction_cycles);
    case by_strain:
      return fmt::format("|eps_q| reached max_strain = {}", config_.max_strain);
    case by_time:
      return "reached max_shear_time_s";
    case by_preparation:
      return "sample prepared (prepare_only)";
    default:
      return "running";
  }
}

void Protocol::grain_data(const Simulation& sim) {
  const Particles& P = sim.particles;
  if (P.size() > 0) {
    double diameter = 0.0;
    solid_volume_ = 0.0;
    for (std::size_t i = 0; i < P.size(); ++i) {
      diameter += 2.0 * P.radius[i];
      solid_volume_ += 4.0 / 3.0 * M_PI * P.radius[i] * P.radius[i] * P.radius[i];
    }
    mean_diameter_ = diameter / static_cast<double>(P.size());
    // Single-material samples: the grain density from any particle.
    const double r0 = P.radius[0];
    grain_density_ = P.mass(0) / (4.0 / 3.0 * M_PI * r0 * r0 * r0);
  }
}

void Protocol::begin(Simulation& sim) {
  grain_data(sim);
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
  if (state_.phase == Phase::shear) detect(sim, true);
}

bool Protocol::approaching(const Simulation& sim) const {
  return state_.phase == Phase::compress && config_.approach_speed > 0.0 &&
         solid_volume_ < config_.approach_solid_fraction * sim.box_volume();
}

void Protocol::set_servo(Simulation& sim) {
  if (config_.servo_law == ServoLaw::contact_stiffness && !(contact_duration_ > 0.0))
    throw Error(
        ErrorKind::internal,
        "the contact-stiffness servo needs the contact duration (Protocol::set_contact_duration)");
  const bool approach = approaching(sim);
  for (Wall& w : sim.walls) {
    // Six servo walls (the source's); with three, the lower walls stay fixed and keep the
    // sample's corner at the origin.
    const bool servo = config_.servo_walls == 6 || w.side == 1;
    w.control = servo && !approach ? WallControl::stress : WallControl::velocity;
    // Approach: inwards at the approach speed (+axis for a lower wall).
    w.velocity =
        servo && approach ? (w.side == 0 ? config_.approach_speed : -config_.approach_speed) : 0.0;
    w.target_stress = config_.sigma_w;
    w.servo_gain = config_.servo_law == ServoLaw::contact_stiffness ? 0.0
                   : config_.servo_law == ServoLaw::bulk_stiffness  ? bulk_stiffness_gain(sim)
                   : config_.servo_gain > 0.0                       ? config_.servo_gain
                                              : config_.servo_max_speed / config_.sigma_w;
    w.servo_relax_time = config_.servo_relaxation * contact_duration_;
    w.servo_max_speed = config_.servo_max_speed;
  }
}

double Protocol::bulk_stiffness_gain(const Simulation& sim) const {
  const std::size_t n = sim.particles.size();
  if (n == 0 || !(mean_diameter_ > 0.0)) return config_.servo_max_speed / config_.sigma_w;
  // Contacts of floaters (particles with at most two contacts: the binary collisions of a
  // dense gas, chains that carry nothing) add no stiffness to the network: count
  // 2c - N<1> - 2 N<2> (the numerator of z_IV) per particle.
  const auto& Q = sim.pairs();
  std::vector<std::uint8_t> count(n, 0);
  std::size_t contacts = 0;
  for (std::size_t k = 0; k < Q.size(); ++k) {
    if (!(Q.state[k] & Simulation::touching_bit)) continue;
    ++contacts;
    if (count[Q.i[k]] < 3) ++count[Q.i[k]];
    if (count[Q.j[k]] < 3) ++count[Q.j[k]];
  }
  double floater_ends = 0.0;
  for (const std::uint8_t c : count) floater_ends += c < 3 ? c : 0;
  const double z =
      std::max(0.0, 2.0 * static_cast<double>(contacts) - floater_ends) / static_cast<double>(n);
  const double phi = solid_volume_ / sim.box_volume();
  const double bulk_modulus =
      z * sim.contact_params().k_n * phi / (6.0 * M_PI * 0.5 * mean_diameter_);
  const double impedance = std::sqrt(bulk_modulus * phi * grain_density_);
  // At most the gain that gives the full speed for the whole target as error.
  const double cap = config_.servo_max_speed / config_.sigma_w * 1e3;
  return impedance > 0.0 ? std::min(cap, 1.0 / (2.0 * config_.servo_wave_crossings * impedance))
                         : cap;
}

void Protocol::update_servo_gain(Simulation& sim) {
  if (config_.servo_law != ServoLaw::bulk_stiffness || config_.servo_update_interval <= 0) return;
  if (sim.steps % static_cast<std::uint64_t>(config_.servo_update_interval) != 0) return;
  const double gain = bulk_stiffness_gain(sim);
  for (Wall& w : sim.walls)
    if (w.control == WallControl::stress) w.servo_gain = gain;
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
    const Measures m = measure(sim);
    state_.p0 = config_.deviator == DeviatorSource::contact ? m.p : m.p_wall;
    state_.e0 = m.void_ratio;
    state_.z0 = m.z[0];
    state_.z0_walls = m.z_walls[0];
    state_.a_c0 = m.a_c;
    state_.shear_start_time = sim.time;
    state_.half_start_time = sim.time;
    state_.direction = -1;
    state_.v_z = config_.v_z;
    detect(sim, true);
    state_.half_start_q = state_.q_detect;
    state_.half_progress = 0.0;
    if (config_.rate_control) state_.v_z = controlled_v_z(sim, state_.p_detect);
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
    e[a] = state_.length0[a] > 0.0 ? -(sim.box_length(a) - state_.length0[a]) / state_.length0[a]
                                   : 0.0;
  return e;
}

double Protocol::inertial_number(const Simulation& sim, double p) const {
  if (sim.particles.size() == 0) return 0.0;
  double diameter = mean_diameter_, density = grain_density_;
  if (!(density > 0.0)) {  // not begun: from the particles
    diameter = 0.0;
    for (const double r : sim.particles.radius) diameter += 2.0 * r;
    diameter /= static_cast<double>(sim.particles.size());
    const double r0 = sim.particles.radius[0];
    density = sim.particles.mass(0) / (4.0 / 3.0 * M_PI * r0 * r0 * r0);
  }
  const double v = state_.phase == Phase::shear && state_.v_z > 0.0 ? state_.v_z : config_.v_z;
  const double stress = p > 0.0 ? p : config_.sigma_w;
  return v / sim.box_length(2) * diameter * std::sqrt(density / stress);
}

double Protocol::controlled_v_z(const Simulation& sim, double p) const {
  if (!(grain_density_ > 0.0)) return config_.v_z;
  const double v = p > 0.0 ? config_.target_inertial_number * sim.box_length(2) / mean_diameter_ *
                                 std::sqrt(p / grain_density_)
                           : config_.v_z_min;
  return std::clamp(v, config_.v_z_min, config_.v_z_max);
}

double Protocol::shear_progress() const {
  const ProtocolState& s = state_;
  if (s.phase == Phase::done) return 1.0;
  if (s.phase != Phase::shear) return 0.0;
  double f = 0.0;
  if (config_.max_cycles > 0) f = std::max(f, continuous_cycles() / config_.max_cycles);
  // Before the first liquefaction the only gauge is how far r_u has come towards it.
  const double to_first = std::clamp(s.max_r_u / (1.0 - config_.liquefaction_ratio), 0.0, 1.0);
  if (config_.max_liquefactions > 0)
    f = std::max(
        f, (s.liquefactions + (s.liquefaction_armed ? to_first : 0.0)) / config_.max_liquefactions);
  if (config_.post_liquefaction_cycles >= 0) {
    if (s.first_liquefaction_cycles < 0.0 || config_.post_liquefaction_cycles == 0)
      f = std::max(f, (config_.post_liquefaction_cycles == 0 ? 1.0 : 0.5) * to_first);
    else
      f = std::max(f, 0.5 + 0.5 * (continuous_cycles() - s.first_liquefaction_cycles) /
                                config_.post_liquefaction_cycles);
  }
  if (config_.max_strain > 0.0) f = std::max(f, std::fabs(s.eps_q) / config_.max_strain);
  if (config_.max_shear_time < 1e300)
    f = std::max(f, (s.last_time - s.shear_start_time) / config_.max_shear_time);
  return std::clamp(f, 0.0, 1.0);
}

void Protocol::detect(const Simulation& sim, bool force) {
  if (config_.deviator == DeviatorSource::wall) {
    state_.p_detect = state_.p_wall;
    state_.q_detect = state_.q_wall;
    return;
  }
  if (!force && config_.detect_interval > 1 &&
      sim.steps % static_cast<std::uint64_t>(config_.detect_interval) != 0)
    return;
  const ContactStress c = contact_stress(sim);
  state_.p_detect = c.p;
  state_.q_detect = c.q;
}

void Protocol::set_shear_wall_speeds(Simulation& sim) {
  const double dt = sim.dt();
  const double lx = sim.box_length(0), ly = sim.box_length(1), lz = sim.box_length(2);
  const double lz_next = lz + state_.direction * state_.v_z * dt;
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
    if (std::fabs(sim.wall_stress(a, 1) / config_.sigma_w - 1.0) > config_.stress_tolerance)
      return false;
  return true;
}

StaticMeasures Protocol::static_measures(const Simulation& sim) const {
  // The source's criterion averages over all particles; `touching` excludes rattlers (a
  // rattler spinning freely in its cage has nothing to damp its rotation).
  const Particles& P = sim.particles;
  const auto& Q = sim.pairs();
  const bool all = config_.static_average == StaticAverage::all;
  std::vector<std::uint8_t> touching(all ? 0 : P.size(), 0);
  std::size_t contacts = 0, sliding = 0;
  for (std::size_t k = 0; k < Q.size(); ++k) {
    if (!(Q.state[k] & Simulation::touching_bit)) continue;
    const std::size_t i = Q.i[k], j = Q.j[k];
    if (!all) touching[i] = touching[j] = 1;
    ++contacts;
    if (!(Q.state[k] & Simulation::sliding_bit)) continue;
    // The engine flags a contact whose tangential trial force reached the Coulomb limit, also
    // when it does not move: a packing at rest keeps every contact that reached the limit in
    // compression flagged for ever (the 4913-sphere μ_s = 0.2 sample: 13 % of its contacts at
    // a mean speed of 3e-9 m/s). A contact slides when it is at the limit and slips, at the
    // contact point, faster than the static speed threshold.
    const V3 d = P.position[i] - P.position[j];
    const double dist = norm(d);
    if (dist <= 0.0) continue;
    const V3 n = (1.0 / dist) * d;
    const double overlap = P.radius[i] + P.radius[j] - dist;
    const double ai = P.radius[i] - 0.5 * overlap, aj = P.radius[j] - 0.5 * overlap;
    const V3 v_ij = P.velocity[i] - P.velocity[j] +
                    cross(n, ai * P.angular_velocity[i] + aj * P.angular_velocity[j]);
    const V3 slip = v_ij - dot(v_ij, n) * n;
    if (norm(slip) >= config_.static_speed) ++sliding;
  }
  StaticMeasures m;
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (!all && !touching[i]) continue;
    m.mean_speed += norm(P.velocity[i]);
    m.mean_angular_speed += norm(P.angular_velocity[i]);
    ++m.counted;
  }
  if (m.counted > 0) {
    m.mean_speed /= static_cast<double>(m.counted);
    m.mean_angular_speed /= static_cast<double>(m.counted);
  }
  m.contacts = contacts;
  m.sliding_fraction =
      contacts > 0 ? static_cast<double>(sliding) / static_cast<double>(contacts) : 1.0;
  return m;
}

std::size_t Protocol::rest_rattlers(Simulation& sim) {
  Particles& P = sim.particles;
  const auto& Q = sim.pairs();
  std::vector<std::uint8_t> touching(P.size(), 0);
  for (std::size_t k = 0; k < Q.size(); ++k)
    if (Q.state[k] & Simulation::touching_bit) touching[Q.i[k]] = touching[Q.j[k]] = 1;
  std::size_t rested = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (touching[i]) continue;
    bool on_wall = false;
    for (int axis = 0; axis < 3 && !on_wall; ++axis)  // the engine's wall-contact test
      on_wall = P.position[i][axis] - sim.walls[2 * axis].position < P.radius[i] ||
                sim.walls[2 * axis + 1].position - P.position[i][axis] < P.radius[i];
    if (on_wall) continue;
    // No contact: no force acts on it, so velocity Verlet's next half kick adds nothing.
    P.velocity[i] = V3{};
    P.angular_velocity[i] = V3{};
    ++rested;
  }
  return rested;
}

bool Protocol::static_criterion(const Simulation& sim) const {
  const StaticMeasures m = static_measures(sim);
  if (m.contacts == 0 || m.counted == 0) return false;
  return m.mean_speed < config_.static_speed &&
         m.mean_angular_speed < config_.static_angular_speed &&
         m.sliding_fraction < config_.static_sliding_fraction;
}

double Protocol::static_ratio(const StaticMeasures& m) const {
  if (m.contacts == 0 || m.counted == 0) return HUGE_VAL;
  return std::max({m.mean_speed / config_.static_speed,
                   m.mean_angular_speed / config_.static_angular_speed,
                   m.sliding_fraction / config_.static_sliding_fraction});
}

bool StaticFloor::reached(double time, double ratio) {
  if (!(window_ > 0.0) || !std::isfinite(ratio)) return false;
  // A new window whenever the worst measure halves: the packing is still settling.
  if (start_ < 0.0 || ratio < 0.5 * start_ratio_) {
    start_ = time;
    start_ratio_ = ratio;
    return false;
  }
  return time - start_ >= window_ && ratio <= max_ratio_;
}

StepEvents Protocol::advance(Simulation& sim) {
  StepEvents ev;
  if (state_.phase == Phase::done) return ev;
  if (!(solid_volume_ > 0.0)) grain_data(sim);  // a protocol restored without begin()
  if (state_.phase == Phase::shear) set_shear_wall_speeds(sim);
  sim.step();
  state_.p_wall = (sim.wall_stress(0) + sim.wall_stress(1) + sim.wall_stress(2)) / 3.0;
  state_.q_wall = sim.wall_stress(2) - 0.5 * (sim.wall_stress(0) + sim.wall_stress(1));

  if (state_.phase == Phase::compress || state_.phase == Phase::equilibrate) {
    if (sim.time - state_.phase_start_time > config_.max_preparation_time) {
      const StaticMeasures m = static_measures(sim);
      throw Error(
          ErrorKind::numerical,
          fmt::format(
              "sample preparation did not reach the static state within {} s of simulated {} "
              "(wall stresses {:.4g}, {:.4g}, {:.4g} kPa; over {}{}{} particles: mean speed {:.3g} "
              "m/s, "
              "mean angular speed {:.3g} rad/s; sliding fraction {:.3g})",
              config_.max_preparation_time, to_string(state_.phase), sim.wall_stress(0) / 1e3,
              sim.wall_stress(1) / 1e3, sim.wall_stress(2) / 1e3,
              config_.static_average == StaticAverage::all ? "all " : "", m.counted,
              config_.static_average == StaticAverage::all ? "" : " touching", m.mean_speed,
              m.mean_angular_speed, m.sliding_fraction),
          {.key = "protocol.max_preparation_time_s",
           .value = fmt::format("{}", config_.max_preparation_time),
           .allowed = "a longer time, a faster servo, looser static thresholds, the floor rule "
                      "(protocol.static_floor_window_s) or static_average = \"touching\" (free "
                      "rattlers keep their spin)"});
    }
    update_servo_gain(sim);
    if (state_.phase == Phase::compress && config_.approach_speed > 0.0 && !state_.approach_done &&
        !approaching(sim)) {
      state_.approach_done = true;  // the gas has become dense: hand over to the servo
      set_servo(sim);
    }
    if (sim.time >= state_.next_check_time) {
      state_.next_check_time = sim.time + config_.check_interval;
      const bool held = state_.phase == Phase::equilibrate && stresses_at_target(sim);
      const bool static_now = held && static_criterion(sim);
      ev.at_floor =
          held && !static_now && floor_.reached(sim.time, static_ratio(static_measures(sim)));
      if (state_.phase == Phase::compress && !approaching(sim) && stresses_at_target(sim)) {
        enter(sim, Phase::equilibrate);
        ev.phase_changed = true;
      } else if (static_now || ev.at_floor) {
        enter(sim, Phase::shear);
        ev.phase_changed = true;
        ev.prepared = true;
        if (config_.prepare_only) {
          state_.stop_code = by_preparation;
          enter(sim, Phase::done);
        }
      } else if (state_.phase == Phase::equilibrate && config_.rest_rattlers) {
        // After the check, so a check never sees rattlers rested in the same step.
        rest_rattlers(sim);
      }
    }
    return ev;
  }

  // Shearing.
  detect(sim, false);
  const double p = state_.p_detect, q = state_.q_detect;
  if (config_.rate_control) state_.v_z = controlled_v_z(sim, p);
  const std::array<double, 3> e = strains(sim);
  state_.eps_q = (2.0 / 3.0) * (e[2] - 0.5 * (e[0] + e[1]));
  state_.max_abs_volume_error =
      std::max(state_.max_abs_volume_error, std::fabs(sim.box_volume() / state_.volume0 - 1.0));
  if (p < config_.p_th) {
    state_.semifluid_time += sim.dt();
    state_.semifluid_strain += std::fabs(state_.eps_q - state_.last_eps_q);
  }
  state_.last_eps_q = state_.eps_q;
  state_.last_time = sim.time;
  if (state_.p0 > 0.0)
    state_.max_r_u = std::max(state_.max_r_u, (q / 3.0 + state_.p0 - p) / state_.p0);
  {
    const double target = state_.direction < 0 ? config_.q_amp : -config_.q_amp;
    const double span = target - state_.half_start_q;
    const double fraction = span != 0.0 ? (q - state_.half_start_q) / span : 0.0;
    state_.half_progress = std::max(state_.half_progress, std::clamp(fraction, 0.0, 0.999));
  }

  if (state_.liquefaction_armed && p <= config_.liquefaction_ratio * state_.p0) {
    state_.liquefaction_armed = false;
    ++state_.liquefactions;
    ev.liquefied = true;
    if (state_.first_liquefaction_cycles < 0.0) {
      state_.first_liquefaction_cycles = cycles();
      state_.first_liquefaction_time = sim.time;
    }
  } else if (!state_.liquefaction_armed && p > 10.0 * config_.liquefaction_ratio * state_.p0) {
    state_.liquefaction_armed = true;  // a new event needs a recovery first (hysteresis)
  }

  const bool reverse =
      (state_.direction < 0 && q >= config_.q_amp) || (state_.direction > 0 && q <= -config_.q_amp);
  if (reverse) {
    ev.half_cycle_finished = true;
    ev.half_cycle = {state_.half_cycles,
                     state_.half_start_time,
                     sim.time,
                     state_.eps_q - state_.half_start_eps_q,
                     state_.semifluid_time,
                     state_.semifluid_strain};
    ++state_.half_cycles;
    state_.direction = static_cast<std::int8_t>(-state_.direction);
    state_.half_start_time = sim.time;
    state_.half_start_eps_q = state_.eps_q;
    state_.half_start_q = q;
    state_.half_progress = 0.0;
    state_.semifluid_time = 0.0;
    state_.semifluid_strain = 0.0;
  }

  std::uint8_t stop = not_stopped;
  if (config_.max_cycles > 0 && state_.half_cycles >= 2 * config_.max_cycles)
    stop = by_cycles;
  else if (config_.max_liquefactions > 0 && state_.liquefactions >= config_.max_liquefactions)
    stop = by_liquefactions;
  else if (config_.post_liquefaction_cycles >= 0 && state_.first_liquefaction_cycles >= 0.0 &&
           cycles() >= state_.first_liquefaction_cycles + config_.post_liquefaction_cycles)
    stop = by_post_liquefaction;
  else if (config_.max_strain > 0.0 && std::fabs(state_.eps_q) >= config_.max_strain)
    stop = by_strain;
  else if (sim.time - state_.shear_start_time >= config_.max_shear_time)
    stop = by_time;
  if (stop != not_stopped) {
    state_.stop_code = stop;
    enter(sim, Phase::done);
    ev.phase_changed = true;
  }
  return ev;
}

}  // namespace liquefy::dem
