#include "dem/run.hpp"

#include <omp.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "core/cancel.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "dem/measures.hpp"
#include "dem/vtk_output.hpp"
#include "io/csv.hpp"

namespace liquefy::dem {

double shortest_contact_duration(const ContactParams& contact, const Particles& particles) {
  if (particles.size() == 0) return 0.0;
  // The lightest pair has the shortest duration: the two largest inverse masses.
  double a = 0.0, b = 0.0;
  for (const double inv : particles.inv_mass) {
    if (inv > a) {
      b = a;
      a = inv;
    } else if (inv > b) {
      b = inv;
    }
  }
  if (b == 0.0) b = a;
  const double m_ij = 1.0 / (a + b);
  return contact_duration(contact.k_n, damping_factor(contact) * std::sqrt(contact.k_n / m_ij),
                          m_ij);
}

std::optional<std::string> check_time_step(double dt, double t_c, const std::string& key) {
  if (dt > t_c / 5.0)
    throw input_error(
        "time step above the stability bound of the contact law",
        {.key = key,
         .value = fmt::format("{:.4g} s", dt),
         .allowed = fmt::format("<= t_c/5 = {:.4g} s (t_c = {:.4g} s; recommended <= t_c/20)",
                                t_c / 5.0, t_c)});
  if (dt > t_c / 20.0)
    return fmt::format(
        "warning: time step {:.4g} s exceeds t_c/20 = {:.4g} s (t_c = {:.4g} s); contacts are "
        "resolved with fewer than 20 steps",
        dt, t_c / 20.0, t_c);
  return std::nullopt;
}

namespace {
int default_threads(int requested) {
  if (requested > 0) return requested;
  // On a machine whose other work already occupies every core, a second thread only waits
  // at the barriers of each step for a core (measured under load: 1 thread 2.2-3.1 ms per
  // step, 2 threads 2.5-3.0 ms passive and 21-70 ms spinning): run on one. Results do not
  // depend on the thread count, so this changes only the speed.
  double load = 0.0;
  const int cores = omp_get_num_procs();
  if (getloadavg(&load, 1) == 1 && load > cores - 0.5) return 1;
  return 0;
}
}  // namespace

Prepared prepare(const RunConfig& config) {
  Prepared out;
  out.sim = std::make_unique<Simulation>(
      config.contact,
      EngineOptions{.dt = 1e-8, .skin = 1e-4, .threads = default_threads(config.threads)});
  Simulation& sim = *out.sim;
  out.rng = Rng(config.sample.seed);
  out.protocol = Protocol(config.protocol);
  if (config.sample.source == SampleSource::checkpoint) {
    load_checkpoint(config.sample.file, sim, out.extras);
    out.rng.set_state(out.extras.rng);
    out.protocol.state() = out.extras.protocol;
    out.restarted = true;
    return out;
  }
  const std::string source = config.sample.source == SampleSource::lattice
                                 ? "sample.lattice"
                                 : config.sample.file.string();
  if (config.sample.source == SampleSource::lattice) {
    generate_lattice(sim, config.sample.lattice, out.rng);
  } else if (config.sample.source == SampleSource::sample) {
    load_sample(sim, read_sample_file(config.sample.file), config.sample.lattice.density, source);
  } else {
    const std::vector<ParticleRecord> records = read_particle_file(config.sample.file);
    V3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const ParticleRecord& r : records) {
      sim.particles.add({r.x, r.y, r.z}, r.radius, config.sample.lattice.density,
                        {r.vx, r.vy, r.vz});
      lo = {std::min(lo.x, r.x - r.radius), std::min(lo.y, r.y - r.radius),
            std::min(lo.z, r.z - r.radius)};
      hi = {std::max(hi.x, r.x + r.radius), std::max(hi.y, r.y + r.radius),
            std::max(hi.z, r.z + r.radius)};
    }
    sim.set_box(config.sample.box_lo.value_or(lo), config.sample.box_hi.value_or(hi));
  }
  const double t_c = shortest_contact_duration(config.contact, sim.particles);
  const double dt = config.dt > 0.0 ? config.dt : config.dt_fraction * t_c;
  if (auto warning = check_time_step(dt, t_c, config.dt > 0.0 ? "engine.dt" : "engine.dt_fraction"))
    out.warnings.push_back(*warning);
  sim.set_dt(dt);
  const double r_min = *std::min_element(sim.particles.radius.begin(), sim.particles.radius.end());
  sim.set_skin(config.skin > 0.0 ? config.skin : 0.5 * r_min);
  // A prepared sample carries its overlaps: the check is for generated and plain particle files.
  validate_initial_state(
      sim, config.sample.source == SampleSource::sample ? 1.0 : config.sample.allowed_overlap,
      source);
  out.extras.next_record_time = 0.0;
  return out;
}

