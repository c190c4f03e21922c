// µs per step per zone of the continuum platform on the LEAP-UCD-2017 sloping mesh
// (40 × 8 = 320 zones; 125 × 40 = 5,000 and 500 × 100 = 50,000 zones refine the same slope),
// elastic, Mohr–Coulomb and SANISAND(-Sf) zones, dry and coupled, dynamic steps with Rayleigh
// damping, 1 and 2 threads. Benchmark names end in /<zones wide>/<zones high>/<threads>.
//
//   bench_continuum --benchmark_filter='Step/sanisand_sf/coupled/40/8/2$'
// Counters: us_per_step, us_per_zone_step (CPU time of the calling thread: use the wall
// time column for 2 threads).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <utility>

#include <chrono>
#include <filesystem>

#include "continuum/model.hpp"
#include "continuum/study.hpp"
#include "io/case_file.hpp"
#include "material/sanisand_table.hpp"

using namespace liquefy;
using namespace liquefy::continuum;

namespace {

enum class Kind { elastic, mohr_coulomb, sanisand, sanisand_sf };

Model leap_model(int zones_wide, int zones_high, Kind kind, bool coupled) {
  LayeredMeshSpec spec{.x_min = 0, .x_max = 20, .zones_wide = zones_wide, .z_base = 0};
  spec.layers.push_back({"sand", Polyline{{{0.0, 4.875}, {20.0, 3.125}}}, zones_high});
  Model model(layered_mesh(spec));
  const double water_level = 5.375, gw = 9810.0;
  material::MaterialModel sand = material::LinearElasticParams::from_moduli(622e6, 239e6);
  if (kind == Kind::mohr_coulomb)
    sand = material::MohrCoulombParams::make(622e6, 239e6, 31.0, 0.0, 0.0);
  if (kind == Kind::sanisand || kind == Kind::sanisand_sf) {
    material::SanisandSwitches switches;
    switches.sf = kind == Kind::sanisand_sf;
    sand = material::sanisand_from_table("ottawa-f65", {}, switches);
  }
  model.set_density("all", coupled ? 2030 : 1658);
  model.fix("base", Axis::z);
  model.set_material("all", sand, 0.607, 2e3 * Sym3::Identity());
  // Geostatic start (σ'_v = γ' depth, K0 = 0.5, at least 2 kPa) so SANISAND zones begin near
  // equilibrium and the benchmark times shaking, not a collapse of the initial state.
  const double buoyant = coupled ? 2030 * 9.81 - gw : 1658 * 9.81;
  for (int z = 0; z < model.zone_count(); ++z) {
    const Point2 c = model.grid().zone_centroid(z);
    const double depth = 4.875 - 1.75 * c.x / 20 - c.z;
    const double sv = std::max(buoyant * depth, 2e3);
    model.set_zone_stress(z, tensor::from_components(0.5 * sv, 0.5 * sv, sv, 0, 0, 0), 0.607);
  }
  if (coupled) {
    model.set_permeability("all", 2.29e-4);
    model.enable_fluid({});
    model.initialize_hydrostatic(water_level);
    model.fix_pore_pressure("surface", [&](Point2 p) { return gw * (water_level - p.z); });
    model.set_normal_pressure("surface", [&](Point2 p) { return gw * (water_level - p.z); });
    model.set_flow(true);
  }
  auto motion = std::make_shared<TimeSeries>(integrate(
      ramped_sine({.amplitude = 0.193 * 9.81, .frequency = 1, .cycles = 16, .ramp_cycles = 4})));
  for (const char* wall : {"base", "left", "right"})
    model.prescribe_velocity(wall, Axis::x, motion);
  return model;
}

void Step(benchmark::State& state, Kind kind, bool coupled) {
  const int threads = static_cast<int>(state.range(2));
  omp_set_num_threads(threads);
  Model model =
      leap_model(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), kind, coupled);
  model.prepare_dynamic({.rayleigh_xi = 0.01, .rayleigh_frequency = 1.0});
  for (int i = 0; i < 20; ++i) model.dynamic_step();
  for (auto _ : state) model.dynamic_step();
  // Rates over wall time (UseRealTime below): with two threads the calling thread's CPU time
  // would hide the second thread's work.
  state.counters["us_per_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["us_per_zone_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * model.zone_count() * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["threads"] = threads;
  state.counters["zones"] = model.zone_count();
}

// Args: {zones wide, zones high, threads}: the LEAP mesh (320 zones), and for the scaling
// 5,000 and 50,000 zones on the same slope.
void sizes(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2}) b->Args({40, 8, threads});
}
void scaling(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2}) {
    for (auto [wide, high] : {std::pair{40, 8}, std::pair{125, 40}, std::pair{500, 100}})
      b->Args({wide, high, threads});
  }
}

}  // namespace

// The real LEAP-UCD-2017 case through the real driver (case reader, stages, recorders every
// 5 ms, VTK every 2 s, statistics, spectra, the study's two variants in parallel): all static
// stages, then 3 s of shaking at full amplitude from the first quarter cycle (the zones
// liquefy within it) and 0.5 s of dissipation. What the step benchmarks above do not see
// (stage set-up, output, liquefied updates) shows here; the counter is wall µs per dynamic
// step of one variant (both run at once, one thread each on two).
void LeapCase(benchmark::State& state) {
  const std::filesystem::path case_file =
      std::filesystem::path(LIQUEFY_SOURCE_DIR) / "examples/continuum/07-leap-ucd-2017.toml";
  const std::vector<std::string> overrides = {"motion.0.cycles=3", "motion.0.ramp_cycles=0.25",
                                              "stage.6.duration_s=3.0", "stage.7.duration_s=0.5"};
  const auto out = std::filesystem::temp_directory_path() / "liquefy_bench_leap_case";
  double steps = 0.0;
  for (auto _ : state) {
    std::filesystem::remove_all(out);
    std::filesystem::create_directories(out);
    io::CaseFile file = io::CaseFile::load(case_file, overrides);
    io::TableReader root = file.root();
    if (auto t = root.optional_table("reduced")) t->accept_all();
    for (io::TableReader t : root.tables("check")) t.accept_all();
    (void)root.string("command", "continuum");
    const auto result = run_continuum_case(file, root, out, true);
    steps = result.quantities.at("sf.stage.6.steps") + result.quantities.at("sf.stage.7.steps");
  }
  state.counters["us_per_dynamic_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * steps * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  std::filesystem::remove_all(out);
}

// The names keep their slashes (clang-format would space them out).
// clang-format off
BENCHMARK_CAPTURE(Step, elastic/dry, Kind::elastic, false)->Apply(sizes)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Step, elastic/coupled, Kind::elastic, true)->Apply(sizes)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Step, mohr_coulomb/dry, Kind::mohr_coulomb, false)->Apply(sizes)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Step, mohr_coulomb/coupled, Kind::mohr_coulomb, true)->Apply(sizes)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Step, sanisand/dry, Kind::sanisand, false)->Apply(sizes)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Step, sanisand/coupled, Kind::sanisand, true)->Apply(sizes)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Step, sanisand_sf/dry, Kind::sanisand_sf, false)->Apply(sizes)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Step, sanisand_sf/coupled, Kind::sanisand_sf, true)->Apply(sizes)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Step, scaling/elastic/coupled, Kind::elastic, true)->Apply(scaling)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Step, scaling/sanisand_sf/coupled, Kind::sanisand_sf, true)->Apply(scaling)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(LeapCase)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
// clang-format on

BENCHMARK_MAIN();
