// The platform's verification problems against closed-form solutions, at sizes that keep the
// default test run short. The full-size versions are the examples in examples/continuum.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "continuum/model.hpp"
#include "core/error.hpp"

using namespace liquefy;
using namespace liquefy::continuum;
using material::LinearElasticParams;

namespace {

/// A one-zone-wide column of `zones` zones of size h (square), base at z = 0.
Grid column(int zones, double h, int wide = 1) {
  LayeredMeshSpec spec{.x_min = 0, .x_max = h * wide, .zones_wide = wide, .z_base = 0};
  spec.layers.push_back({"soil", Polyline{{{0.0, h * zones}}}, zones});
  return layered_mesh(spec);
}

int top_left(const Model& m) {
  return m.grid().node_group("surface").front();
}

/// Series solution of Terzaghi's 1D consolidation, drained top, impermeable base:
/// u/u₀ = Σ 2/M sin(M Z) exp(−M² T), M = π(2m+1)/2, Z = depth/H.
double terzaghi_u(double depth_ratio, double time_factor) {
  double u = 0;
  for (int m = 0; m < 200; ++m) {
    const double big_m = std::numbers::pi * (2 * m + 1) / 2;
    u += 2 / big_m * std::sin(big_m * depth_ratio) * std::exp(-big_m * big_m * time_factor);
  }
  return u;
}
double terzaghi_degree(double time_factor) {
  double sum = 0;
  for (int m = 0; m < 200; ++m) {
    const double big_m = std::numbers::pi * (2 * m + 1) / 2;
    sum += 2 / (big_m * big_m) * std::exp(-big_m * big_m * time_factor);
  }
  return 1 - sum;
}

}  // namespace

TEST(Verification, GravityEquilibriumOfLayeredSubmergedColumn) {
  LayeredMeshSpec spec{.x_min = 0, .x_max = 0.5, .zones_wide = 1, .z_base = 0};
  spec.layers.push_back({"dense", Polyline{{{0.0, 2.0}}}, 4});
  spec.layers.push_back({"loose", Polyline{{{0.0, 4.0}}}, 4});
  Model model(layered_mesh(spec));
  const double nu = 0.3;
  model.set_material("layer.dense", LinearElasticParams::from_young(80e6, nu), 0.6);
  model.set_material("layer.loose", LinearElasticParams::from_young(40e6, nu), 0.7);
  const double rho_dense = 2050, rho_loose = 1980;
  model.set_density("layer.dense", rho_dense);
  model.set_density("layer.loose", rho_loose);
  model.fix("base", Axis::x);
  model.fix("base", Axis::z);
  model.fix("left", Axis::x);
  model.fix("right", Axis::x);
  FluidProperties fluid;
  model.enable_fluid(fluid);
  model.initialize_hydrostatic(4.0);
  const StaticResult r = model.solve_static({.ratio_limit = 1e-7});
  ASSERT_TRUE(r.converged) << "ratio " << r.ratio << " after " << r.steps;
  const double g = 9.81, gw = fluid.water_unit_weight;
  const double k0 = nu / (1 - nu);
  for (int z = 0; z < model.zone_count(); ++z) {
    const double depth = 4.0 - model.grid().zone_centroid(z).z;
    const double in_loose = std::min(depth, 2.0), in_dense = std::max(0.0, depth - 2.0);
    const double sigma_v = (rho_loose * g - gw) * in_loose + (rho_dense * g - gw) * in_dense;
    const Sym3 s = model.effective_stress(z);
    EXPECT_NEAR(s(2, 2), sigma_v, 1e-4 * sigma_v) << "zone " << z;
    EXPECT_NEAR(s(0, 0), k0 * sigma_v, 1e-4 * sigma_v) << "zone " << z;
    EXPECT_NEAR(model.zone_pore_pressure(z), gw * depth, 1e-9 * gw);
  }
}

