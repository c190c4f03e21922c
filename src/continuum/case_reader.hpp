#pragma once
// `liquefy continuum` case files as data: the [mesh], [[material]], [fluid], [[motion]],
// [[recorder]], [[node_group]], [output], [solver], [checkpoint], [restart] and [[stage]]
// tables mapped onto a CaseConfig, every key validated (docs/continuum.md lists them). The
// stage runner (stage_runner.hpp) builds and runs the model from it.

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "continuum/grid.hpp"
#include "continuum/model.hpp"
#include "continuum/motion.hpp"
#include "core/error.hpp"
#include "io/case_file.hpp"
#include "material/material.hpp"
#include "material/reader.hpp"

namespace liquefy::continuum {

/// Accelerations in case files and outputs are in g of this size.
inline constexpr double kGravityUnits = 9.81;

struct MaterialEntry {
  std::string name;
  std::string group;
  material::MaterialModel model;
  material::MaterialSpec spec;  ///< the model as read: label, resolved parameters, warnings
  double density = 0;
  double void_ratio = 0;
  std::optional<double> permeability;
  bool assign = true;
  Sym3 initial_stress = Sym3::Zero();  ///< effective, compression positive [Pa]
};

/// A [[material]] entry: its own keys here, the model's through material::read_material (the
/// lab's reader, the same keys and messages); `integration` is the case's [integration].
MaterialEntry read_material(io::TableReader t, const material::IntegrationOptions& integration);

struct MotionEntry {
  std::string name;
  TimeSeries acceleration;  ///< processed, m/s²
  std::shared_ptr<TimeSeries> velocity;
};

MotionEntry read_motion(io::TableReader t);

enum class RecorderKind { node, zone, group };

struct Recorder {
  std::string name;
  RecorderKind kind = RecorderKind::node;
  int index = 0;
  std::string group;               ///< node group of a group recorder (resolved when sampling)
  std::vector<std::string> state;  ///< extra zone columns: material state variables
  ErrorContext state_context;
};

struct VelocityBc {
  std::string group;
  Axis axis = Axis::x;
  std::string motion;
  double scale = 1.0;
  std::optional<double> start;
};

struct StageConfig {
  std::string name;
  bool dynamic = false;
  std::string activate, deactivate, switch_material, drained_group;
  std::vector<std::pair<std::string, std::string>> fixes;  ///< (group, "x" | "z" | "both")
  std::vector<std::pair<std::string, Axis>> frees;
  std::vector<VelocityBc> velocities;
  std::vector<std::pair<std::string, double>> permeabilities;
  struct CompliantBase {
    std::string group, motion;
    double density, vs, vp;
  };
  std::optional<CompliantBase> compliant_base;
  std::optional<std::string> pressure_kind;
  std::string pressure_group = "surface";
  double pressure_value = 0.0;
  bool hydrostatic = false, reset_displacements = false, reference = false;
  std::optional<bool> flow;
  int mode_number = 0;
  double mode_amplitude = 0.0;
  StaticOptions statics;
  DynamicOptions dynamics;
  double duration = 0.0;
  double record_interval = 0.0;
};

struct FluidConfig {
  bool on = false;
  FluidProperties properties;
  double water_level = 0.0;
  long long from_stage = 0;  ///< dry construction stages come first in a submerged slope
  bool porosity_update = true;
};

struct OutputConfig {
  double vtk_interval = 0.0;
  std::vector<double> spectrum_periods;  ///< [s]
  /// The dynamic stage whose rows give the unprefixed statistics and spectra.csv: by default
  /// the first one that applies an input motion (the shaking), else the last dynamic stage.
  std::size_t statistics_stage = 0;
  /// timing.csv: wall time and material cost at every history row (not reproducible, so off
  /// by default).
  bool timing = false;
};

/// [summary]: what summary.csv / summary.json report per model, from the statistics stage.
struct SummaryConfig {
  double frequency_hz = 1.0;              ///< S_a (5 %) at this frequency
  std::vector<std::string> displacement;  ///< node recorders: lateral displacement rel. to the base
  std::vector<std::string> pore_pressure;  ///< node recorders: peak r_u and excess pore pressure
  std::vector<std::string> acceleration;   ///< node recorders: S_a at frequency_hz
};

struct CheckpointConfig {
  double interval = 0.0;       ///< dynamic time between checkpoint.ckpt writes (0: Ctrl-C only)
  bool before_stages = false;  ///< before_stage_<k>.ckpt before each stage k ≥ 1
};

struct RestartConfig {
  std::filesystem::path path;
  ErrorContext context;
};

/// A whole case: the grid (with the recorders' node groups and the [[node_group]] boxes), what
/// the model is built from, and the stages.
struct CaseConfig {
  Grid grid;
  std::vector<Recorder> recorders;
  std::optional<bool> pressure_averaging;
  ZoneStateMode zone_state = ZoneStateMode::variables;
  double gravity = 9.81;
  /// [integration]: one set of options for every zone's material update.
  material::IntegrationOptions integration;
  std::vector<MaterialEntry> materials;  ///< file order
  std::map<std::string, MaterialEntry> materials_by_name;
  FluidConfig fluid;
  std::map<std::string, MotionEntry> motions;
  OutputConfig output;
  SummaryConfig summary;
  std::vector<StageConfig> stages;
  CheckpointConfig checkpoint;
  std::optional<RestartConfig> restart;
  /// [restart] study: a study folder whose variants continue from their checkpoint.ckpt.
  std::optional<std::filesystem::path> restart_study;
};

/// Reads every table of the case (calling root.finish()), so a bad key fails before a long run.
CaseConfig read_case(io::TableReader& root);

}  // namespace liquefy::continuum