const std::vector<io::ColumnDoc>& series_column_docs() {
  static const std::vector<io::ColumnDoc> columns = [] {
    std::vector<io::ColumnDoc> c = {
        {"time_s", "simulated time since the start of the run"},
        {"phase", "0 compression, 1 equilibration, 2 cyclic shearing, 3 done"},
        {"cycles",
         "continuous cycle count: half-cycles done plus the current one's fraction of "
         "its deviator path, halved (never decreases)"},
        {"half_cycles", "completed half-cycles (reversals at +-q_amp)"},
        {"sig_xx_kpa", "contact stress (1/V) sum f (x) l over particle and wall contacts, xx"},
        {"sig_yy_kpa", "contact stress, yy"},
        {"sig_zz_kpa", "contact stress, zz (z is the axial direction)"},
        {"tau_xy_kpa", "contact stress, xy"},
        {"tau_yz_kpa", "contact stress, yz"},
        {"tau_xz_kpa", "contact stress, xz"},
        {"p_kpa", "mean contact stress (sig_xx + sig_yy + sig_zz)/3"},
        {"q_kpa", "contact deviator sig_zz - sig_xx (the source's q)"},
        {"wall_sig_xx_kpa", "wall stress on the x axis: mean of its two walls"},
        {"wall_sig_yy_kpa", "wall stress on the y axis: mean of its two walls"},
        {"wall_sig_zz_kpa", "wall stress on the z axis: mean of its two walls"},
        {"p_wall_kpa", "mean wall stress"},
        {"q_wall_kpa", "wall deviator sig_wz - (sig_wx + sig_wy)/2"},
        {"eps_xx", "strain -dl_x/L_x from the shearing start (0 before shearing)"},
        {"eps_yy", "strain -dl_y/L_y from the shearing start"},
        {"eps_zz", "strain -dl_z/L_z from the shearing start"},
        {"eps_q", "deviatoric strain (2/3)(eps_zz - (eps_xx + eps_yy)/2)"},
        {"r_u",
         "pore pressure ratio (q/3 + p0 - p)/p0 of the constant-volume test (blank before "
         "shearing)"}};
    const char* roman[4] = {"I", "II", "III", "IV"};
    for (int k = 0; k < 4; ++k)
      c.push_back(
          {fmt::format("z_{}", k + 1),
           fmt::format("coordination number z_{}, particle-particle contacts only", roman[k])});
    for (int k = 0; k < 4; ++k)
      c.push_back(
          {fmt::format("floaters_{}", k + 1),
           fmt::format("floater ratio f_r^{} (N - N_eff)/N, particle-particle contacts only",
                       roman[k])});
    for (int k = 0; k < 4; ++k)
      c.push_back({fmt::format("z_{}_walls", k + 1),
                   fmt::format("z_{} with each wall contact counted for its particle", roman[k])});
    for (int k = 0; k < 4; ++k)
      c.push_back({fmt::format("floaters_{}_walls", k + 1),
                   fmt::format("f_r^{} with wall contacts counted", roman[k])});
    c.push_back({"wall_contacts", "particle-wall contacts"});
    c.push_back({"particles_on_walls", "particles touching at least one wall"});
    for (int k = 0; k <= max_histogram_contacts; ++k)
      c.push_back({fmt::format("n_{}", k),
                   k < max_histogram_contacts
                       ? fmt::format("particles with {} particle contacts", k)
                       : fmt::format("particles with {} or more particle contacts", k)});
    const std::vector<io::ColumnDoc> rest = {
        {"fabric_xx", "fabric tensor (1/N_c) sum n (x) n, xx"},
        {"fabric_yy", "fabric tensor, yy"},
        {"fabric_zz", "fabric tensor, zz"},
        {"a_c", "contact-normal anisotropy (5/2)(F_zz - (F_xx + F_yy)/2)/tr F, z axial"},
        {"a_n", "normal-force anisotropy"},
        {"a_t", "tangential-force anisotropy"},
        {"anisotropy_q_over_3p", "(2/5)(a_c + a_n + a_t), the prediction of q_over_3p"},
        {"q_over_p", "stress ratio q/p"},
        {"q_over_3p", "q/(3p), the quantity the anisotropy relation predicts"},
        {"tangent_g_mpa", "tangent shear modulus dq/(3 d eps_q) between rows (shearing only)"},
        {"contacts", "particle-particle contacts"},
        {"sliding_fraction", "sliding contacts / contacts"},
        {"kinetic_energy_j", "translational plus rotational kinetic energy"},
        {"mean_speed_m_per_s", "mean particle speed"},
        {"mean_angular_speed_rad_per_s", "mean particle angular speed"},
        {"v_z_m_per_s",
         "shearing: the axial loading rate; preparation: the closing speed of the "
         "z walls"},
        {"inertial_number", "(v_z/l_z) d_mean sqrt(rho/p) with the current contact p"},
        {"inertial_number_sigma_w", "the same with sigma_w for p"},
        {"solid_fraction", "solid volume / box volume"},
        {"void_ratio", "void volume / solid volume"},
        {"volume_m3", "box volume"},
        {"l_x_m", "box length along x"},
        {"l_y_m", "box length along y"},
        {"l_z_m", "box length along z"},
        {"volume_error", "V/V0 - 1 during shearing (constant-volume check)"}};
    c.insert(c.end(), rest.begin(), rest.end());
    return c;
  }();
  return columns;
}