TEST(Verification, ShearWaveArrivalAndFreeSurfaceDoubling) {
  // Vs = 100 m/s, H = 10 m, 40 zones; base velocity pulse v0 sin²(πt/T), T = 0.05 s
  // (≈ 20 zones per wavelength). The surface sees 2 v0 at t = H/Vs + T/2.
  const double h = 0.25, height = 10.0, vs = 100.0, rho = 2000.0, v0 = 0.1, pulse = 0.05;
  Model model(column(40, h));
  const double g_mod = rho * vs * vs;
  model.set_material("all", LinearElasticParams::from_moduli(2.0 * g_mod, g_mod), 0.6);
  model.set_density("all", rho);
  model.set_gravity(0.0);
  for (const char* group : {"base", "left", "right"}) model.fix(group, Axis::z);
  auto history = std::make_shared<TimeSeries>();
  for (int i = 0; i <= 2000; ++i) {
    const double t = i * pulse / 1000;
    history->time.push_back(t);
    history->value.push_back(t < pulse ? v0 * std::pow(std::sin(std::numbers::pi * t / pulse), 2)
                                       : 0.0);
  }
  model.prescribe_velocity("base", Axis::x, history);
  const int top = top_left(model);
  double peak = 0, peak_time = 0;
  model.run_dynamic(0.3, {}, [&] {
    if (model.velocity(top)[0] > peak) {
      peak = model.velocity(top)[0];
      peak_time = model.time() - 0.5 * model.timestep();  // velocities live at half steps
    }
  });
  EXPECT_NEAR(peak_time, height / vs + pulse / 2, 0.02 * (height / vs));
  EXPECT_NEAR(peak, 2 * v0, 0.03 * 2 * v0);
}

TEST(Verification, ShearWaveThroughCompliantBaseLeavesTheColumn) {
  // Same column with a Lysmer base: the upgoing pulse doubles at the surface, travels back
  // down and leaves through the base, so no second arrival reaches the surface (a rigid base
  // would send back −2 v0 at 3H/Vs + T/2).
  const double h = 0.25, height = 10.0, vs = 100.0, rho = 2000.0, v0 = 0.1, pulse = 0.05;
  Model model(column(40, h));
  const double g_mod = rho * vs * vs;
  model.set_material("all", LinearElasticParams::from_moduli(2.0 * g_mod, g_mod), 0.6);
  model.set_density("all", rho);
  model.set_gravity(0.0);
  for (const char* group : {"base", "left", "right"}) model.fix(group, Axis::z);
  auto upgoing = std::make_shared<TimeSeries>();
  for (int i = 0; i <= 2000; ++i) {
    const double t = i * pulse / 1000;
    upgoing->time.push_back(t);
    upgoing->value.push_back(t < pulse ? v0 * std::pow(std::sin(std::numbers::pi * t / pulse), 2)
                                       : 0.0);
  }
  model.set_compliant_base("base", rho, vs, vs * std::sqrt(10.0 / 3.0), upgoing);  // K = 2G
  const int top = top_left(model);
  double first = 0, later = 0;
  model.run_dynamic(0.45, {}, [&] {
    const double v = model.velocity(top)[0], t = model.time();
    if (t < 2 * height / vs) first = std::max(first, v);
    if (t > 2.5 * height / vs) later = std::max(later, std::abs(v));
  });
  EXPECT_NEAR(first, 2 * v0, 0.03 * 2 * v0);
  EXPECT_LT(later, 0.05 * v0);
}

