// Zone state (ZoneStateMode): the whole state averaged over the zone after the update (`zone`),
// the internal variables averaged under per-triangle stresses (`variables`), per-triangle states
// (`triangles`).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <memory>
#include <optional>

#include "continuum/model.hpp"
#include "material/sanisand_table.hpp"

using namespace liquefy;
using namespace liquefy::continuum;

namespace {

material::MaterialModel sanisand_sf() {
  material::SanisandSwitches switches;
  switches.sf = true;
  return material::sanisand_from_table("ottawa-f65", {}, switches);
}

// One distorted zone (a trapezoid, so the triangle areas and weights differ), base fixed, the
// top nodes pushed sideways at different rates: the four triangles strain differently.
Model sheared_zone(ZoneStateMode mode, bool non_uniform) {
  Grid grid;
  grid.add_node({0.0, 0.0});
  grid.add_node({1.0, 0.0});
  grid.add_node({non_uniform ? 1.2 : 1.0, non_uniform ? 1.05 : 1.0});
  grid.add_node({0.0, non_uniform ? 0.9 : 1.0});
  grid.add_zone({0, 1, 2, 3});
  grid.node_groups["bottom"] = {0, 1};
  grid.node_groups["top_left"] = {3};
  grid.node_groups["top_right"] = {2};
  grid.zone_groups["all"] = {0};
  Model model(std::move(grid));
  model.set_zone_state(mode);
  model.set_pressure_averaging(false);
  model.set_gravity(0.0);
  model.set_density("all", 20.0);
  model.set_material("all", sanisand_sf(), 0.65,
                     tensor::from_components(50e3, 50e3, 100e3, 0.0, 0.0, 0.0));
  model.fix("bottom", Axis::x);
  model.fix("bottom", Axis::z);
  model.fix("top_left", Axis::z);
  model.fix("top_right", Axis::z);
  auto rate = std::make_shared<TimeSeries>(TimeSeries{{0.0, 1e9}, {1e-3, 1e-3}});
  model.prescribe_velocity("top_right", Axis::x, rate, 1.0);
  model.prescribe_velocity("top_left", Axis::x, rate, non_uniform ? 0.25 : 1.0);
  model.prepare_dynamic({.timestep = 1e-4});
  return model;
}

const material::SanisandState& sanisand(const Model& model, int triangle) {
  return std::get<material::SanisandState>(model.triangle_state(0, triangle));
}

}  // namespace

// Step 1 only sets the velocities (a step strains with the previous half-step velocity);
// step 2 strains the four triangles of the common start state differently. In triangles mode
// (no averaging) they keep the four updates; in zone mode every triangle holds their
// area-weighted mean (each overlay ½), drift-corrected onto the yield surface.
TEST(ZoneState, EveryTriangleGetsTheDriftCorrectedZoneMeanOfTheFourUpdates) {
  Model zone = sheared_zone(ZoneStateMode::zone, true);
  Model triangles = sheared_zone(ZoneStateMode::triangles, true);
  for (int i = 0; i < 2; ++i) {
    zone.dynamic_step();
    triangles.dynamic_step();
  }
  // The four updates differ (otherwise there is nothing to average).
  EXPECT_GT((sanisand(triangles, 0).stress - sanisand(triangles, 3).stress).norm(), 1.0);
  const QuadGeometry g =
      quad_geometry({Point2{0.0, 0.0}, Point2{1.0, 0.0}, Point2{1.2, 1.05}, Point2{0.0, 0.9}});
  material::SanisandState mean = sanisand(triangles, 0);
  mean.stress.setZero();
  mean.alpha.setZero();
  mean.fabric.setZero();
  mean.void_ratio = 0.0;
  mean.liquefaction_factor = 0.0;
  for (int overlay = 0; overlay < 2; ++overlay) {
    const double a1 = g.triangle_area[2 * overlay], a2 = g.triangle_area[2 * overlay + 1];
    for (int k = 0; k < 2; ++k) {
      const double w = 0.5 * (k == 0 ? a1 : a2) / (a1 + a2);
      const material::SanisandState& s = sanisand(triangles, 2 * overlay + k);
      mean.stress += w * s.stress;
      mean.alpha += w * s.alpha;
      mean.fabric += w * s.fabric;
      mean.void_ratio += w * s.void_ratio;
      mean.liquefaction_factor += w * s.liquefaction_factor;
    }
  }
  const material::MaterialModel model = sanisand_sf();
  const double ratio = material::yield_function_ratio(model, mean).value();
  material::MaterialState expected = mean;
  if (ratio > 1e-9) expected = material::drift_correct(model, mean, {}).state;
  const auto& want = std::get<material::SanisandState>(expected);
  for (int t = 0; t < 4; ++t) {
    const material::SanisandState& have = sanisand(zone, t);
    EXPECT_LT((have.stress - want.stress).norm(), 1e-9 * want.stress.norm()) << "triangle " << t;
    EXPECT_LT((have.alpha - want.alpha).norm(), 1e-9 * want.alpha.norm() + 1e-15);
    EXPECT_NEAR(have.void_ratio, want.void_ratio, 1e-14);
  }
}

