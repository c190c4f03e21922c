#pragma once
// The continuum platform: explicit Lagrangian finite differences in the style of FLAC on a
// quad grid, any material of the library per zone, coupled saturated pore fluid.
//
// Sign conventions. Inside the solver stresses and strains are tension positive (σ, ε) and
// pore pressure u is compression positive, total stress σ = σ' − u I. The material library
// is compression positive; the conversion happens in one place (material_strain /
// solver_stress in model.cpp). Everything a user reads from a Model (effective_stress,
// total vertical stress, ...) is compression positive, soil-mechanics style.
//
// One step (central differences, velocities at half steps):
//   zones (parallel): Δε from velocities → material update per triangle (4 calls per zone)
//     → corner forces from σ' − u I (+ Rayleigh stiffness part) → fluid volume changes and
//     Darcy inflows per corner;
//   nodes (parallel): pore pressure update from the zones' fluid terms (coupled runs);
//   nodes (parallel, each gathering its zones in a fixed order, so results do not depend on
//     the thread count): velocity update with damping and boundary conditions, displacement.
// The passes are worksharing loops of one parallel region per step (Model::dynamic_step).

#include <array>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "continuum/grid.hpp"
#include "continuum/kernel.hpp"
#include "continuum/motion.hpp"
#include "material/material.hpp"

namespace liquefy::continuum {

enum class Axis : std::uint8_t { x = 0, z = 1 };

/// What a zone keeps of the material state of its four triangles between steps.
enum class ZoneStateMode : std::uint8_t {
  /// The source's sub-zone averaging (Barrero 2019, appendix A.3.4): after the four triangle
  /// updates of a step the whole state (stress, void ratio, every internal variable) is
  /// averaged over the zone, area-weighted with each overlay counting ½, drift-corrected when
  /// the average lies outside the yield surface, and given to every triangle.
  zone,
  /// Each triangle keeps its own state; only the mean stress is averaged per overlay when
  /// pressure averaging is on (set_pressure_averaging, FLAC's mixed discretization).
  triangles,
  /// One set of internal variables per zone, one stress per triangle (a FLAC constitutive
  /// model instance belongs to a zone and sees each sub-zone's own stress): after the four
  /// updates (and the overlay pressure averaging when on) the void ratio and every internal
  /// variable are averaged over the zone as in `zone`, each triangle keeps its own stress,
  /// and a triangle whose stress lies outside the surface of the averaged variables is
  /// drift-corrected.
  variables,
};

struct FluidProperties {
  double water_bulk_modulus = 2.2e9;  ///< K_w [Pa]
  double water_unit_weight = 9810.0;  ///< γ_w [N/m³]: hydraulic conductivity k → mobility k/γ_w
  /// ρ_w = γ_w / 9.81; the fluid's weight in Darcy's law uses the model's gravity.
  double water_density() const { return water_unit_weight / 9.81; }
};

struct StaticOptions {
  double ratio_limit = 1e-6;  ///< converged when max unbalanced-force ratio < this
  long max_steps = 200000;
  double local_damping = 0.8;
  double safety_factor = 0.8;
};

struct StaticResult {
  bool converged = false;
  bool interrupted = false;
  long steps = 0;
  double ratio = 0.0;
};

struct DynamicOptions {
  double safety_factor = 0.8;  ///< Δt = safety × critical Δt
  double timestep = 0.0;       ///< 0: automatic; a value above the stable limit is an input error
  double rayleigh_xi = 0.0;    ///< ξ_min (fraction, 0.01 = 1 %)
  double rayleigh_frequency = 1.0;  ///< f_min [Hz]
  double local_damping =
      0.0;  ///< optional local damping in dynamic runs (quasi-static consolidation)
};

/// Critical time steps, printed by the drivers before a dynamic stage.
struct TimestepInfo {
  double mechanical = 0.0;  ///< min over zones A / (C_p d_max), C_p with K_w/n when coupled
  double skeleton = 0.0;    ///< the same without the pore fluid (what Rayleigh β damps)
  double fluid = 0.0;       ///< diffusivity limit (infinite when flow is off)
  double rayleigh_factor =
      1.0;              ///< reduction of the skeleton limit by stiffness-proportional damping
  double chosen = 0.0;  ///< safety × min(mechanical, skeleton × rayleigh_factor, fluid)
};

class Model {
 public:
  explicit Model(Grid grid);

  const Grid& grid() const { return grid_; }
  int node_count() const { return static_cast<int>(grid_.nodes.size()); }
  int zone_count() const { return static_cast<int>(grid_.zones.size()); }

