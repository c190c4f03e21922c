// Driver overhead on the DSS workload (issue 4: ≤ 20 % over the bare material update).
//
// Workload: Ottawa F-65 SANISAND-Sf, σ'_v0 = 102 kPa, σ'_h0 = 51 kPa, e0 = 0.5836,
// undrained simple shear at CSR 0.174 in Δγ = 1e-5 steps for 3 cycles. "Bare" is the
// smallest loop that does the same physics: one material update per step and a reversal
// when τ passes ±CSR σ'_v0. "Driver" is lab::run_test on the same stage (reversal landing,
// metrics, pore pressure, state variables), without and with building every results.csv row.
// Compare the per-step times (items_per_second).
#include <benchmark/benchmark.h>

#include "lab/output.hpp"
#include "lab/protocol.hpp"
#include "material/sanisand_table.hpp"

namespace {

using namespace liquefy;

constexpr double kCsr = 0.174;
constexpr double kSigmaV = 102e3;
constexpr double kIncrement = 1e-5;
constexpr int kCycles = 3;

material::MaterialModel ottawa() {
  return material::sanisand_from_table("ottawa-f65", {}, {.sf = true});
}
Sym3 k0_stress() {
  return tensor::from_components(51e3, 51e3, kSigmaV, 0, 0, 0);
}

lab::LabTest dss_test() {
  lab::Stage stage;
  stage.type = lab::StageType::simple_shear;
  stage.drainage = lab::Drainage::undrained;
  stage.strain_increment = kIncrement;
  stage.csr = kCsr;
  stage.max_cycles = kCycles;
  stage.key = "stage.0";
  return {ottawa(), k0_stress(), 0.5836, {stage}, {}, {}};
}

void BM_BareMaterialUpdate(benchmark::State& state) {
  const auto model = ottawa();
  long steps = 0;
  for (auto _ : state) {
    auto current = material::initial_state(model, k0_stress(), 0.5836);
    double direction = 1.0;
    int reversals = 0;
    while (reversals < 2 * kCycles) {
      const Sym3 d = tensor::from_components(0, 0, 0, 0, 0, 0.5 * direction * kIncrement);
      auto result = material::update(model, current, d, {});
      current = std::move(result.state);
      ++steps;
      const double tau = material::stress(current)(0, 2);
      if (direction * tau >= kCsr * kSigmaV) {
        direction = -direction;
        ++reversals;
      }
    }
    benchmark::DoNotOptimize(current);
  }
  state.SetItemsProcessed(steps);
}
BENCHMARK(BM_BareMaterialUpdate)->Unit(benchmark::kMillisecond);

void BM_DriverDss(benchmark::State& state) {
  const lab::LabTest test = dss_test();
  long steps = 0;
  for (auto _ : state) {
    const auto result = lab::run_test(test, {});
    steps += result.steps;
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(steps);
}
BENCHMARK(BM_DriverDss)->Unit(benchmark::kMillisecond);

void BM_DriverDssWithRows(benchmark::State& state) {
  const lab::LabTest test = dss_test();
  long steps = 0;
  double sink = 0.0;
  lab::RunHooks hooks;
  hooks.on_step = [&](const lab::StepRecord& r) { sink += lab::results_row(r)[16]; };
  for (auto _ : state) {
    const auto result = lab::run_test(test, hooks);
    steps += result.steps;
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(steps);
}
BENCHMARK(BM_DriverDssWithRows)->Unit(benchmark::kMillisecond);

}  // namespace