// Over many steps the two treatments part on a non-uniformly strained zone, and agree to the
// bit on a homogeneously strained one (where the four updates are the same).
TEST(ZoneState, DiffersFromPerTriangleStatesOnlyOnANonUniformZone) {
  for (const bool non_uniform : {true, false}) {
    Model zone = sheared_zone(ZoneStateMode::zone, non_uniform);
    Model triangles = sheared_zone(ZoneStateMode::triangles, non_uniform);
    for (int i = 0; i < 400; ++i) {  // γ ≈ 4e-2 %: into plastic loading
      zone.dynamic_step();
      triangles.dynamic_step();
    }
    const Sym3 a = zone.effective_stress(0), b = triangles.effective_stress(0);
    const double difference = (a - b).norm() / b.norm();
    for (int t = 1; t < 4; ++t) EXPECT_EQ(zone.triangle_state(0, t), zone.triangle_state(0, 0));
    if (non_uniform) {
      EXPECT_GT(difference, 1e-4) << "zone " << a << "\ntriangles " << b;
      EXPECT_NE(triangles.triangle_state(0, 1), triangles.triangle_state(0, 2));
    } else {
      EXPECT_EQ(difference, 0.0);
    }
  }
}

// The zone's variables under each triangle's own stress: in `variables` mode the void ratio
// and every internal variable are the zone mean of the four updates, each triangle keeps the
// stress of its own update, drift-corrected onto the surface of the shared variables when it
// lies outside. The four updates are those of a per-triangle copy stepped from the same state:
// after one step (elastic) and after 400 (plastic loading, where the correction acts).
TEST(ZoneState, VariablesModeSharesTheZoneMeanVariablesUnderEachTrianglesOwnStress) {
  const material::MaterialModel model = sanisand_sf();
  const QuadGeometry g =
      quad_geometry({Point2{0.0, 0.0}, Point2{1.0, 0.0}, Point2{1.2, 1.05}, Point2{0.0, 0.9}});
  Model variables = sheared_zone(ZoneStateMode::variables, true);
  int corrected = 0;
  for (const int warm_up : {1, 399}) {
    for (int i = 0; i < warm_up; ++i) variables.dynamic_step();
    Model updates = variables;  // the same state, stepped without any averaging
    updates.set_zone_state(ZoneStateMode::triangles);
    variables.dynamic_step();
    updates.dynamic_step();
    material::SanisandState mean = sanisand(updates, 0);
    mean.alpha.setZero();
    mean.fabric.setZero();
    mean.alpha_in.setZero();
    mean.alpha_in_previous.setZero();
    mean.void_ratio = mean.liquefaction_factor = mean.p_in = mean.eq_plastic_strain = 0.0;
    for (int overlay = 0; overlay < 2; ++overlay) {
      const double a1 = g.triangle_area[2 * overlay], a2 = g.triangle_area[2 * overlay + 1];
      for (int k = 0; k < 2; ++k) {
        const double w = 0.5 * (k == 0 ? a1 : a2) / (a1 + a2);
        const material::SanisandState& s = sanisand(updates, 2 * overlay + k);
        mean.alpha += w * s.alpha;
        mean.fabric += w * s.fabric;
        mean.alpha_in += w * s.alpha_in;
        mean.alpha_in_previous += w * s.alpha_in_previous;
        mean.void_ratio += w * s.void_ratio;
        mean.liquefaction_factor += w * s.liquefaction_factor;
        mean.p_in += w * s.p_in;
        mean.eq_plastic_strain += w * s.eq_plastic_strain;
      }
    }
    for (int t = 0; t < 4; ++t) {
      material::SanisandState want = mean;
      want.stress = sanisand(updates, t).stress;
      if (material::yield_function_ratio(model, want).value() > 1e-9) {
        want = std::get<material::SanisandState>(material::drift_correct(model, want, {}).state);
        ++corrected;
      }
      const material::SanisandState& have = sanisand(variables, t);
      SCOPED_TRACE(testing::Message() << "step " << warm_up + 1 << ", triangle " << t);
      EXPECT_LT((have.stress - want.stress).norm(), 1e-9 * want.stress.norm());
      EXPECT_LT((have.alpha - want.alpha).norm(), 1e-9 * want.alpha.norm() + 1e-15);
      EXPECT_LT((have.fabric - want.fabric).norm(), 1e-9 * want.fabric.norm() + 1e-15);
      EXPECT_LT((have.alpha_in - want.alpha_in).norm(), 1e-9 * want.alpha_in.norm() + 1e-15);
      EXPECT_NEAR(have.void_ratio, want.void_ratio, 1e-14);
      EXPECT_NEAR(have.p_in, want.p_in, 1e-9 * want.p_in);
      EXPECT_NEAR(have.liquefaction_factor, want.liquefaction_factor, 1e-12);
      EXPECT_LE(material::yield_function_ratio(model, variables.triangle_state(0, t)).value(),
                1e-8);
    }
    // The triangles keep stresses of their own.
    EXPECT_GT((sanisand(variables, 0).stress - sanisand(variables, 3).stress).norm(), 1.0);
  }
  EXPECT_GT(corrected, 0);  // plastic loading: the shared α puts some stresses outside
}