  // ----- properties and stages -------------------------------------------------------------
  /// Assigns a model with a fresh state at zero stress (or at `stress`, compression positive).
  void set_material(const std::string& zone_group, const material::MaterialModel& model,
                    double void_ratio, const Sym3& stress = Sym3::Zero());
  /// Model switch between stages: the new model's state is initialised from each triangle's
  /// current effective stress; `void_ratio` ≤ 0 keeps the current one.
  void switch_material(const std::string& zone_group, const material::MaterialModel& model,
                       double void_ratio);
  /// The model of a group without touching its states: a restart rebuilds the case's model
  /// switches this way before load_state brings the states (which must match).
  void assign_model(const std::string& zone_group, const material::MaterialModel& model);
  /// Initial stress of one zone (compression positive): a fresh state of its model on each
  /// triangle, e.g. a geostatic field computed by the caller.
  void set_zone_stress(int zone, const Sym3& stress, double void_ratio);
  void set_density(const std::string& zone_group, double density);  ///< total (saturated) [kg/m³]
  void set_permeability(const std::string& zone_group, double hydraulic_conductivity);  ///< k [m/s]
  /// Construction stages: inactive zones carry no mass, stiffness or load.
  void set_active(const std::string& zone_group, bool active);
  void set_gravity(double g) {
    gravity_ = g;
    dirty_ = true;
  }

  void fix(const std::string& node_group, Axis axis);
  void free(const std::string& node_group, Axis axis);
  /// Velocity history on a dof: v(t) = scale × history(t). Fixed + prescribed on the same
  /// component is an input error.
  void prescribe_velocity(const std::string& node_group, Axis axis,
                          std::shared_ptr<const TimeSeries> history, double scale = 1.0);
  void clear_prescribed_velocity(const std::string& node_group, Axis axis);
  /// Compliant (absorbing) base: Lysmer & Kuhlemeyer (1969) dashpots with the input entering
  /// as an upgoing shear wave (Joyner & Chen 1975). Each node of the group gets the boundary
  /// force L_n [ρ V_s (2 v_in(t) − v_x), −ρ V_p v_z], L_n its share of the group's boundary
  /// edges; `input_velocity` is the upgoing (outcrop/2) velocity. Dynamic stages only.
  void set_compliant_base(const std::string& node_group, double density, double shear_wave_speed,
                          double p_wave_speed, std::shared_ptr<const TimeSeries> input_velocity);

  /// Normal pressure on boundary edges whose both nodes are in the group (compression on the
  /// surface positive), varying with position.
  void set_normal_pressure(const std::string& node_group,
                           const std::function<double(Point2)>& pressure);
  void clear_normal_pressure();

  // ----- pore fluid -------------------------------------------------------------------------
  /// Enables the saturated pore fluid on the whole grid.
  void enable_fluid(const FluidProperties& fluid);
  bool fluid_enabled() const { return fluid_enabled_; }
  /// Darcy flow on/off (off: undrained, Δu = −(K_w/n) Δε_v per node).
  void set_flow(bool on) { flow_ = on; }
  /// Pore storage S = Σ ¼ A n / K_w from the porosity n = e/(1+e) the zones' void ratios
  /// reach each step (on, default), or from the porosity at assembly, i.e. the start of the
  /// stage (off). The stable fluid time step is estimated at the start of a stage either way.
  void set_porosity_update(bool on) { porosity_update_ = on; }
  void fix_pore_pressure(const std::string& node_group,
                         const std::function<double(Point2)>& pressure);
  void free_pore_pressure(const std::string& node_group);
  /// u = ρ_w g (z_w − z) at every node below z_w, 0 above.
  void initialize_hydrostatic(double water_level);
  void set_pore_pressure(int node, double u) {
    pore_pressure_[node] = u;
    dirty_ = true;
  }
  /// Initial velocity of a node (free vibration problems); boundary conditions still apply.
  void set_velocity(int node, std::array<double, 2> v) { velocity_[node] = v; }

  /// Marks the current state as the reference for excess pore pressure, r_u and strains:
  /// u₀ per node, σ'_v0 per zone.
  void set_reference_state();
  void reset_displacements();

  // ----- solution ---------------------------------------------------------------------------
  TimestepInfo timestep_info(const DynamicOptions& options);
  /// Static equilibrium with local damping and density scaling; pore pressures held.
  StaticResult solve_static(const StaticOptions& options = {});
  /// Advances dynamic time by `duration` (rounded up to whole steps), calling `on_step` after
  /// each step. Returns false when interrupted (Ctrl-C) at a consistent state.
  bool run_dynamic(double duration, const DynamicOptions& options,
                   const std::function<void()>& on_step = {});
  /// One dynamic step of size dt (after prepare_dynamic).
  void prepare_dynamic(const DynamicOptions& options);
  void dynamic_step();
  double timestep() const { return dt_; }