TEST(Verification, ColumnNaturalFrequency) {
  // First mode of a fixed-base elastic column: f₁ = Vs / 4H. Start from a velocity field in
  // the mode shape sin(πz/2H) and time the zero crossings of the surface velocity.
  const double vs = 150.0, height = 10.0, rho = 1900;
  const int n = 20;
  Model model(column(n, height / n));
  const double g_mod = rho * vs * vs;
  model.set_material("all", LinearElasticParams::from_moduli(3.0 * g_mod, g_mod), 0.6);
  model.set_density("all", rho);
  model.set_gravity(0.0);
  for (const char* group : {"base", "left", "right"}) model.fix(group, Axis::z);
  model.fix("base", Axis::x);
  for (int node = 0; node < model.node_count(); ++node) {
    const double z = model.grid().nodes[node].z;
    model.set_velocity(node, {std::sin(std::numbers::pi * z / (2 * height)), 0.0});
  }
  const int top = top_left(model);
  const double f1 = vs / (4 * height);
  std::vector<double> crossings;
  double previous = 1.0, previous_time = 0.0;
  model.run_dynamic(3.2 / f1, {}, [&] {
    const double v = model.velocity(top)[0];
    const double t = model.time() - 0.5 * model.timestep();
    if ((v < 0) != (previous < 0))
      crossings.push_back(previous_time + (t - previous_time) * previous / (previous - v));
    previous = v;
    previous_time = t;
  });
  ASSERT_GE(crossings.size(), 6u);
  const double period =
      2 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  EXPECT_NEAR(1 / period, f1, 0.02 * f1);
}

namespace {
struct Oedometer {
  Model model;
  double modulus, porosity, load;
};
/// A drained-top, impermeable-base column of saturated elastic soil under a surface load.
Oedometer oedometer(int zones, double height, double k, double water_bulk) {
  Oedometer o{Model(column(zones, height / zones)), 0, 0, 100e3};
  const auto params = LinearElasticParams::from_young(75e6, 0.25);  // M = 90 MPa
  o.modulus = params.bulk_modulus + 4.0 / 3.0 * params.shear_modulus;
  const double e = 0.6;
  o.porosity = e / (1 + e);
  o.model.set_material("all", params, e);
  o.model.set_density("all", 2000);
  o.model.set_gravity(0.0);
  o.model.set_permeability("all", k);
  o.model.fix("base", Axis::x);
  o.model.fix("base", Axis::z);
  o.model.fix("left", Axis::x);
  o.model.fix("right", Axis::x);
  o.model.enable_fluid({.water_bulk_modulus = water_bulk});
  o.model.set_normal_pressure("surface", [&](Point2) { return o.load; });
  return o;
}
}  // namespace

TEST(Verification, UndrainedLoadingThenDissipation) {
  // Stiff water: Δu = B Δσ with B = (K_w/n) / (M + K_w/n) ≈ 0.98; then drainage to u = 0.
  const double height = 1.0;
  Oedometer o = oedometer(5, height, 2.2e-4, 2.2e9);  // c_v ≈ 2 m²/s
  Model& m = o.model;
  m.set_flow(false);
  m.set_reference_state();
  const DynamicOptions quasi_static{.local_damping = 0.8};
  m.run_dynamic(0.1, quasi_static);
  const double stiff = 2.2e9 / o.porosity;
  const double b = stiff / (o.modulus + stiff);
  EXPECT_GT(b, 0.98);
  for (int node = 0; node < m.node_count(); ++node) {
    EXPECT_NEAR(m.pore_pressure(node), b * o.load, 0.005 * o.load) << "node " << node;
  }
  const int top = top_left(m);
  EXPECT_NEAR(-m.displacement(top)[1], (1 - b) * o.load * height / o.modulus,
              0.01 * (1 - b) * o.load * height / o.modulus);
  // Drain through the surface; c_v = k / (γ_w (1/M + n/K_w)), run to T = 2.
  m.fix_pore_pressure("surface", [](Point2) { return 0.0; });
  m.set_flow(true);
  const double cv = 2.2e-4 / (9810 * (1 / o.modulus + o.porosity / 2.2e9));
  m.run_dynamic(2.0 * height * height / cv, quasi_static);
  for (int node = 0; node < m.node_count(); ++node)
    EXPECT_LT(std::abs(m.pore_pressure(node)), 0.02 * o.load);
  EXPECT_NEAR(-m.displacement(top)[1], o.load * height / o.modulus,
              0.02 * o.load * height / o.modulus);
}

