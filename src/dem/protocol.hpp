#pragma once
// The source's test as a state machine over a Simulation:
//   compress    six stress-controlled walls servo to sigma_w with the preparation friction
//   equilibrate hold the servo until the static criterion holds (mean speeds, sliding)
//   shear       friction switched, constant-volume cyclic triaxial with reversal at +-q_amp
//   done        a stop rule fired (cycles, liquefaction events, strain, time)
// Protocol::advance() does exactly one engine step plus the state-machine bookkeeping, so a
// checkpoint between two calls (engine + ProtocolState + RNG) continues bitwise identically.

#include <array>
#include <cstdint>
#include <string>
#include <type_traits>

#include "dem/simulation.hpp"

namespace liquefy::dem {

enum class Phase : std::uint8_t { compress = 0, equilibrate = 1, shear = 2, done = 3 };
const char* to_string(Phase phase);

struct ProtocolConfig {
  // Preparation
  double sigma_w = 100e3;           ///< isotropic target [Pa]
  double mu_compress = 0.3;         ///< sliding friction during preparation
  double servo_max_speed = 0.1;     ///< [m/s]
  double servo_gain = 0.0;          ///< [m/s/Pa]; 0 = adaptive (Wall::servo_relax_time)
  double servo_relaxation = 50.0;   ///< adaptive servo relaxation time in contact durations t_c
  double stress_tolerance = 0.02;   ///< |wall stress / sigma_w - 1| to leave compression
  double static_speed = 1e-8;       ///< mean translational speed threshold [m/s]
  double static_angular_speed = 1e-8;  ///< mean angular speed threshold [rad/s]
  double static_sliding_fraction = 0.01;
  double check_interval = 1e-5;     ///< simulated seconds between static-criterion checks
  double max_preparation_time = 1.0;  ///< [s] of simulated time (input error if exceeded)
  // Cyclic shearing
  double mu_shear = 0.5;
  double v_z = 1e-3;                ///< rate of change of the box height |dl_z/dt| [m/s]
  double q_amp = 30e3;              ///< reversal deviator [Pa]
  double liquefaction_ratio = 0.01; ///< liquefied when p <= ratio p0
  double p_th = 1e3;                ///< semifluidized state below this mean stress [Pa]
  int max_cycles = 50;
  int max_liquefactions = 0;        ///< stop after this many liquefaction events (0: off)
  int post_liquefaction_cycles = -1;  ///< stop this many cycles after the first liquefaction (-1: off)
  double max_strain = 0.0;          ///< stop when |eps_q| reaches it (0: off)
  double max_shear_time = 1e300;    ///< [s] simulated
  bool skip_preparation = false;    ///< start shearing at once (a prepared packing)
};

/// Everything the protocol remembers between steps; trivially copyable for checkpoints.
struct ProtocolState {
  Phase phase = Phase::compress;
  std::int8_t direction = -1;       ///< -1: top moves down (compression), +1: extension
  bool liquefaction_armed = true;
  double phase_start_time = 0.0;
  double next_check_time = 0.0;
  std::array<double, 3> length0{};  ///< box lengths at the start of shearing
  double volume0 = 0.0;
  double p0 = 0.0;
  double shear_start_time = 0.0;
  int half_cycles = 0;
  int liquefactions = 0;
  double first_liquefaction_cycles = -1.0;  ///< N at the first liquefaction
  double first_liquefaction_time = -1.0;
  // Current half-cycle
  double half_start_time = 0.0;
  double half_start_eps_q = 0.0;
  double semifluid_time = 0.0;
  double semifluid_strain = 0.0;
  double last_eps_q = 0.0;
  // Values of the last step (walls)
  double p_wall = 0.0, q_wall = 0.0, eps_q = 0.0;
  double e0 = 0.0, z0 = 0.0;        ///< void ratio and coordination at the start of shearing
  double max_abs_volume_error = 0.0;
  std::uint8_t stop_code = 0;       ///< why the run stopped (see stop_reason())
};
static_assert(std::is_trivially_copyable_v<ProtocolState>);

/// One finished half-cycle (written to half_cycles.csv).
struct HalfCycle {
  int index = 0;
  double start_time = 0.0, end_time = 0.0;
  double strain_increment = 0.0;   ///< eps_q change over the half-cycle
  double semifluid_time = 0.0;     ///< time with p < p_th
  double semifluid_strain = 0.0;   ///< |d eps_q| accumulated with p < p_th
};

struct StepEvents {
  bool phase_changed = false;
  bool half_cycle_finished = false;
  bool liquefied = false;          ///< a liquefaction event started this step
  HalfCycle half_cycle;
};

class Protocol {
 public:
  explicit Protocol(const ProtocolConfig& config) : config_(config) {}
  /// Configures the walls for the current phase (call once before the first advance()).
  void begin(Simulation& sim);
  /// Shortest contact duration, for the adaptive servo (set by the driver before begin()).
  void set_contact_duration(double t_c) { contact_duration_ = t_c; }
  /// One engine step plus bookkeeping. Returns what happened.
  StepEvents advance(Simulation& sim);
  bool done() const { return state_.phase == Phase::done; }
  std::string stop_reason() const;

  ProtocolState& state() { return state_; }
  const ProtocolState& state() const { return state_; }
  const ProtocolConfig& config() const { return config_; }
  double cycles() const { return 0.5 * state_.half_cycles; }
  /// Axial strain rate dl_z/dt / l_z during shearing [1/s] and the inertial number.
  double inertial_number(const Simulation& sim) const;
  /// eps_ii = -(l_i - L_i)/L_i (compression positive) from the wall positions.
  std::array<double, 3> strains(const Simulation& sim) const;

 private:
  void enter(Simulation& sim, Phase phase);
  void set_servo(Simulation& sim);
  void set_shear_wall_speeds(Simulation& sim);
  bool static_criterion(const Simulation& sim) const;
  bool stresses_at_target(const Simulation& sim) const;

  ProtocolConfig config_;
  ProtocolState state_;
  double contact_duration_ = 0.0;
};

}  // namespace liquefy::dem