namespace {
// One square zone whose corners are driven in x in the hourglass pattern u_x ∝ (1 − 2x)(1 − 2z)
// (corners (0,0), (1,1) one way, (1,0), (0,1) the other): the mode has no zone-mean strain, so
// only stresses that differ between the triangles resist it.
std::array<double, 2> hourglass_reaction_change(std::optional<ZoneStateMode> mode) {
  Grid grid;
  grid.add_node({0.0, 0.0});
  grid.add_node({1.0, 0.0});
  grid.add_node({1.0, 1.0});
  grid.add_node({0.0, 1.0});
  grid.add_zone({0, 1, 2, 3});
  grid.node_groups["plus"] = {0, 2};
  grid.node_groups["minus"] = {1, 3};
  grid.node_groups["all_nodes"] = {0, 1, 2, 3};
  grid.zone_groups["all"] = {0};
  Model model(std::move(grid));
  if (mode) model.set_zone_state(*mode);
  model.set_gravity(0.0);
  model.set_density("all", 2000.0);
  model.set_material("all", sanisand_sf(), 0.65,
                     tensor::from_components(50e3, 50e3, 100e3, 0.0, 0.0, 0.0));
  model.fix("all_nodes", Axis::z);
  auto rate = std::make_shared<TimeSeries>(TimeSeries{{0.0, 1e9}, {1e-3, 1e-3}});
  model.prescribe_velocity("plus", Axis::x, rate, 1.0);
  model.prescribe_velocity("minus", Axis::x, rate, -1.0);
  model.prepare_dynamic({.timestep = 1e-4});
  model.dynamic_step();
  const double start = model.reaction(0)[0];
  for (int i = 0; i < 100; ++i) model.dynamic_step();  // corner displacement 1e-5 m
  return {model.reaction(0)[0] - start, model.effective_stress(0)(0, 0)};
}
}  // namespace