const std::vector<io::ColumnDoc>& half_cycle_column_docs() {
  static const std::vector<io::ColumnDoc> columns = {
      {"half_cycle", "index of the half-cycle (0 is the first)"},
      {"start_time_s", "simulated time at its start"},
      {"end_time_s", "simulated time at its reversal"},
      {"delta_eps_q", "change of eps_q over the half-cycle"},
      {"semifluid_time_s", "time spent in the semifluidized state (p < p_th)"},
      {"semifluid_eps_q", "|d eps_q| accumulated in the semifluidized state"},
      {"semifluid_fraction", "semifluid_time_s / half-cycle duration"}};
  return columns;
}

namespace {

std::vector<std::string> series_columns() {
  std::vector<std::string> c;
  for (const io::ColumnDoc& d : series_column_docs()) c.push_back(d.name);
  return c;
}

std::vector<std::string> half_cycle_columns() {
  std::vector<std::string> c;
  for (const io::ColumnDoc& d : half_cycle_column_docs()) c.push_back(d.name);
  return c;
}

double grain_density(const Simulation& sim) {
  const double r0 = sim.particles.radius[0];
  return sim.particles.mass(0) / (4.0 / 3.0 * M_PI * r0 * r0 * r0);
}

class Recorder {
 public:
  Recorder(const std::filesystem::path& dir, CheckpointExtras& extras)
      : series_(dir / "dem.csv", series_columns()),
        halves_(dir / "half_cycles.csv", half_cycle_columns()),
        extras_(extras) {}

