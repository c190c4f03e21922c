#include "continuum/stage_runner.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>

#include "continuum/checkpoint.hpp"
#include "continuum/recorders.hpp"
#include "core/cancel.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "io/binary.hpp"
#include "io/csv.hpp"
#include "io/vtk.hpp"

namespace liquefy::continuum {

Model build_model(const CaseConfig& config) {
  Model model(config.grid);
  model.set_zone_state(config.zone_state);
  if (config.pressure_averaging) model.set_pressure_averaging(*config.pressure_averaging);
  model.set_gravity(config.gravity);
  model.set_integration(config.integration);
  for (const MaterialEntry& m : config.materials) {
    if (!m.assign) continue;
    model.set_material(m.group, m.model, m.void_ratio, m.initial_stress);
    model.set_density(m.group, m.density);
    if (m.permeability) model.set_permeability(m.group, *m.permeability);
  }
  model.set_porosity_update(config.fluid.porosity_update);
  return model;
}

namespace {

/// One run of a case's stages: the model, the open output files and what has been recorded.
class StageRun {
 public:
  StageRun(const CaseConfig& config, const std::filesystem::path& out_dir, bool quiet,
           const RunHooks& hooks)
      : config_(config),
        out_dir_(out_dir),
        quiet_(quiet),
        hooks_(hooks),
        model_(build_model(config)),
        columns_(history_columns(config.recorders)),
        fingerprint_(case_fingerprint(model_.grid(), config.stages, columns_)),
        restart_(read_restart()),
        history_(out_dir / "history.csv", columns_),
        timing_(config.output.timing ? std::make_unique<io::CsvWriter>(
                                           out_dir / "timing.csv",
                                           std::vector<std::string>{
                                               "time_s", "stage", "steps", "wall_s", "thread_cpu_s",
                                               "material_updates", "material_substeps"})
                                     : nullptr),
        pvd_(out_dir / "grid.pvd") {}

  StageRunResult run();

 private:
  std::optional<SlopeCheckpoint> read_restart() const;
  double hydrostatic(Point2 p) const {
    const FluidConfig& fluid = config_.fluid;
    return std::max(0.0,
                    fluid.properties.water_density() * config_.gravity * (fluid.water_level - p.z));
  }
  void say(const std::string& line) const {
    std::printf("%s%s\n", hooks_.log_prefix.c_str(), line.c_str());
    std::fflush(stdout);
  }
  /// Dynamic time of the stages before `si` (for the progress fraction).
  double dynamic_time_before(std::size_t si) const {
    double t = 0.0;
    for (std::size_t k = 0; k < si; ++k)
      if (config_.stages[k].dynamic) t += config_.stages[k].duration;
    return t;
  }
  /// The largest displacement relative to the base at the end of stage `si`, and the base's.
  void publish_displacements(std::size_t si);
  void record(int stage_index);
  void snapshot();
  /// Where a checkpoint written now would continue; `inside` positions carry the loop counters.
  std::string checkpoint_bytes(std::size_t stage, bool inside, long steps_done, double stage_start,
                               double next_record, double next_vtk, double next_checkpoint) const;
  void write_checkpoint(const std::string& name, const std::string& bytes) const;
  /// The model's running counts at the end of a stage (material retries, drift corrections).
  void publish_counters(std::size_t si);
  /// A stage's configuration: boundary conditions, loads, properties, fluid, model switches.
  /// `replay` rebuilds it for a restart: model switches only assign the model (the states
  /// come from the checkpoint, and everything this writes into the state is overwritten).
  void setup_stage(std::size_t si, double stage_start, bool replay);
  /// Replays the begun stages of the checkpoint, loads its state and rewrites what it had
  /// recorded; returns the stage to continue.
  std::size_t restore();
  void run_stages();
  /// False when interrupted.
  bool run_static_stage(std::size_t si, const std::string& before_stage);
  bool run_dynamic_stage(std::size_t si, bool resume);
  /// Rows of each stage (history.csv's stage column).
  std::vector<RowRange> stage_rows() const;
  /// Per dynamic stage `stage.<k>.<column>.max|…`, the statistics stage's unprefixed, its
  /// spectra.csv and statistics.json.
  void write_statistics();