// With one stress per zone (`zone`) the hourglass mode meets no resistance at all: the zone mean
// of the four updates does not change; per-triangle stresses (`variables`, `triangles`) push
// the driven corner back, with the same stiffness in both to within the model's nonlinearity.
TEST(ZoneState, OnlyPerTriangleStressesResistAnHourglassMode) {
  const auto zone = hourglass_reaction_change(ZoneStateMode::zone);
  const auto variables = hourglass_reaction_change(ZoneStateMode::variables);
  const auto triangles = hourglass_reaction_change(ZoneStateMode::triangles);
  EXPECT_GT(std::abs(triangles[0]), 1.0);  // N per m: a real restoring force
  EXPECT_GT(std::abs(variables[0]), 0.5 * std::abs(triangles[0]));
  EXPECT_LT(std::abs(zone[0]), 1e-3 * std::abs(triangles[0]));
}

// The default keeps the triangles' stresses (the zone-wide model state of A.3.4 is its internal
// variables): a zone's hourglass modes are resisted.
TEST(ZoneState, TheDefaultResistsHourglassModes) {
  const auto by_default = hourglass_reaction_change(std::nullopt);
  const auto triangles = hourglass_reaction_change(ZoneStateMode::triangles);
  EXPECT_GT(std::abs(by_default[0]), 0.5 * std::abs(triangles[0]));
}

namespace {
// The LEAP sloping mesh, geostatic, dry, shaken hard without a ramp (as PressureAveraging.*).
Model shaken_slope(ZoneStateMode mode = ZoneStateMode::zone) {
  LayeredMeshSpec spec{.x_min = 0, .x_max = 20, .zones_wide = 40, .z_base = 0};
  spec.layers.push_back({"sand", Polyline{{{0.0, 4.875}, {20.0, 3.125}}}, 8});
  Model model(layered_mesh(spec));
  model.set_zone_state(mode);
  model.set_density("all", 1658);
  model.fix("base", Axis::z);
  model.set_material("all", sanisand_sf(), 0.607, 2e3 * Sym3::Identity());
  for (int z = 0; z < model.zone_count(); ++z) {
    const Point2 c = model.grid().zone_centroid(z);
    const double sv = std::max(1658 * 9.81 * (4.875 - 1.75 * c.x / 20 - c.z), 2e3);
    model.set_zone_stress(z, tensor::from_components(0.5 * sv, 0.5 * sv, sv, 0, 0, 0), 0.607);
  }
  auto motion = std::make_shared<TimeSeries>(integrate(
      ramped_sine({.amplitude = 0.3 * 9.81, .frequency = 5, .cycles = 4, .ramp_cycles = 0})));
  for (const char* wall : {"base", "left", "right"})
    model.prescribe_velocity(wall, Axis::x, motion);
  model.prepare_dynamic({.rayleigh_xi = 0.01, .rayleigh_frequency = 1.0});
  return model;
}
}  // namespace

TEST(ZoneState, ShakenSlopeZonesShareOneStateOnOrInsideTheSurface) {
  Model model = shaken_slope();
  for (int i = 0; i < 150; ++i) model.dynamic_step();
  EXPECT_EQ(model.drift_fallbacks(), 0u);
  double worst = -1e300;
  int on_surface = 0;  // the test must load zones plastically
  for (int z = 0; z < model.zone_count(); ++z) {
    for (int t = 1; t < 4; ++t) ASSERT_EQ(model.triangle_state(z, t), model.triangle_state(z, 0));
    const double ratio =
        material::yield_function_ratio(model.zone_model(z), model.triangle_state(z, 0)).value();
    worst = std::max(worst, ratio);
    if (ratio > -1e-6) ++on_surface;
  }
  EXPECT_GT(on_surface, model.zone_count() / 10);
  EXPECT_LE(worst, 1e-8);
}

