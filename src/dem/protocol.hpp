#pragma once
// The source's test as a state machine over a Simulation:
//   compress    six stress-controlled walls servo to sigma_w with the preparation friction
//               (optionally preceded by a fast approach of the walls through the gas phase)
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

enum class ServoLaw : std::uint8_t {
  /// speed = G (sigma - sigma_w) with G = 1 / (2 n sqrt(K rho_b)): the box closes its
  /// stress error in n elastic-wave crossings of the current packing, whose bulk modulus
  /// K = z k_n Phi / (6 pi R_mean) (affine estimate for linear contacts; z = (2c - N<1> -
  /// 2 N<2>)/N: floaters' contacts, e.g. a gas's binary collisions, add no stiffness) and bulk
  /// density rho_b = Phi rho are updated as it forms. A dilute or barely touching packing
  /// has K ~ 0, so the walls run at servo_max_speed until the network carries load; near
  /// the target the loop stays slower than the waves in the sample (no servo oscillation).
  bulk_stiffness = 2,
  /// speed = servo_gain (sigma - sigma_w) with a fixed gain.
  fixed_gain = 0,
  /// speed = (sigma - sigma_w) A / (N_wall_contacts k_n) / (servo_relaxation t_c): closes
  /// the wall's own overlap error in a fixed time (crawls when many light contacts touch).
  contact_stiffness = 1,
};
/// Which deviator drives reversal, liquefaction and semifluidized detection.
enum class DeviatorSource : std::uint8_t {
  contact = 0,  ///< the source's: q = s_zz - s_xx and p of the contact stress
  wall = 1,     ///< wall stresses: q = w_z - (w_x + w_y)/2, p = mean wall stress
};
/// Which particles the static criterion's mean speeds average over.
enum class StaticAverage : std::uint8_t { all = 0, touching = 1 };

struct ProtocolConfig {
  // Preparation
  double sigma_w = 100e3;    ///< isotropic target [Pa]
  double mu_compress = 0.3;  ///< sliding friction during preparation
  int servo_walls = 6;       ///< 6: all walls servo (source); 3: upper walls only, lower fixed
  ServoLaw servo_law = ServoLaw::bulk_stiffness;
  double servo_max_speed = 0.1;  ///< [m/s]
  double servo_gain = 0.0;       ///< fixed_gain law [m/s/Pa]; 0 = servo_max_speed / sigma_w
  double servo_wave_crossings =
      5.0;                         ///< bulk_stiffness law: n, the relaxation time in wave crossings
  int servo_update_interval = 64;  ///< bulk_stiffness law: steps between gain updates
  double servo_relaxation =
      50.0;  ///< contact_stiffness law: relaxation time in contact durations t_c
  /// Approach: while the solid fraction is below approach_solid_fraction the servo walls
  /// move inwards at approach_speed (a dilute gas carries no stress to control). 0: off.
  double approach_speed = 0.0;  ///< [m/s]
  double approach_solid_fraction = 0.0;
  double stress_tolerance = 0.02;      ///< |wall stress / sigma_w - 1| to leave compression
  double static_speed = 1e-8;          ///< mean translational speed threshold [m/s]
  double static_angular_speed = 1e-8;  ///< mean angular speed threshold [rad/s]
  double static_sliding_fraction = 0.01;
  StaticAverage static_average = StaticAverage::all;
  /// During equilibration, after each static check, the particles without any particle or
  /// wall contact (rattlers in free flight) are set at rest. They carry no stress, but
  /// nothing damps them between collisions, so their speed decays only algebraically and
  /// each collision re-excites the network: without this the source's all-particle
  /// criterion is out of reach (docs/dem.md, "Why equilibration needs resting rattlers").
  bool rest_rattlers = true;
  double check_interval = 1e-5;  ///< simulated seconds between static-criterion checks
  /// The static criterion's floor rule (0: off, the source's criterion alone). A packing
  /// whose worst measure (the largest of mean speed, mean spin and sliding fraction over its
  /// threshold) has not halved within this much simulated time, and sits at most
  /// static_floor_max_ratio times above its threshold, is prepared "at its floor": what is
  /// left is a noise floor of the step, not a decay (docs/dem.md, "The spin floor"). The
  /// window is not checkpointed: a resumed run starts a new one.
  double static_floor_window = 0.0;      ///< [s] simulated
  double static_floor_max_ratio = 10.0;  ///< the worst measure over its threshold, at most
  double max_preparation_time = 1.0;     ///< [s] of simulated time (input error if exceeded)
  // Cyclic shearing
  double mu_shear = 0.5;
  double v_z = 1e-3;  ///< rate of change of the box height |dl_z/dt| [m/s]
  /// Quasi-static rate control: v_z adapts so that I = (v_z/l_z) d sqrt(rho/p) stays at
  /// target_inertial_number (p the current mean stress of the detection source), bounded
  /// by [v_z_min, v_z_max].
  bool rate_control = false;
  double target_inertial_number = 1e-4;
  double v_z_min = 1e-5;  ///< [m/s]
  double v_z_max = 0.1;   ///< [m/s]
  double q_amp = 30e3;    ///< reversal deviator [Pa]
  DeviatorSource deviator = DeviatorSource::contact;
  int detect_interval = 16;  ///< steps between evaluations of the contact stress (contact deviator)
  double liquefaction_ratio = 0.01;  ///< liquefied when p <= ratio p0
  double p_th = 1e3;                 ///< semifluidized state below this mean stress [Pa]
  int max_cycles = 50;
  int max_liquefactions = 0;  ///< stop after this many liquefaction events (0: off)
  int post_liquefaction_cycles =
      -1;                         ///< stop this many cycles after the first liquefaction (-1: off)
  double max_strain = 0.0;        ///< stop when |eps_q| reaches it (0: off)
  double max_shear_time = 1e300;  ///< [s] simulated
  bool skip_preparation = false;  ///< start shearing at once (a prepared packing)
  bool prepare_only = false;      ///< stop when the sample is prepared (static at sigma_w)
};