TEST(Verification, TerzaghiConsolidationIsochronesAndSettlement) {
  // A softer water (K_w = 0.22 GPa) keeps the diffusivity limit affordable; the series
  // solution then starts from u₀ = B p and uses the storage-corrected c_v.
  const double height = 1.0, k = 2.5e-4, water = 2.2e8;  // c_v ≈ 2 m²/s
  Oedometer o = oedometer(20, height, k, water);
  Model& m = o.model;
  const double stiff = water / o.porosity;
  const double b = stiff / (o.modulus + stiff);
  const double u0 = b * o.load;
  // Instantaneous undrained load, then drainage from the surface.
  m.set_flow(false);
  const DynamicOptions quasi_static{.local_damping = 0.8};
  m.run_dynamic(0.1, quasi_static);
  const int top = top_left(m);
  const double s0 = -m.displacement(top)[1];
  m.fix_pore_pressure("surface", [](Point2) { return 0.0; });
  m.set_flow(true);
  const double cv = k / (9810 * (1 / o.modulus + o.porosity / water));
  const double start = m.time();
  const double s_final = o.load * height / o.modulus;
  for (double t_factor : {0.05, 0.2, 0.5}) {
    m.run_dynamic(start + t_factor * height * height / cv - m.time(), quasi_static);
    const double t = (m.time() - start) * cv / (height * height);
    for (int node : m.grid().node_group("left")) {
      const double depth = height - m.grid().nodes[node].z;
      EXPECT_NEAR(m.pore_pressure(node), u0 * terzaghi_u(depth / height, t), 0.02 * u0)
          << "T = " << t << " depth " << depth;
    }
    const double settlement = s0 + (s_final - s0) * terzaghi_degree(t);
    EXPECT_NEAR(-m.displacement(top)[1], settlement, 0.02 * settlement) << "T = " << t;
  }
}

TEST(Verification, CheckpointRestartIsBitwiseIdentical) {
  auto build = [] {
    Oedometer o = oedometer(6, 1.0, 0.05, 2.2e9);
    o.model.fix_pore_pressure("surface", [](Point2) { return 0.0; });
    o.model.set_flow(true);
    return o;
  };
  const DynamicOptions options{.rayleigh_xi = 0.02, .rayleigh_frequency = 5.0};
  Oedometer straight = build();
  straight.model.prepare_dynamic(options);
  for (int i = 0; i < 400; ++i) straight.model.dynamic_step();

  Oedometer first = build();
  first.model.prepare_dynamic(options);
  for (int i = 0; i < 150; ++i) first.model.dynamic_step();
  std::stringstream file;
  first.model.save_state(file);
  Oedometer resumed = build();
  resumed.model.prepare_dynamic(options);
  resumed.model.load_state(file);
  for (int i = 0; i < 250; ++i) resumed.model.dynamic_step();

  ASSERT_EQ(resumed.model.steps(), straight.model.steps());
  for (int n = 0; n < straight.model.node_count(); ++n) {
    EXPECT_EQ(resumed.model.displacement(n), straight.model.displacement(n));
    EXPECT_EQ(resumed.model.pore_pressure(n), straight.model.pore_pressure(n));
  }
  for (int z = 0; z < straight.model.zone_count(); ++z) {
    EXPECT_TRUE(resumed.model.effective_stress(z) == straight.model.effective_stress(z));
  }
}

TEST(BadInput, ContradictoryBoundaryAndBadProperties) {
  Model model(column(2, 1.0));
  model.fix("base", Axis::x);
  auto history = std::make_shared<TimeSeries>(TimeSeries{{0, 1}, {0, 1}});
  EXPECT_THROW(model.prescribe_velocity("base", Axis::x, history), Error);
  EXPECT_THROW(model.set_permeability("all", 0.0), Error);
  EXPECT_THROW(model.set_density("all", -1.0), Error);
  try {
    model.prepare_dynamic({});  // zones without material
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
  }
  model.set_material("all", LinearElasticParams::from_moduli(1e8, 5e7), 0.6);
  model.set_density("all", 2000);
  const double limit = model.timestep_info({}).mechanical;
  EXPECT_THROW(model.prepare_dynamic({.timestep = 2 * limit}), Error);
  EXPECT_NO_THROW(model.prepare_dynamic({.timestep = 0.5 * limit}));
}