  void record(const Simulation& sim, const Protocol& protocol) {
    const Measures m = measure(sim);
    const ProtocolState& st = protocol.state();
    const bool shearing = st.phase == Phase::shear || (st.phase == Phase::done && st.volume0 > 0.0);
    const std::array<double, 3> e = protocol.strains(sim);
    const double eps_q = shearing ? (2.0 / 3.0) * (e[2] - 0.5 * (e[0] + e[1])) : 0.0;
    const double nan = std::nan("");
    double g = nan;
    if (shearing && std::fabs(eps_q - extras_.last_eps_q) > 1e-12)
      g = (m.q - extras_.last_q) / (3.0 * (eps_q - extras_.last_eps_q)) / 1e6;
    extras_.last_q = m.q;
    extras_.last_eps_q = eps_q;
    const double p0 = st.p0;
    std::vector<double> row = {sim.time,
                               static_cast<double>(st.phase),
                               protocol.continuous_cycles(),
                               static_cast<double>(st.half_cycles),
                               m.stress(0, 0) / 1e3,
                               m.stress(1, 1) / 1e3,
                               m.stress(2, 2) / 1e3,
                               m.stress(0, 1) / 1e3,
                               m.stress(1, 2) / 1e3,
                               m.stress(0, 2) / 1e3,
                               m.p / 1e3,
                               m.q / 1e3,
                               m.wall_stress[0] / 1e3,
                               m.wall_stress[1] / 1e3,
                               m.wall_stress[2] / 1e3,
                               m.p_wall / 1e3,
                               m.q_wall / 1e3,
                               shearing ? e[0] : 0.0,
                               shearing ? e[1] : 0.0,
                               shearing ? e[2] : 0.0,
                               eps_q,
                               shearing && p0 > 0 ? (m.q / 3.0 + p0 - m.p) / p0 : nan};
    for (int k = 0; k < 4; ++k) row.push_back(m.z[k]);
    for (int k = 0; k < 4; ++k) row.push_back(m.floaters[k]);
    for (int k = 0; k < 4; ++k) row.push_back(m.z_walls[k]);
    for (int k = 0; k < 4; ++k) row.push_back(m.floaters_walls[k]);
    row.push_back(static_cast<double>(m.wall_contacts));
    row.push_back(static_cast<double>(m.particles_on_walls));
    for (const std::size_t h : m.histogram) row.push_back(static_cast<double>(h));
    const double volume_error = shearing ? sim.box_volume() / st.volume0 - 1.0 : nan;
    // Strain rate of the box height: the shearing v_z, or the servo walls' closing speed.
    const double v_z = st.phase == Phase::shear
                           ? st.v_z
                           : std::fabs(sim.walls[5].velocity - sim.walls[4].velocity);
    const double rate_i =
        m.p > 0 ? v_z / sim.box_length(2) * m.mean_diameter * std::sqrt(grain_density(sim) / m.p)
                : nan;
    const double rate_i_w = v_z / sim.box_length(2) * m.mean_diameter *
                            std::sqrt(grain_density(sim) / protocol.config().sigma_w);
    for (const double v : {m.fabric(0, 0),
                           m.fabric(1, 1),
                           m.fabric(2, 2),
                           m.a_c,
                           m.a_n,
                           m.a_t,
                           m.anisotropy_prediction,
                           m.p > 0 ? m.q / m.p : nan,
                           m.p > 0 ? m.q_over_3p : nan,
                           g,
                           static_cast<double>(m.contacts),
                           m.sliding_fraction,
                           m.kinetic_energy,
                           m.mean_speed,
                           m.mean_angular_speed,
                           v_z,
                           rate_i,
                           rate_i_w,
                           m.solid_fraction,
                           m.void_ratio,
                           m.volume,
                           sim.box_length(0),
                           sim.box_length(1),
                           sim.box_length(2),
                           volume_error})
      row.push_back(v);
    series_.row(row);
    last_ = m;
  }
  void half_cycle(const HalfCycle& h) {
    const double duration = h.end_time - h.start_time;
    halves_.row({static_cast<double>(h.index), h.start_time, h.end_time, h.strain_increment,
                 h.semifluid_time, h.semifluid_strain,
                 duration > 0 ? h.semifluid_time / duration : 0.0});
  }
  /// Rows so far onto disk: with a checkpoint, so a run killed outright (no Ctrl-C) and
  /// resumed from that checkpoint leaves no gap in its series.
  void flush() {
    series_.flush();
    halves_.flush();
  }
  void finalize() {
    series_.finalize();
    halves_.finalize();
  }
  const Measures& last() const { return last_; }