// `variables`: the four triangles of a zone share every internal variable the drift correction
// leaves alone (void ratio, z, α_in, p_in, l; α only where no triangle was corrected) and each
// stays on or inside its surface.
TEST(ZoneState, ShakenSlopeTrianglesShareTheZoneVariablesUnderTheirOwnStresses) {
  Model model = shaken_slope(ZoneStateMode::variables);
  for (int i = 0; i < 150; ++i) model.dynamic_step();
  EXPECT_EQ(model.drift_fallbacks(), 0u);
  EXPECT_GT(model.drift_corrections(), 0u);
  double worst = -1e300;
  int on_surface = 0, distinct_stresses = 0;
  for (int z = 0; z < model.zone_count(); ++z) {
    const auto& first = std::get<material::SanisandState>(model.triangle_state(z, 0));
    for (int t = 0; t < 4; ++t) {
      const auto& s = std::get<material::SanisandState>(model.triangle_state(z, t));
      ASSERT_EQ(s.void_ratio, first.void_ratio);
      ASSERT_EQ(s.fabric, first.fabric);
      ASSERT_EQ(s.alpha_in, first.alpha_in);
      ASSERT_EQ(s.p_in, first.p_in);
      ASSERT_EQ(s.liquefaction_factor, first.liquefaction_factor);
      if (t > 0 && s.stress != first.stress) ++distinct_stresses;
      const double ratio =
          material::yield_function_ratio(model.zone_model(z), model.triangle_state(z, t)).value();
      worst = std::max(worst, ratio);
      if (ratio > -1e-6) ++on_surface;
    }
  }
  EXPECT_GT(on_surface, model.zone_count() / 10);
  EXPECT_GT(distinct_stresses, model.zone_count());
  EXPECT_LE(worst, 1e-8);
}

TEST(ZoneState, ResultsDoNotDependOnThreadCount) {
  const int available = omp_get_max_threads();
  std::vector<std::vector<double>> runs;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    Model model = shaken_slope(ZoneStateMode::variables);
    for (int i = 0; i < 100; ++i) model.dynamic_step();
    std::vector<double> out;
    for (int n = 0; n < model.node_count(); ++n) out.push_back(model.velocity(n)[0]);
    for (int z = 0; z < model.zone_count(); ++z) out.push_back(model.effective_stress(z)(0, 2));
    runs.push_back(std::move(out));
  }
  omp_set_num_threads(available);
  ASSERT_EQ(runs[0].size(), runs[1].size());
  for (std::size_t i = 0; i < runs[0].size(); ++i)
    ASSERT_EQ(runs[0][i], runs[1][i]) << "entry " << i;
}

