#include "dem/case_reader.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace liquefy::dem {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

std::optional<V3> optional_point(io::TableReader& t, const std::string& key) {
  if (!t.has(key)) return std::nullopt;
  const std::vector<double> v = t.reals(key, io::Range::any());
  if (v.size() != 3) throw input_error("expected three coordinates", t.context(key));
  return V3{v[0], v[1], v[2]};
}
}  // namespace

RunConfig read_run_config(io::TableReader root) {
  RunConfig c;
  {
    io::TableReader s = root.table("sample");
    const std::string source =
        s.choice("source", {"lattice", "file", "sample", "checkpoint"}, "lattice");
    c.sample.source = source == "lattice"  ? SampleSource::lattice
                      : source == "file"   ? SampleSource::file
                      : source == "sample" ? SampleSource::sample
                                           : SampleSource::checkpoint;
    LatticeSpec& l = c.sample.lattice;
    const std::vector<double> n = s.reals("lattice", io::Range::closed(1, 1000), {17, 17, 17});
    if (n.size() != 3)
      throw input_error("expected three node counts [nx, ny, nz]", s.context("lattice"));
    l.nx = static_cast<int>(n[0]);
    l.ny = static_cast<int>(n[1]);
    l.nz = static_cast<int>(n[2]);
    l.r_min = s.real("r_min_mm", io::Range::positive(), 0.4) * 1e-3;
    l.r_max = s.real("r_max_mm", io::Range::positive(), 1.2) * 1e-3;
    if (l.r_max < l.r_min)
      throw input_error("r_max_mm must not be smaller than r_min_mm",
                        {.key = "sample.r_max_mm",
                         .value = fmt::format("{}", l.r_max * 1e3),
                         .allowed = fmt::format(">= {}", l.r_min * 1e3)});
    l.spacing_factor = s.real("spacing_factor", io::Range::at_least(2.0), 2.12);
    l.density = s.real("density_kg_per_m3", io::Range::positive(), 2650.0);
    l.max_speed = s.real("max_speed_m_per_s", io::Range::non_negative(), 0.1);
    c.sample.seed =
        static_cast<std::uint64_t>(s.integer("seed", 0, std::numeric_limits<long long>::max(), 1));
    if (c.sample.source != SampleSource::lattice)
      c.sample.file = s.path("file");
    else if (s.has("file"))
      (void)s.path("file");  // kept for a [reduced] switch to the lattice
    c.sample.box_lo = optional_point(s, "box_lo_m");
    c.sample.box_hi = optional_point(s, "box_hi_m");
    c.sample.allowed_overlap = s.real("allowed_overlap", io::Range::closed(0, 1), 0.0);
    s.finish();
  }
  {
    io::TableReader t = root.table("contact");
    ContactParams& p = c.contact;
    p.k_n = t.real("k_n_n_per_m", io::Range::positive(), 1e7);
    p.e_n = t.real("e_n", io::Range::open(0, 1), 0.2);
    p.k_t_ratio = t.real("k_t_ratio", io::Range::positive(), 0.8);
    p.k_r_ratio = t.real("k_r_ratio", io::Range::positive(), 0.4);
    p.k_o_ratio = t.real("k_o_ratio", io::Range::positive(), 0.4);
    p.gamma_t_ratio = t.real("gamma_t_ratio", io::Range::non_negative(), 0.2);
    p.gamma_r_ratio = t.real("gamma_r_ratio", io::Range::non_negative(), 0.05);
    p.gamma_o_ratio = t.real("gamma_o_ratio", io::Range::non_negative(), 0.05);
    p.mu_r = t.real("mu_r", io::Range::non_negative(), 0.05);
    p.mu_o = t.real("mu_o", io::Range::non_negative(), p.mu_r);
    p.rolling = t.boolean("rolling", true);
    p.torsion = t.boolean("torsion", true);
    p.repulsive_only = t.boolean("repulsive_only", true);
    p.match_clamped_restitution = t.choice("damping", {"poeschel_schwager", "clamped_restitution"},
                                           "poeschel_schwager") == "clamped_restitution";
    if (p.match_clamped_restitution && p.repulsive_only &&
        !std::isfinite(restitution_for_clamped(p.e_n)))
      throw input_error("the clamped normal law cannot restitute this little",
                        {.key = "contact.e_n",
                         .value = fmt::format("{}", p.e_n),
                         .allowed = fmt::format(
                             "> {:.4f} with damping = \"clamped_restitution\" (critical damping)",
                             clamped_restitution(1e-12))});
    t.finish();
  }
  {
    io::TableReader e = root.table("engine");
    c.dt = e.real("dt_s", io::Range::non_negative(), 0.0);
    c.dt_fraction = e.real("dt_fraction", io::Range{0.0, 0.2, true, false}, 0.02);
    c.skin = e.real("skin_mm", io::Range::non_negative(), 0.0) * 1e-3;
    c.threads = static_cast<int>(e.integer("threads", 0, 256, 0));
    e.finish();
  }
  {
    io::TableReader t = root.table("protocol");
    ProtocolConfig& p = c.protocol;
    p.sigma_w = t.real("sigma_w_kpa", io::Range::positive(), 100.0) * 1e3;
    p.mu_compress = t.real("mu_compress", io::Range::non_negative(), 0.3);
    p.servo_walls = static_cast<int>(t.integer("servo_walls", 3, 6, 6));
    if (p.servo_walls != 3 && p.servo_walls != 6)
      throw input_error("servo walls are all six or the three upper ones",
                        {.key = "protocol.servo_walls",
                         .value = fmt::format("{}", p.servo_walls),
                         .allowed = "3 or 6"});
    {
      const std::string law = t.choice(
          "servo_law", {"bulk_stiffness", "fixed_gain", "contact_stiffness"}, "bulk_stiffness");
      p.servo_law = law == "bulk_stiffness" ? ServoLaw::bulk_stiffness
                    : law == "fixed_gain"   ? ServoLaw::fixed_gain
                                            : ServoLaw::contact_stiffness;
    }
    p.servo_wave_crossings = t.real("servo_wave_crossings", io::Range::positive(), 5.0);
    p.servo_max_speed = t.real("servo_max_speed_m_per_s", io::Range::positive(), 0.1);
    p.servo_gain = t.real("servo_gain_m_per_s_per_kpa", io::Range::non_negative(), 0.0) * 1e-3;
    p.approach_speed = t.real("approach_speed_m_per_s", io::Range::non_negative(), 0.0);
    p.approach_solid_fraction =
        t.real("approach_solid_fraction", io::Range{0.0, 0.74, true, false}, 0.0);
    p.servo_relaxation = t.real("servo_relaxation_tc", io::Range::positive(), 50.0);
    p.stress_tolerance = t.real("stress_tolerance", io::Range::open(0, 1), 0.02);
    p.static_speed = t.real("static_speed_m_per_s", io::Range::positive(), 1e-8);
    p.static_angular_speed = t.real("static_angular_speed_rad_per_s", io::Range::positive(), 1e-8);
    p.static_sliding_fraction = t.real("static_sliding_fraction", io::Range::closed(0, 1), 0.01);
    p.static_average = t.choice("static_average", {"all", "touching"}, "all") == "all"
                           ? StaticAverage::all
                           : StaticAverage::touching;
    p.rest_rattlers = t.boolean("rest_rattlers", true);
    p.check_interval = t.real("check_interval_s", io::Range::positive(), 1e-5);
    p.static_floor_window = t.real("static_floor_window_s", io::Range::non_negative(), 0.0);
    p.static_floor_max_ratio =
        t.real("static_floor_max_ratio", io::Range{1.0, HUGE_VAL, false, false}, 10.0);
    p.max_preparation_time = t.real("max_preparation_time_s", io::Range::positive(), 1.0);
    p.mu_shear = t.real("mu_shear", io::Range::non_negative(), 0.5);
    p.v_z = t.real("v_z_m_per_s", io::Range::positive(), 1e-3);
    p.rate_control = t.boolean("rate_control", false);
    p.target_inertial_number = t.real("target_inertial_number", io::Range::open(0, 1), 1e-4);
    p.v_z_min = t.real("v_z_min_m_per_s", io::Range::positive(), 1e-5);
    p.v_z_max = t.real("v_z_max_m_per_s", io::Range::positive(), 0.1);
    if (p.v_z_max < p.v_z_min)
      throw input_error("v_z_max_m_per_s must not be below v_z_min_m_per_s",
                        {.key = "protocol.v_z_max_m_per_s",
                         .value = fmt::format("{}", p.v_z_max),
                         .allowed = fmt::format(">= {}", p.v_z_min)});
    p.q_amp = t.real("q_amp_kpa", io::Range::positive(), 30.0) * 1e3;
    p.deviator = t.choice("deviator", {"contact", "wall"}, "contact") == "contact"
                     ? DeviatorSource::contact
                     : DeviatorSource::wall;
    p.detect_interval = static_cast<int>(t.integer("detect_interval_steps", 1, 1000000, 16));
    p.liquefaction_ratio = t.real("liquefaction_ratio", io::Range::open(0, 1), 0.01);
    p.p_th = t.real("p_th_kpa", io::Range::non_negative(), 1.0) * 1e3;
    p.max_cycles = static_cast<int>(t.integer("max_cycles", 0, 1000000, 50));
    p.max_liquefactions = static_cast<int>(t.integer("max_liquefactions", 0, 1000000, 0));
    p.post_liquefaction_cycles =
        static_cast<int>(t.integer("post_liquefaction_cycles", -1, 1000000, -1));
    p.max_strain = t.real("max_strain", io::Range::non_negative(), 0.0);
    p.max_shear_time = t.real("max_shear_time_s", io::Range::positive(), 1e300);
    p.skip_preparation = t.boolean("skip_preparation", false);
    p.prepare_only = t.boolean("prepare_only", false);
    if (!p.prepare_only && p.max_cycles == 0 && p.max_liquefactions == 0 &&
        p.post_liquefaction_cycles < 0 && p.max_strain == 0.0 && p.max_shear_time >= 1e300)
      throw input_error("the cyclic stage has no stop rule",
                        {.key = "protocol.max_cycles",
                         .value = "0",
                         .allowed = "max_cycles, max_liquefactions, post_liquefaction_cycles, "
                                    "max_strain or max_shear_time_s"});
    t.finish();
  }
  {
    io::TableReader o = root.table("output");
    c.output.record_interval = o.real("record_interval_s", io::Range::positive(), 1e-4);
    c.output.vtk = o.boolean("vtk", true);
    c.output.vtk_interval = o.real("vtk_interval_s", io::Range::non_negative(), 0.0);
    c.output.checkpoint_interval = o.real("checkpoint_interval_s", io::Range::non_negative(), 0.0);
    c.output.final_checkpoint = o.boolean("final_checkpoint", true);
    o.finish();
  }
  return c;
}

}  // namespace liquefy::dem