 private:
  io::CsvWriter series_;
  io::CsvWriter halves_;
  CheckpointExtras& extras_;
  Measures last_;
};

}  // namespace

RunSummary run(const RunConfig& config, const std::filesystem::path& out_dir, bool quiet) {
  RunSummary summary;
  Prepared prep = prepare(config);
  Simulation& sim = *prep.sim;
  Protocol& protocol = prep.protocol;
  CheckpointExtras& extras = prep.extras;
  summary.warnings = prep.warnings;
  auto say = [&](const std::string& line) {
    if (!quiet) {
      std::fprintf(stdout, "%s\n", line.c_str());
      std::fflush(stdout);  // logs of long runs are files
    }
  };
  for (const std::string& w : summary.warnings) std::fprintf(stderr, "%s\n", w.c_str());
  std::filesystem::create_directories(out_dir);
  protocol.set_contact_duration(shortest_contact_duration(sim.contact_params(), sim.particles));
  if (!prep.restarted) {
    sim.initialize();
    protocol.begin(sim);
    write_particle_file(out_dir / "initial_particles.txt", sim);
  } else {
    protocol.begin(sim);
  }
  const double t_c = shortest_contact_duration(sim.contact_params(), sim.particles);
  say(fmt::format("dem: {} particles, dt = {:.4g} s (t_c/{:.1f}), skin = {:.4g} m, phase {}",
                  sim.particles.size(), sim.dt(), t_c / sim.dt(), sim.skin(),
                  to_string(protocol.state().phase)));
  const ContactParams& law = sim.contact_params();
  summary.quantities["restitution_effective"] = effective_restitution(law);
  say(fmt::format(
      "dem: normal damping beta = {:.4f} ({}): restitution of a binary collision {:.4f}{}",
      damping_factor(law),
      law.match_clamped_restitution ? "chosen so the clamped law restitutes e_n"
                                    : "Poeschel-Schwager gamma_n(e_n)",
      effective_restitution(law),
      law.repulsive_only ? fmt::format(" with the F_n >= 0 clamp (e_n = {})", law.e_n)
                         : std::string(" (no clamp)")));

  Recorder recorder(out_dir, extras);
  std::optional<VtkSeries> vtk;
  if (config.output.vtk) vtk.emplace(out_dir / "vtk");
  auto snapshot = [&] {
    if (vtk) vtk->write(sim, extras.vtk_index++);
  };
  auto checkpoint = [&](const std::filesystem::path& path) {
    extras.rng = prep.rng.state();
    extras.protocol = protocol.state();
    recorder.flush();
    save_checkpoint(path, sim, extras);
  };
  if (!prep.restarted) {
    recorder.record(sim, protocol);
    extras.next_record_time = sim.time + config.output.record_interval;
    extras.next_vtk_time =
        config.output.vtk_interval > 0 ? sim.time + config.output.vtk_interval : 1e300;
    extras.next_checkpoint_time = config.output.checkpoint_interval > 0
                                      ? sim.time + config.output.checkpoint_interval
                                      : 1e300;
    snapshot();
  }

  // Progress: preparation by the box volume towards a random close packing estimate (60 %),
  // then by the slowest of the static criterion's three measures (40 %): each one's
  // logarithmic way from where the phase (or the resumed run) found it to its threshold, so a
  // measure that stalls holds the percentage and the ETA grows; shearing by the stop rules
  // (Protocol::shear_progress).
  std::optional<Progress> prep_progress, shear_progress;
  if (protocol.state().phase == Phase::compress || protocol.state().phase == Phase::equilibrate)
    prep_progress.emplace("dem preparation", 1.0, "", ProgressOptions{.quiet = quiet});
  double solid_volume = 0.0;
  for (const double r : sim.particles.radius) solid_volume += 4.0 / 3.0 * M_PI * r * r * r;
  const double volume_start = sim.box_volume(), volume_estimate = solid_volume / 0.62;
  struct CriterionStart {
    double speed = -1.0, spin = -1.0, sliding = -1.0;
  } criterion_start;
  double prep_done = 0.0;
  // The fraction of the way, logarithmically, from `start` (set on the first call, at least a
  // decade above the threshold) down to `threshold`; 1 once below it.
  auto way_down = [](double& start, double current, double threshold) {
    if (current < threshold) return 1.0;
    if (start < 0.0) start = std::max(current, 10.0 * threshold);
    return std::clamp(std::log(start / current) / std::log(start / threshold), 0.0, 0.999);
  };
  auto preparation_fraction = [&] {
    if (protocol.state().phase == Phase::compress) {
      const double f =
          std::log(volume_start / sim.box_volume()) / std::log(volume_start / volume_estimate);
      prep_done = std::max(prep_done, 0.6 * std::clamp(f, 0.0, 0.999));
    } else if (protocol.state().phase == Phase::equilibrate) {
      const StaticMeasures c = protocol.static_measures(sim);
      const ProtocolConfig& pc = config.protocol;
      const double f = std::min(
          {way_down(criterion_start.speed, c.mean_speed, pc.static_speed),
           way_down(criterion_start.spin, c.mean_angular_speed, pc.static_angular_speed),
           way_down(criterion_start.sliding, c.sliding_fraction, pc.static_sliding_fraction)});
      prep_done = std::max(prep_done, 0.6 + 0.4 * std::min(f, 0.999));
    }
    return prep_done;
  };
  auto status_line = [&] {
    const Measures m = measure(sim);
    const ProtocolState& st = protocol.state();
    if (st.phase == Phase::shear)
      say(
          fmt::format("dem: t = {:.6g} s, N = {:.2f}, p = {:.4g} kPa, q = {:.4g} kPa, r_u = "
                      "{:.3f}, eps_q = {:.3g}, "
                      "z_4 = {:.3f}, v_z = {:.3g} m/s, I = {:.2g}",
                      sim.time, protocol.continuous_cycles(), m.p / 1e3, m.q / 1e3,
                      st.p0 > 0 ? (m.q / 3.0 + st.p0 - m.p) / st.p0 : 0.0, st.eps_q, m.z[3], st.v_z,
                      protocol.inertial_number(sim, m.p)));
    else {
      // The static criterion's own means (over the particles it averages over), which
      // differ from dem.csv's all-particle means when static_average = "touching".
      const StaticMeasures c = protocol.static_measures(sim);
      say(fmt::format(
          "dem: t = {:.6g} s, {}{}: walls {:.4g}/{:.4g}/{:.4g} kPa, p = {:.4g} kPa, solid fraction "
          "{:.4f}, z = {:.3f}, criterion over {}{} particles: mean speed {:.3g} m/s, spin "
          "{:.3g} rad/s, sliding {:.4f}",
          sim.time, to_string(st.phase), protocol.in_approach(sim) ? " (approach)" : "",
          m.wall_stress[0] / 1e3, m.wall_stress[1] / 1e3, m.wall_stress[2] / 1e3, m.p / 1e3,
          m.solid_fraction, m.z[0], c.counted,
          protocol.config().static_average == StaticAverage::all ? "" : " touching", c.mean_speed,
          c.mean_angular_speed, c.sliding_fraction));
    }
    if (prep_progress && st.phase != Phase::shear && st.phase != Phase::done)
      prep_progress->update(preparation_fraction());
  };
  if (protocol.state().phase == Phase::shear)
    shear_progress.emplace("dem", 1.0, "", ProgressOptions{.quiet = quiet});
  const auto start = std::chrono::steady_clock::now();
  auto last_status = start;
  const double status_seconds = 60.0;
  const std::uint64_t start_steps = sim.steps;
  double stress_check = std::nan("");
  while (!protocol.done()) {
    if ((sim.steps & 255u) == 0 && cancel::requested()) {
      summary.interrupted = true;
      break;
    }
    if ((sim.steps & 4095u) == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_status).count() >= status_seconds) {
        last_status = now;
        status_line();
      }
    }
    const Phase before = protocol.state().phase;
    const StepEvents ev = protocol.advance(sim);
    if (ev.phase_changed) {
      const Measures m = measure(sim);
      recorder.record(sim, protocol);
      const Phase now = protocol.state().phase;
      say(fmt::format(
          "dem: t = {:.6g} s: {} -> {}; p = {:.4g} kPa (walls {:.4g} kPa), e = {:.4f}, z = {:.3f} "
          "({:.3f} with wall contacts), wall time {:.4g} s",
          sim.time, to_string(before), to_string(now), m.p / 1e3, m.p_wall / 1e3, m.void_ratio,
          m.z[0], m.z_walls[0],
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()));
      if (ev.prepared) {
        if (prep_progress) prep_progress->finish("done");
        stress_check = m.p_wall > 0 ? m.p / m.p_wall - 1.0 : std::nan("");
        summary.quantities["prepared.wall_seconds"] =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        summary.quantities["prepared.time_s"] = sim.time;
        summary.quantities["prepared.steps"] = static_cast<double>(sim.steps);
        {
          const StaticMeasures c = protocol.static_measures(sim);
          const ProtocolConfig& pc = config.protocol;
          summary.quantities["prepared.mean_speed_m_per_s"] = c.mean_speed;
          summary.quantities["prepared.mean_angular_speed_rad_per_s"] = c.mean_angular_speed;
          summary.quantities["prepared.sliding_fraction"] = c.sliding_fraction;
          summary.quantities["prepared.at_floor"] = ev.at_floor ? 1.0 : 0.0;
          if (ev.at_floor) {
            const std::string w = fmt::format(
                "warning: the sample is prepared at its floor, not by the static thresholds: "
                "mean speed {:.3g} m/s (threshold {:.3g}), spin {:.3g} rad/s ({:.3g}), sliding "
                "{:.4f} ({:.4f}); its worst measure has not halved in "
                "protocol.static_floor_window_s = {:.4g} s",
                c.mean_speed, pc.static_speed, c.mean_angular_speed, pc.static_angular_speed,
                c.sliding_fraction, pc.static_sliding_fraction, pc.static_floor_window);
            say(w);
            summary.warnings.push_back(w);
          }
        }
        write_particle_file(out_dir / "prepared_particles.txt", sim);
        write_sample_file(out_dir / "prepared_sample.txt.gz", sim,
                          {fmt::format("prepared by liquefy dem: mu_s = {}, sigma_w = {} kPa, {} "
                                       "particles, density {} kg/m^3",
                                       config.protocol.mu_compress, config.protocol.sigma_w / 1e3,
                                       sim.particles.size(), grain_density(sim)),
                           fmt::format("time {:.9g} s after {} steps of {:.6g} s; e = {:.6f}, z_1 "
                                       "= {:.4f}, z_1 with walls = {:.4f}, "
                                       "p = {:.4f} kPa, a_c = {:.4g}",
                                       sim.time, sim.steps, sim.dt(), m.void_ratio, m.z[0],
                                       m.z_walls[0], m.p / 1e3, m.a_c)});
        checkpoint(out_dir / "prepared.ckpt");
        const double inertial = protocol.inertial_number(sim);
        say(fmt::format(
            "dem: shearing at v_z = {:.4g} m/s{}: inertial number I = {:.3g} (at sigma_w)",
            protocol.state().v_z, config.protocol.rate_control ? " (rate control)" : "", inertial));
        summary.quantities["inertial_number"] = inertial;
        if (inertial > 1e-4 && !config.protocol.rate_control) {
          const std::string w = fmt::format(
              "warning: inertial number I = {:.3g} > 1e-4 (protocol.v_z_m_per_s = {:.4g}): "
              "shearing is not quasi-static",
              inertial, config.protocol.v_z);
          std::fprintf(stderr, "%s\n", w.c_str());
          summary.warnings.push_back(w);
        }
        snapshot();
        if (now == Phase::shear)
          shear_progress.emplace("dem", 1.0, "", ProgressOptions{.quiet = quiet});
      }
    }
    if (ev.half_cycle_finished) recorder.half_cycle(ev.half_cycle);
    if (ev.liquefied)
      say(fmt::format("dem: liquefaction (p <= {} p0) at N = {:.1f}, t = {:.6g} s",
                      config.protocol.liquefaction_ratio, protocol.cycles(), sim.time));
    if (sim.time >= extras.next_record_time) {
      recorder.record(sim, protocol);
      extras.next_record_time += config.output.record_interval;
      if (shear_progress)
        shear_progress->update(protocol.shear_progress());
      else if (prep_progress)
        prep_progress->update(preparation_fraction());
    }
    if (sim.time >= extras.next_vtk_time) {
      snapshot();
      extras.next_vtk_time += config.output.vtk_interval;
    }
    if (sim.time >= extras.next_checkpoint_time) {
      checkpoint(out_dir / "checkpoint.ckpt");
      extras.next_checkpoint_time += config.output.checkpoint_interval;
    }
  }
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.steps = sim.steps - start_steps;
  summary.particles = sim.particles.size();
  recorder.record(sim, protocol);
  snapshot();
  if (summary.interrupted || config.output.final_checkpoint)
    checkpoint(out_dir / "checkpoint.ckpt");
  recorder.finalize();
  if (shear_progress) shear_progress->finish(summary.interrupted ? "interrupted" : "done");
  if (prep_progress) prep_progress->finish(summary.interrupted ? "interrupted" : "done");
  summary.stop_reason =
      summary.interrupted ? "interrupted (checkpoint.ckpt written)" : protocol.stop_reason();
  say(fmt::format(
      "dem: stopped: {}; {} steps in {:.3g} s ({:.3g} M particle-steps/s)", summary.stop_reason,
      summary.steps, summary.wall_seconds,
      summary.wall_seconds > 0
          ? static_cast<double>(summary.steps * summary.particles) / summary.wall_seconds / 1e6
          : 0.0));

  const ProtocolState& st = protocol.state();
  const Measures& m = recorder.last();
  auto& q = summary.quantities;
  q["particles"] = static_cast<double>(summary.particles);
  q["steps"] = static_cast<double>(summary.steps);
  q["wall_seconds"] = summary.wall_seconds;
  if (summary.wall_seconds > 0)
    q["particle_steps_per_second"] =
        static_cast<double>(summary.steps * summary.particles) / summary.wall_seconds;
  q["dt_s"] = sim.dt();
  q["final.time_s"] = sim.time;
  q["final.p_kpa"] = m.p / 1e3;
  q["final.q_kpa"] = m.q / 1e3;
  q["final.z_4"] = m.z[3];
  q["final.floaters_4"] = m.floaters[3];
  q["final.void_ratio"] = m.void_ratio;
  q["final.solid_fraction"] = m.solid_fraction;
  if (st.volume0 > 0.0) {
    q["e0"] = st.e0;
    q["z0"] = st.z0;
    q["z0_walls"] = st.z0_walls;
    q["a_c0"] = st.a_c0;
    q["p0_kpa"] = st.p0 / 1e3;
    q["cycles"] = protocol.cycles();
    q["half_cycles"] = st.half_cycles;
    q["liquefactions"] = st.liquefactions;
    q["max_volume_error"] = st.max_abs_volume_error;
    q["final.eps_q"] = st.eps_q;
    q["final.r_u"] = st.p0 > 0 ? (m.q / 3.0 + st.p0 - m.p) / st.p0 : 0.0;
    if (st.first_liquefaction_cycles >= 0.0)
      q["cycles_to_liquefaction"] = st.first_liquefaction_cycles;
    say(fmt::format(
        "dem: result: {} cycles{}, final r_u = {:.3f}, eps_q = {:.4g}, z_4 = {:.3f}",
        protocol.cycles(),
        st.first_liquefaction_cycles >= 0.0
            ? fmt::format(", first liquefaction at N = {:.1f}", st.first_liquefaction_cycles)
            : std::string(" (not liquefied)"),
        q["final.r_u"], st.eps_q, m.z[3]));
  }
  q["final.z_1"] = m.z[0];
  q["final.z_1_walls"] = m.z_walls[0];
  q["final.a_c"] = m.a_c;
  if (std::isfinite(stress_check)) q["prepared.contact_vs_wall_p_error"] = std::fabs(stress_check);
  return summary;
}

}  // namespace liquefy::dem