  double time() const { return time_; }
  long steps() const { return steps_; }
  void set_stage_name(std::string name) { stage_name_ = std::move(name); }

  // ----- results (compression positive for stresses) -----------------------------------------
  std::array<double, 2> displacement(int node) const { return displacement_[node]; }
  std::array<double, 2> velocity(int node) const { return velocity_[node]; }
  std::array<double, 2> acceleration(int node) const { return acceleration_[node]; }
  double pore_pressure(int node) const { return pore_pressure_[node]; }
  double excess_pore_pressure(int node) const;
  /// Δu / σ'_v0 at a node, σ'_v0 the mean over its zones at the reference state.
  double pore_pressure_ratio(int node) const;
  /// Zone effective stress: mean of the two overlays (compression positive, Pa).
  Sym3 effective_stress(int zone) const;
  double zone_pore_pressure(int zone) const;
  /// Zone engineering shear strain γ_xz and volumetric strain since the reference state,
  /// compression positive (as the stresses: τ_xz and γ_xz have the same sign).
  double shear_strain(int zone) const;
  double volumetric_strain(int zone) const;
  double zone_void_ratio(int zone) const;
  const material::MaterialState& triangle_state(int zone, int triangle) const {
    return zones_[zone].state[triangle];
  }
  const material::MaterialModel& zone_model(int zone) const { return zones_[zone].model; }
  double unbalanced_force_ratio() const { return ratio_; }
  /// Mixed-discretization pressure averaging (on by default, as FLAC): after the material
  /// update the mean stress of the two triangles of an overlay is replaced by their
  /// area-weighted mean; a state the shift pushes outside its yield surface is returned to
  /// it by material::drift_correct. Off: the triangles keep their own states.
  /// Applies in ZoneStateMode::triangles only.
  void set_pressure_averaging(bool on) { average_pressure_ = on; }
  /// Integration options of every zone's material update ([integration] of the case file).
  void set_integration(const material::IntegrationOptions& options) { integration_ = options; }
  bool pressure_averaging() const { return average_pressure_; }
  void set_zone_state(ZoneStateMode mode) { zone_state_ = mode; }
  ZoneStateMode zone_state() const { return zone_state_; }
  /// Averaged states that were outside their yield surface and went through drift_correct.
  std::uint64_t drift_corrections() const;
  /// Averaged states that drift_correct could not return to the surface (the triangle kept
  /// its own integrated state instead), summed over zones.
  std::uint64_t drift_fallbacks() const;
  /// Attempts of update_with_retries (failed material updates taken again; each attempt counts),
  /// summed over zones since the start of the run.
  std::uint64_t material_retries() const;
  /// Material update calls and their sub-increments since the start of the run (what the
  /// material integration costs; not in checkpoints).
  std::uint64_t material_updates() const;
  std::uint64_t material_substeps() const;
  /// Force the supports exert on a node's fixed or prescribed components (N per m); zero on
  /// free components. Summed over a footing's nodes it is the footing load.
  std::array<double, 2> reaction(int node) const { return reaction_[node]; }

  // ----- checkpoint -------------------------------------------------------------------------
  /// Evolving state (time, nodal fields, zone states, and what assembly, masses and damping
  /// derived from them) to a binary stream; the configuration (grid, properties, boundaries,
  /// zone models, fluid flags) is rebuilt from the case. Restoring into a model configured
  /// the same way continues bitwise identically. load_state throws ErrorKind::io errors for
  /// a foreign, mismatched or truncated stream.
  void save_state(std::ostream& out) const;
  void load_state(std::istream& in);

 private:
  struct Zone {
    material::MaterialModel model = material::LinearElasticParams{1e6, 1e6};
    std::array<material::MaterialState, 4> state;
    std::array<InPlane, 4> stress_increment{};  ///< last Δσ' (tension positive), Rayleigh part
    double density = 0.0;
    double permeability = 0.0;
    bool active = true;
    bool has_material = false;
    InPlane strain{};  ///< zone strain since the reference (overlay mean), tension positive
    double reference_vertical_stress = 0.0;  ///< σ'_v0, compression positive
    std::uint64_t drift_corrections = 0;     ///< averaged states returned by drift_correct
    std::uint64_t drift_fallbacks = 0;       ///< averaged states drift_correct could not return
    std::uint64_t retries = 0;               ///< attempts of update_with_retries on failed updates
    std::uint64_t retries_failed = 0;        ///< failed updates every attempt failed on too
    std::uint64_t updates = 0;               ///< material update calls (cost accounting)
    std::uint64_t substeps = 0;              ///< their sub-increments
  };
  struct DofBc {
    bool fixed = false;
    std::shared_ptr<const TimeSeries> history;
    double scale = 1.0;
  };