// Three SANISAND-Sf updates of the full LEAP run (t = 11.27 s at p = 4.3 kPa with a stress
// ratio beyond the critical one; t = 9.70 s at p = 3.2 kPa with τ_xz ≈ p; t = 10.50 s at
// p = 0.64 kPa in the down-slope surface zone) that the default integration cannot finish
// (its cutting-plane return hits the iteration cap; the third also fails with 10 × the
// iterations and under error control, in 1 to 256 parts): the continuum's retry gets through
// them and counts the attempts.
namespace {
struct FailingUpdate {
  std::array<double, 6> stress, alpha, alpha_in, alpha_in_previous, fabric, increment;
  double void_ratio, p_in, eq_plastic_strain, l;
};
Sym3 sym(const std::array<double, 6>& v) {
  return tensor::from_components(v[0], v[1], v[2], v[3], v[4], v[5]);
}
const std::array<FailingUpdate, 3> kFailing{{
    {{8702.2398764638765, 3430.5244593566463, 680.60956820794729, 0, 0, -1187.7052425755373},
     {1.0271555489965412, -0.19562082273427667, -0.8315347262622641, 0, 0, -0.27413019132546784},
     {1.0275328977750258, -0.19541594493040784, -0.83211695284461851, 0, 0, -0.2687832387809807},
     {1.0274828692168065, -0.19528046835395599, -0.83220240086285069, 0, 0, -0.26921791196017347},
     {-3.7382026721464086, 3.8147772087957668, -0.076574536649325703, 0, 0, 3.7848764534342618},
     {1.5938516080184974e-06, 0, -1.9256045848070182e-06, 0, 0, 3.5881534428615084e-06},
     0.61332746655760717,
     4214.471600137751,
     6.4187653142124304e-06,
     2.0301536251868244e-06},
    {{3309.8890076309149, 2617.5468512319007, 3678.4442283177523, 0, 0, -3172.1080166900556},
     {0.032466243436852567, -0.18200942610685367, 0.14954318267000138, 0, 0, -0.98009074025588461},
     {0.025204163843616911, -0.18146591895831563, 0.1562617551146985, 0, 0, -0.97923973402239828},
     {0.021288528624814191, -0.18152218499428258, 0.16023365636946874, 0, 0, -0.97900863559272977},
     {-2.7080951474066617, 3.0650558954856821, -0.35696074807902678, 0, 0, 3.5106798630582521},
     {-4.0548652695476356e-06, 0, 3.6988200205526219e-06, 0, 0, -2.34511547969155e-06},
     0.60700542670815927,
     3181.6230107416441,
     2.6062520150356601e-06,
     8.4853941068033419e-08},
    {{1258.0284577306199, 579.36293865767379, 67.82191911025447, 0, 0, 25.836142208654898},
     {0.96955801235014227, -0.086692896570151584, -0.88286511577999049, 0, 0, 0.040797332989094111},
     {0.97097584319378538, -0.089840823115616766, -0.88113502007816857, 0, 0, 0.032411328622369624},
     {0.98006528609367494, -0.11422825036078874, -0.86583703573288651, 0, 0, 0.013295573215689182},
     {2.7674658456962802, 4.3373268176962592, -7.1047926633926366, 0, 0, -0.41869993874470623},
     {5.0686137012542548e-07, 0, -5.7068025774373405e-07, 0, 0, -6.8044828123977967e-07},
     0.62768182171568221,
     619.34076776481993,
     8.075824048572214e-07,
     0.0074196169411255841},
}};
}  // namespace

TEST(MaterialRetry, FailedLiquefiedUpdatesAreRetriedAndCounted) {
  const material::MaterialModel model = sanisand_sf();
  const material::IntegrationOptions options;
  int exercised = 0;
  for (const FailingUpdate& f : kFailing) {
    material::SanisandState s;
    s.stress = sym(f.stress);
    s.void_ratio = f.void_ratio;
    s.alpha = sym(f.alpha);
    s.alpha_in = sym(f.alpha_in);
    s.alpha_in_previous = sym(f.alpha_in_previous);
    s.fabric = sym(f.fabric);
    s.p_in = f.p_in;
    s.eq_plastic_strain = f.eq_plastic_strain;
    s.liquefaction_factor = f.l;
    const material::MaterialState start = s;
    const Sym3 increment = sym(f.increment);
    // Once the material library integrates it, the retry has nothing to do here.
    if (material::update(model, start, increment, options).info.status != material::Status::failed)
      continue;
    ++exercised;
    RetryCount count;
    const auto result = update_with_retries(model, start, increment, options, count);
    ASSERT_NE(result.info.status, material::Status::failed);
    EXPECT_GE(count.attempts, 1u);
    EXPECT_EQ(count.failed, 0u);
    EXPECT_TRUE(tensor::all_finite(material::stress(result.state)));
    EXPECT_LE(material::yield_function_ratio(model, result.state).value(), 1e-8);
  }
  // An update that succeeds is the plain update, bit for bit, with nothing counted.
  const material::MaterialState easy =
      material::initial_state(model, tensor::from_components(50e3, 50e3, 100e3, 0, 0, 0), 0.65);
  RetryCount none;
  const Sym3 small = 1e-6 * tensor::from_components(1, 0, -1, 0, 0, 1);
  EXPECT_EQ(update_with_retries(model, easy, small, options, none).state,
            material::update(model, easy, small, options).state);
  EXPECT_EQ(none.attempts, 0u);
  if (exercised == 0) GTEST_SKIP() << "the material library now integrates all three updates";
}