/// Everything the protocol remembers between steps; trivially copyable for checkpoints.
struct ProtocolState {
  Phase phase = Phase::compress;
  std::int8_t direction = -1;  ///< -1: top moves down (compression), +1: extension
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
  // Values of the last step (walls) and of the last detection (contact or wall, per config)
  double p_wall = 0.0, q_wall = 0.0, eps_q = 0.0;
  double p_detect = 0.0, q_detect = 0.0;
  double v_z = 0.0;            ///< current |dl_z/dt| [m/s] (rate control changes it)
  double half_start_q = 0.0;   ///< deviator at the start of the current half-cycle
  double half_progress = 0.0;  ///< running max of the current half-cycle's fraction in [0, 1)
  double max_r_u = 0.0;        ///< largest r_u so far (progress towards liquefaction)
  double last_time = 0.0;      ///< simulated time of the last shearing step
  bool approach_done = false;  ///< the fast approach has handed over to the servo
  double e0 = 0.0, z0 = 0.0;   ///< void ratio and coordination z_I at the start of shearing
  double z0_walls = 0.0, a_c0 = 0.0;  ///< z_I with wall contacts and contact anisotropy there
  double max_abs_volume_error = 0.0;
  std::uint8_t stop_code = 0;  ///< why the run stopped (see stop_reason())
};
static_assert(std::is_trivially_copyable_v<ProtocolState>);

/// One finished half-cycle (written to half_cycles.csv).
struct HalfCycle {
  int index = 0;
  double start_time = 0.0, end_time = 0.0;
  double strain_increment = 0.0;  ///< eps_q change over the half-cycle
  double semifluid_time = 0.0;    ///< time with p < p_th
  double semifluid_strain = 0.0;  ///< |d eps_q| accumulated with p < p_th
};

struct StepEvents {
  bool phase_changed = false;
  bool half_cycle_finished = false;
  bool liquefied = false;  ///< a liquefaction event started this step
  bool prepared = false;   ///< the static criterion held: the sample is prepared
  bool at_floor = false;   ///< prepared by the floor rule, not by the thresholds
  HalfCycle half_cycle;
};

/// What the static criterion looks at (means over the particles it averages over).
struct StaticMeasures {
  double mean_speed = 0.0, mean_angular_speed = 0.0, sliding_fraction = 0.0;
  std::size_t counted = 0, contacts = 0;
};

/// The static criterion's floor rule (ProtocolConfig::static_floor_window): fed the worst
/// static ratio at each check, it says when that ratio has gone a whole window without
/// halving while at most max_ratio. A window starts at the first check and again at every
/// halving.
class StaticFloor {
 public:
  StaticFloor(double window, double max_ratio) : window_(window), max_ratio_(max_ratio) {}
  bool reached(double time, double ratio);

 private:
  double window_, max_ratio_;
  double start_ = -1.0, start_ratio_ = 0.0;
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
  /// True during the fast approach of the walls (compression, solid fraction below the switch).
  bool in_approach(const Simulation& sim) const { return approaching(sim); }

  ProtocolState& state() { return state_; }
  const ProtocolState& state() const { return state_; }
  const ProtocolConfig& config() const { return config_; }
  /// Completed cycles (steps of 1/2 at each reversal).
  double cycles() const { return 0.5 * state_.half_cycles; }
  /// Cycles including the fraction of the current half-cycle by its deviator (continuous).
  double continuous_cycles() const { return 0.5 * (state_.half_cycles + state_.half_progress); }
  /// Fraction of the run done by its stop rules, for progress and ETA (preparation excluded).
  double shear_progress() const;
  /// I = (v_z/l_z) d_mean sqrt(rho/p) at the current v_z; p = sigma_w by default (the
  /// source's definition), or the given mean stress.
  double inertial_number(const Simulation& sim, double p = 0.0) const;
  /// v_z that gives the target inertial number at mean stress p (rate control), bounded.
  double controlled_v_z(const Simulation& sim, double p) const;
  /// What the static criterion sees now (means over the particles it averages over).
  StaticMeasures static_measures(const Simulation& sim) const;
  /// The largest of the three static measures over its threshold (the criterion holds
  /// when it is below 1).
  double static_ratio(const StaticMeasures& m) const;
  /// Sets the particles without any particle or wall contact at rest; returns how many.
  static std::size_t rest_rattlers(Simulation& sim);
  /// eps_ii = -(l_i - L_i)/L_i (compression positive) from the wall positions.
  std::array<double, 3> strains(const Simulation& sim) const;

 private:
  void enter(Simulation& sim, Phase phase);
  void set_servo(Simulation& sim);
  void set_shear_wall_speeds(Simulation& sim);
  bool static_criterion(const Simulation& sim) const;
  bool stresses_at_target(const Simulation& sim) const;
  void detect(const Simulation& sim, bool force);
  void grain_data(const Simulation& sim);
  bool approaching(const Simulation& sim) const;
  double bulk_stiffness_gain(const Simulation& sim) const;
  void update_servo_gain(Simulation& sim);

  double mean_diameter_ = 0.0, grain_density_ = 0.0, solid_volume_ = 0.0;

  ProtocolConfig config_;
  ProtocolState state_;
  double contact_duration_ = 0.0;
  StaticFloor floor_{config_.static_floor_window,
                     config_.static_floor_max_ratio};  ///< not checkpointed
};

}  // namespace liquefy::dem