  void assemble();
  /// pressure_force_ from the zone geometry (assembly and checkpoint restore).
  void build_pressure_force_operators();
  void zone_pass(double dt, bool dynamic, bool update_fluid);
  void fluid_pass();
  void node_pass(double dt, bool dynamic, double local_damping);
  void average_overlay_pressure(int zone);
  void average_zone_state(int zone);
  void average_zone_variables(int zone);
  std::vector<int> zones_of(const std::string& group) const;
  std::vector<int> nodes_of(const std::string& group) const;
  double zone_constrained_modulus(int zone) const;
  double zone_porosity(int zone) const;
  struct Failure;
  [[noreturn]] void material_failure(const Failure& failure) const;

  Grid grid_;
  std::vector<QuadGeometry> geometry_;
  std::vector<Zone> zones_;
  /// node → (zone, corner) in ascending zone order: the fixed gather order.
  std::vector<std::vector<std::pair<int, int>>> node_zones_;

  std::vector<std::array<double, 2>> displacement_, velocity_, acceleration_;
  std::vector<std::array<double, 2>> gravity_force_, traction_force_;
  std::vector<double> mass_;
  std::vector<std::array<DofBc, 2>> bc_;
  std::vector<double> pore_pressure_, reference_pore_pressure_, storage_;
  std::vector<char> pressure_fixed_;
  std::vector<char> node_active_;
  std::vector<double> unbalanced_;
  std::vector<std::array<double, 2>> reaction_;
  std::vector<std::array<double, 2>> dashpot_;  ///< compliant-base coefficients ρV L per node
  std::shared_ptr<const TimeSeries> base_input_;

  // Zone scratch written by the zone pass and gathered by the node pass.
  std::vector<std::array<std::array<double, 2>, 4>> zone_force_;
  std::vector<std::array<double, 4>> zone_fluid_;  ///< Δt·inflow − volume change per corner
  std::vector<double> zone_storage_;  ///< ¼ A n / K_w of the step's porosity (porosity update)
  std::vector<std::array<std::array<double, 2>, 4>> pressure_force_;  ///< ½ Σ A_t ∇N per corner

  material::IntegrationOptions integration_{};
  FluidProperties fluid_{};
  bool fluid_enabled_ = false;
  bool flow_ = false;
  double gravity_ = 9.81;
  bool dirty_ = true;
  bool dynamic_masses_ = false;
  bool average_pressure_ = true;
  ZoneStateMode zone_state_ = ZoneStateMode::variables;
  bool porosity_update_ = true;
  /// First zone (lowest index) whose material update failed in the current pass.
  struct Failure {
    int zone = -1;
    int triangle = 0;
    int substeps = 0;
    Sym3 increment = Sym3::Zero();  ///< the triangle's strain increment, compression positive
  };
  Failure failure_;

  double dt_ = 0.0;
  double rayleigh_alpha_ = 0.0, rayleigh_beta_ = 0.0;
  double dynamic_local_damping_ = 0.0;
  double time_ = 0.0;
  long steps_ = 0;
  double ratio_ = 0.0;
  std::string stage_name_ = "stage";
};

/// Attempts of update_with_retries and how many ended failed anyway.
struct RetryCount {
  std::uint64_t attempts = 0;
  std::uint64_t failed = 0;
};

/// material::update, and when it fails the documented retry ladder (docs/continuum.md,
/// "Material update retries"): the same integration with 10 and 100 × the cutting-plane
/// iterations on the whole increment, 10 × in 4 and in 16 parts, then error-controlled
/// sub-stepping on the whole increment and in 4 and 16 parts. Returns the first result that is
/// not `failed` (an `unreliable` one included), else the failed plain update.
/// The same in place (what the zone pass uses): `state` becomes the first successful result and
/// is left as it was when every attempt failed; returns that update's info (the failed plain
/// update's, its sub-increments summed over the attempts, when all failed).
material::UpdateInfo update_with_retries_in_place(const material::MaterialModel& model,
                                                  material::MaterialState& state,
                                                  const Sym3& increment,
                                                  const material::IntegrationOptions& options,
                                                  RetryCount& count);
material::MaterialUpdate update_with_retries(const material::MaterialModel& model,
                                             const material::MaterialState& start,
                                             const Sym3& increment,
                                             const material::IntegrationOptions& options,
                                             RetryCount& count);

/// Tension-positive in-plane solver quantities ↔ compression-positive material tensors: the
/// one place where the sign convention changes (material y = out of plane).
Sym3 material_strain(const InPlane& solver_strain);
InPlane solver_stress(const Sym3& material_stress);

}  // namespace liquefy::continuum