  const CaseConfig& config_;
  std::filesystem::path out_dir_;
  bool quiet_;
  const RunHooks& hooks_;
  Model model_;
  std::vector<std::string> columns_;
  std::uint64_t fingerprint_;
  std::optional<SlopeCheckpoint> restart_;
  io::CsvWriter history_;
  std::unique_ptr<io::CsvWriter> timing_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  io::PvdCollection pvd_;
  Series series_;
  std::vector<double> row_;
  std::vector<std::pair<double, std::string>> snapshot_files_;
  std::size_t dynamic_rows_begin_ = 0;
  std::vector<double> stage_starts_;  // model time at each stage's setup
  StageRunResult result_;
};

std::optional<SlopeCheckpoint> StageRun::read_restart() const {
  if (!config_.restart) return std::nullopt;
  const RestartConfig& rc = *config_.restart;
  SlopeCheckpoint restart = decode(rc.path, rc.context);
  const auto& stages = config_.stages;
  const bool fits =
      restart.fingerprint == fingerprint_ && restart.stage <= stages.size() &&
      restart.stage_starts.size() == restart.stage + restart.inside &&
      restart.series_values.size() == restart.series_time.size() * columns_.size() &&
      restart.dynamic_rows_begin <= restart.series_time.size() &&
      (!restart.inside || (restart.stage < stages.size() && stages[restart.stage].dynamic));
  if (!fits) {
    ErrorContext context = rc.context;
    context.file = rc.path.string();
    context.allowed = "a checkpoint of this case (same mesh, stages and recorders)";
    throw input_error("the checkpoint belongs to another case", context);
  }
  return restart;
}

void StageRun::record(int stage_index) {
  row_.clear();
  row_.push_back(model_.time());
  row_.push_back(stage_index);
  for (const Recorder& r : config_.recorders) sample(model_, r, row_);
  history_.row(row_);
  if (timing_) {
    timespec cpu{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu);
    timing_->row({model_.time(), static_cast<double>(stage_index),
                  static_cast<double>(model_.steps()),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(),
                  static_cast<double>(cpu.tv_sec) + 1e-9 * static_cast<double>(cpu.tv_nsec),
                  static_cast<double>(model_.material_updates()),
                  static_cast<double>(model_.material_substeps())});
  }
  series_.time.push_back(model_.time());
  series_.rows.push_back(row_);
}

void StageRun::snapshot() {
  const std::string name = fmt::format("grid_{:04d}.vtu", snapshot_files_.size());
  write_vtk(model_, out_dir_ / name);
  pvd_.add(model_.time(), out_dir_ / name);
  snapshot_files_.emplace_back(model_.time(), name);
}

std::string StageRun::checkpoint_bytes(std::size_t stage, bool inside, long steps_done,
                                       double stage_start, double next_record, double next_vtk,
                                       double next_checkpoint) const {
  SlopeCheckpoint c;
  c.fingerprint = fingerprint_;
  c.stage = stage;
  c.inside = inside ? 1 : 0;
  c.steps_done = steps_done;
  c.stage_start = stage_start;
  c.next_record = next_record;
  c.next_vtk = next_vtk;
  c.next_checkpoint = next_checkpoint;
  c.stage_starts = stage_starts_;
  c.snapshots = snapshot_files_;
  c.dynamic_rows_begin = dynamic_rows_begin_;
  c.series_time = series_.time;
  for (const auto& r : series_.rows)
    c.series_values.insert(c.series_values.end(), r.begin(), r.end());
  c.quantities = result_.quantities;
  std::ostringstream state(std::ios::binary);
  model_.save_state(state);
  c.model = std::move(state).str();
  return encode(c);
}

void StageRun::write_checkpoint(const std::string& name, const std::string& bytes) const {
  io::write_file_atomically(out_dir_ / name, bytes);
  if (!quiet_)
    say(fmt::format("checkpoint {} written at t = {:.6g} s", (out_dir_ / name).string(),
                    model_.time()));
}

void StageRun::publish_counters(std::size_t si) {
  const std::string prefix = fmt::format("stage.{}.", si);
  const auto retries = static_cast<double>(model_.material_retries());
  const double earlier = result_.quantities.contains("material_retries")
                             ? result_.quantities.at("material_retries")
                             : 0.0;
  result_.quantities[prefix + "material_retries"] = retries - earlier;
  result_.quantities["material_retries"] = retries;
  result_.quantities[prefix + "drift_corrections"] =
      static_cast<double>(model_.drift_corrections());
  result_.quantities[prefix + "drift_fallbacks"] = static_cast<double>(model_.drift_fallbacks());
  if (!quiet_ && retries > earlier) {
    say(
        fmt::format("stage {}: {:.0f} retries of failed material updates (docs/continuum.md, "
                    "\"Material update retries\")",
                    si, retries - earlier));
  }
}

void StageRun::publish_displacements(std::size_t si) {
  const std::string prefix = fmt::format("stage.{}.", si);
  std::array<double, 2> base{0.0, 0.0};
  if (model_.grid().node_groups.contains("base")) {
    const std::vector<int>& nodes = model_.grid().node_group("base");
    for (int n : nodes) {
      base[0] += model_.displacement(n)[0] / static_cast<double>(nodes.size());
      base[1] += model_.displacement(n)[1] / static_cast<double>(nodes.size());
    }
  }
  double largest = -1.0;
  int where = 0;
  for (int n = 0; n < model_.node_count(); ++n) {
    const auto u = model_.displacement(n);
    const double size = std::hypot(u[0] - base[0], u[1] - base[1]);
    if (size > largest) {
      largest = size;
      where = n;
    }
  }
  const Point2 p = model_.grid().nodes[where];
  const auto u = model_.displacement(where);
  auto& q = result_.quantities;
  q[prefix + "base_ux_m"] = base[0];
  q[prefix + "base_uz_m"] = base[1];
  q[prefix + "max_displacement_m"] = largest;
  q[prefix + "max_displacement_ux_m"] = u[0] - base[0];
  q[prefix + "max_displacement_uz_m"] = u[1] - base[1];
  q[prefix + "max_displacement_at_x_m"] = p.x;
  q[prefix + "max_displacement_at_z_m"] = p.z;
}

void StageRun::setup_stage(std::size_t si, double stage_start, bool replay) {
  const StageConfig& sc = config_.stages[si];
  const FluidConfig& fluid = config_.fluid;
  const auto hydrostatic = [this](Point2 p) { return this->hydrostatic(p); };
  model_.set_stage_name(sc.name);
  if (!sc.deactivate.empty()) model_.set_active(sc.deactivate, false);
  if (!sc.activate.empty()) model_.set_active(sc.activate, true);
  if (fluid.on && fluid.from_stage == static_cast<long long>(si)) {
    model_.enable_fluid(fluid.properties);
    model_.initialize_hydrostatic(fluid.water_level);
  }
  if (!sc.switch_material.empty()) {
    const MaterialEntry& m = config_.materials_by_name.at(sc.switch_material);
    if (replay) {
      model_.assign_model(m.group, m.model);
    } else {
      model_.switch_material(m.group, m.model, m.void_ratio);
    }
    model_.set_density(m.group, m.density);
    if (m.permeability) model_.set_permeability(m.group, *m.permeability);
  }
  for (const auto& [group, axis] : sc.fixes) {
    if (axis != "z") model_.fix(group, Axis::x);
    if (axis != "x") model_.fix(group, Axis::z);
  }
  for (const auto& [group, axis] : sc.frees) {
    model_.free(group, axis);
    model_.clear_prescribed_velocity(group, axis);
  }
  for (const VelocityBc& v : sc.velocities) {
    const MotionEntry& m = config_.motions.at(v.motion);
    const double start = v.start.value_or(stage_start);
    auto shifted = std::make_shared<TimeSeries>(*m.velocity);
    for (double& time : shifted->time) time += start;
    model_.prescribe_velocity(v.group, v.axis, shifted, v.scale);
    // The applied input, on the model's clock.
    io::CsvWriter applied(out_dir_ / fmt::format("motion_{}.csv", v.motion),
                          {"time_s", "acc_g", "vel_m_s"});
    for (std::size_t i = 0; i < m.acceleration.time.size(); ++i) {
      applied.row({start + m.acceleration.time[i], m.acceleration.value[i] / kGravityUnits,
                   m.velocity->at(m.acceleration.time[i])});
    }
    applied.finalize();
  }
  for (const auto& [group, k] : sc.permeabilities) model_.set_permeability(group, k);
  if (sc.compliant_base) {
    const auto& b = *sc.compliant_base;
    // The record is the outcrop motion; the upgoing wave is half of it.
    auto upgoing = std::make_shared<TimeSeries>(*config_.motions.at(b.motion).velocity);
    for (double& time : upgoing->time) time += stage_start;
    for (double& v : upgoing->value) v *= 0.5;
    model_.set_compliant_base(b.group, b.density, b.vs, b.vp, upgoing);
  }
  if (sc.pressure_kind) {
    model_.clear_normal_pressure();
    const double value = sc.pressure_value;
    if (*sc.pressure_kind == "water") model_.set_normal_pressure(sc.pressure_group, hydrostatic);
    if (*sc.pressure_kind == "uniform")
      model_.set_normal_pressure(sc.pressure_group, [value](Point2) { return value; });
  }
  if (!sc.drained_group.empty()) model_.fix_pore_pressure(sc.drained_group, hydrostatic);
  if (sc.hydrostatic) model_.initialize_hydrostatic(fluid.water_level);
  if (sc.flow) model_.set_flow(*sc.flow);
  if (sc.reset_displacements) model_.reset_displacements();
}

std::size_t StageRun::restore() {
  const SlopeCheckpoint& restart = *restart_;
  const RestartConfig& rc = *config_.restart;
  const std::size_t begun = restart.stage + restart.inside;
  for (std::size_t si = 0; si < begun; ++si) setup_stage(si, restart.stage_starts[si], true);
  stage_starts_ = restart.stage_starts;
  try {
    std::istringstream state(restart.model, std::ios::binary);
    model_.load_state(state);
  } catch (const Error& e) {
    ErrorContext context = rc.context;
    context.file = rc.path.string();
    throw input_error(fmt::format("the checkpoint does not fit this case: {}", e.what()), context);
  }
  // Everything recorded before the checkpoint, so the outputs equal an uninterrupted run's.
  const std::size_t width = columns_.size();
  for (std::size_t i = 0; i < restart.series_time.size(); ++i) {
    const auto begin = restart.series_values.begin() + static_cast<std::ptrdiff_t>(i * width);
    series_.time.push_back(restart.series_time[i]);
    series_.rows.emplace_back(begin, begin + static_cast<std::ptrdiff_t>(width));
    history_.row(series_.rows.back());
  }
  dynamic_rows_begin_ = restart.dynamic_rows_begin;
  result_.quantities = restart.quantities;
  // Earlier snapshots are taken from the checkpoint's run folder when it is another one.
  const std::filesystem::path from = rc.path.parent_path();
  for (const auto& [time, name] : restart.snapshots) {
    std::error_code same;
    if (!std::filesystem::equivalent(from / name, out_dir_ / name, same)) {
      if (std::filesystem::exists(from / name)) {
        std::filesystem::copy_file(from / name, out_dir_ / name,
                                   std::filesystem::copy_options::overwrite_existing);
      } else if (!quiet_) {
        say(fmt::format(
            "warning: snapshot {} from before the checkpoint is not next to it; grid.pvd still "
            "lists it",
            name));
      }
    }
    pvd_.add(time, out_dir_ / name);
    snapshot_files_.emplace_back(time, name);
  }
  if (!quiet_) {
    say(fmt::format("restart from {}: stage {} {} at t = {:.6g} s", rc.path.string(),
                    static_cast<unsigned long long>(restart.stage),
                    restart.inside ? "in progress" : "from its start", model_.time()));
  }
  return restart.stage;
}

bool StageRun::run_static_stage(std::size_t si, const std::string& before_stage) {
  const StageConfig& sc = config_.stages[si];
  const std::string prefix = fmt::format("stage.{}.", si);
  const StaticResult r = model_.solve_static(sc.statics);
  if (r.interrupted) {
    // A static stage does not resume half-way (its density-scaled masses and damped
    // velocities restart with it): the checkpoint continues with this stage's setup.
    write_checkpoint("checkpoint.ckpt", before_stage);
  }
  if (!quiet_) {
    say(fmt::format("stage {} '{}' (static): {} after {} steps, unbalanced-force ratio {:.3g}", si,
                    sc.name, r.converged ? "converged" : "NOT converged", r.steps, r.ratio));
  }
  result_.quantities[prefix + "steps"] = static_cast<double>(r.steps);
  result_.quantities[prefix + "ratio"] = r.ratio;
  publish_counters(si);
  if (r.converged) result_.quantities[prefix + "converged"] = 1.0;
  if (sc.reference) model_.set_reference_state();
  record(static_cast<int>(si));
  snapshot();
  return !r.interrupted;
}

bool StageRun::run_dynamic_stage(std::size_t si, bool resume) {
  const StageConfig& sc = config_.stages[si];
  const std::string prefix = fmt::format("stage.{}.", si);
  const double vtk_interval = config_.output.vtk_interval;
  const double checkpoint_interval = config_.checkpoint.interval;
  double start = model_.time();
  long first_step = 0;
  double next_record = start + sc.record_interval;
  double next_vtk = vtk_interval > 0 ? start + vtk_interval : 1e300;
  double next_checkpoint = checkpoint_interval > 0 ? start + checkpoint_interval : 1e300;
  if (resume) {
    start = restart_->stage_start;
    first_step = restart_->steps_done;
    next_record = restart_->next_record;
    next_vtk = restart_->next_vtk;
    next_checkpoint = restart_->next_checkpoint;
  } else {
    if (sc.reference) model_.set_reference_state();
    const TimestepInfo info = model_.timestep_info(sc.dynamics);
    model_.prepare_dynamic(sc.dynamics);
    if (sc.mode_number > 0) {
      // Initial velocity in a mode shape of a fixed-base column: sin((2k−1)πz/2H).
      double top = -1e300, base = 1e300;
      for (const Point2& p : model_.grid().nodes) {
        top = std::max(top, p.z);
        base = std::min(base, p.z);
      }
      for (int n = 0; n < model_.node_count(); ++n) {
        const double zeta = (model_.grid().nodes[n].z - base) / (top - base);
        model_.set_velocity(n, {sc.mode_amplitude * std::sin((2 * sc.mode_number - 1) *
                                                             std::numbers::pi * zeta / 2),
                                0.0});
      }
    }
    if (!quiet_) {
      say(fmt::format(
          "stage {} '{}' (dynamic): dt = {:.4g} s = safety {:.2f} x min(mechanical {:.4g} s "
          "[K_w/n included when "
          "coupled], skeleton {:.4g} s x Rayleigh factor {:.3f}, fluid diffusion {:.4g} s); {:.0f} "
          "steps",
          si, sc.name, model_.timestep(), sc.dynamics.safety_factor, info.mechanical, info.skeleton,
          info.rayleigh_factor, info.fluid, std::ceil(sc.duration / model_.timestep())));
    }
    result_.quantities[prefix + "timestep_s"] = model_.timestep();
    dynamic_rows_begin_ = series_.rows.size();
    record(static_cast<int>(si));
  }
  const long count = static_cast<long>(std::ceil(sc.duration / model_.timestep() - 1e-9));
  Progress progress(fmt::format("{}stage {} {}", hooks_.log_prefix, si, sc.name), sc.duration, "s",
                    {.quiet = quiet_ || !hooks_.progress_bar});
  const auto stage_clock = std::chrono::steady_clock::now();
  const std::uint64_t updates_before = model_.material_updates();
  const std::uint64_t substeps_before = model_.material_substeps();
  const double total = dynamic_time_before(config_.stages.size());
  const double before = dynamic_time_before(si);
  bool interrupted = false;
  for (long i = first_step; i < count; ++i) {
    if (cancel::requested()) {
      write_checkpoint("checkpoint.ckpt", checkpoint_bytes(si, true, i, start, next_record,
                                                           next_vtk, next_checkpoint));
      interrupted = true;
      break;
    }
    model_.dynamic_step();
    if (model_.time() >= next_record - 1e-12 || i + 1 == count) {
      record(static_cast<int>(si));
      next_record += sc.record_interval;
    }
    if (model_.time() >= next_vtk) {
      snapshot();
      next_vtk += vtk_interval;
    }
    if (model_.time() >= next_checkpoint && i + 1 < count) {
      next_checkpoint += checkpoint_interval;
      write_checkpoint("checkpoint.ckpt", checkpoint_bytes(si, true, i + 1, start, next_record,
                                                           next_vtk, next_checkpoint));
    }
    progress.update(model_.time() - start);
    if (hooks_.on_progress) hooks_.on_progress((before + model_.time() - start) / total);
  }
  progress.finish(interrupted ? "interrupted" : "done");
  if (!quiet_) {
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_clock).count();
    const double updates = static_cast<double>(model_.material_updates() - updates_before);
    const double substeps = static_cast<double>(model_.material_substeps() - substeps_before);
    say(
        fmt::format("stage {} '{}': {} steps in {:.1f} s wall ({:.0f} us a step), {:.3g} material "
                    "updates, {:.2f} sub-increments each",
                    si, sc.name, count - first_step, wall,
                    1e6 * wall / static_cast<double>(std::max(1L, count - first_step)), updates,
                    updates > 0 ? substeps / updates : 0.0));
  }
  snapshot();
  result_.quantities[prefix + "steps"] = static_cast<double>(count);
  publish_counters(si);
  publish_displacements(si);
  return !interrupted;
}

void StageRun::run_stages() {
  std::size_t first_stage = 0;
  if (restart_) first_stage = restore();
  const bool checkpoint_stages = config_.checkpoint.before_stages;
  for (std::size_t si = first_stage; si < config_.stages.size(); ++si) {
    const StageConfig& sc = config_.stages[si];
    const std::string prefix = fmt::format("stage.{}.", si);
    const bool resume = restart_ && restart_->inside && si == first_stage;
    std::string before_stage;  // the checkpoint a Ctrl-C in a static stage writes
    if (!resume) {
      if (!sc.dynamic || (checkpoint_stages && si > 0)) {
        before_stage = checkpoint_bytes(si, false, 0, model_.time(), 0, 0, 0);
      }
      if (checkpoint_stages && si > 0 && !(restart_ && si == first_stage)) {
        write_checkpoint(fmt::format("before_stage_{}.ckpt", si), before_stage);
      }
      stage_starts_.push_back(model_.time());
      setup_stage(si, model_.time(), false);
    }
    const bool completed =
        sc.dynamic ? run_dynamic_stage(si, resume) : run_static_stage(si, before_stage);
    if (!completed) {
      result_.interrupted = true;
      break;
    }
    // End-of-stage values of every recorder column (a state variable the zone's model does
    // not have is NaN: not reached, so not published).
    for (std::size_t c = 2; c < columns_.size(); ++c) {
      if (std::isfinite(series_.rows.back()[c]))
        result_.quantities[prefix + columns_[c]] = series_.rows.back()[c];
    }
  }
}

std::vector<RowRange> StageRun::stage_rows() const {
  std::vector<RowRange> rows(config_.stages.size());
  for (std::size_t i = 0; i < series_.rows.size(); ++i) {
    const auto k = static_cast<std::size_t>(series_.rows[i][1]);
    if (k >= rows.size()) continue;
    if (rows[k].begin == rows[k].end) rows[k].begin = i;
    rows[k].end = i + 1;
  }
  return rows;
}

void StageRun::write_statistics() {
  const std::vector<RowRange> rows = stage_rows();
  for (std::size_t k = 0; k < config_.stages.size(); ++k) {
    if (config_.stages[k].dynamic)
      add_statistics(series_, columns_, rows[k], fmt::format("stage.{}.", k), result_.quantities);
  }
  const std::size_t k = config_.output.statistics_stage;
  if (k >= rows.size() || rows[k].begin == rows[k].end) return;
  const StageConfig& sc = config_.stages[k];
  add_statistics(series_, columns_, rows[k], "", result_.quantities);
  result_.quantities["statistics_stage"] = static_cast<double>(k);
  // The input motions applied in the stage, in g, beside the recorded accelerations.
  std::vector<std::pair<std::string, TimeSeries>> inputs;
  std::vector<std::string> names;
  for (const VelocityBc& v : sc.velocities) names.push_back(v.motion);
  if (sc.compliant_base) names.push_back(sc.compliant_base->motion);
  for (const std::string& name : names) {
    if (std::any_of(inputs.begin(), inputs.end(),
                    [&](const auto& input) { return input.first == "input." + name; }))
      continue;
    TimeSeries a = config_.motions.at(name).acceleration;
    for (double& value : a.value) value /= kGravityUnits;
    inputs.emplace_back("input." + name, std::move(a));
  }
  write_spectra(series_, columns_, rows[k], inputs, config_.output.spectrum_periods,
                out_dir_ / "spectra.csv");
  // S_a at the summary's frequency, exactly there (not interpolated in the spectrum grid).
  const double frequency = config_.summary.frequency_hz;
  const std::string at = fmt::format(".sa_{:g}hz_g", frequency);
  for (const auto& [name, acceleration] : inputs) {
    if (acceleration.time.size() >= 3)
      result_.quantities[name + at] = response_spectrum(acceleration, {1.0 / frequency}, 0.05)[0];
  }
  for (std::size_t c = 2; c < columns_.size(); ++c) {
    if (!columns_[c].ends_with(".ax_g")) continue;
    const TimeSeries a = recorded_series(series_, c, rows[k]);
    if (a.time.size() < 3) continue;
    result_.quantities[columns_[c].substr(0, columns_[c].size() - 5) + at] =
        response_spectrum(a, {1.0 / frequency}, 0.05)[0];
  }
  const double from = series_.time[rows[k].begin], to = series_.time[rows[k].end - 1];
  nlohmann::json statistics = {{"stage", k},
                               {"name", sc.name},
                               {"start_s", from},
                               {"end_s", to},
                               {"rows", rows[k].end - rows[k].begin}};
  io::write_file_atomically(out_dir_ / "statistics.json", statistics.dump(2) + "\n");
  if (!quiet_) {
    say(fmt::format("statistics and spectra.csv over stage {} '{}' (t = {:.6g} to {:.6g} s)", k,
                    sc.name, from, to));
  }
}

StageRunResult StageRun::run() {
  try {
    run_stages();
  } catch (...) {
    history_.finalize();
    if (timing_) timing_->finalize();
    // What was recorded up to the failure keeps its statistics, spectra and statistics.json
    // (so a failed run can be plotted); a second error here must not hide the first.
    try {
      write_statistics();
    } catch (...) {
    }
    throw;
  }
  history_.finalize();
  if (timing_) timing_->finalize();
  write_statistics();
  return std::move(result_);
}

}  // namespace

StageRunResult run_stages(const CaseConfig& config, const std::filesystem::path& out_dir,
                          bool quiet, const RunHooks& hooks) {
  StageRun run(config, out_dir, quiet, hooks);
  return run.run();
}

}  // namespace liquefy::continuum
