// µs per strain increment of the SANISAND update on seven workloads (workloads.hpp). Each
// workload's strain-increment history is recorded once by a small driver (drained: lateral
// stress held by Newton on the tangent; undrained: constant volume; cyclic: reversal at the
// stress amplitude) with options written out (kCuttingPlane), then the timed loop replays it:
// one update per increment, from the initial state, under each row's option set.
// Counters: us_per_increment = CPU time of the replay / increments (the mean); median_us and
// p90_us = quantiles of the per-increment wall time from a second pass with a steady clock
// around each update (clock_us = the clock's own median cost, included in them).
//
//   build/release/bench/material/bench_material --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true       (one command line)

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "material/sanisand_table.hpp"
#include "workloads.hpp"

using namespace liquefy;
using namespace liquefy::material;
using namespace liquefy::material::bench;

namespace {
/// Median of the per-increment cost: a separate, untimed-by-the-framework pass that reads a
/// steady clock around every update (the mean above has no clock in the loop). The clock's own
/// cost (median of back-to-back reads) is reported next to it and not subtracted.
struct PerIncrement {
  double median_us = 0.0;
  double p90_us = 0.0;
  double clock_overhead_us = 0.0;
};

PerIncrement per_increment_cost(const Workload& w, const IntegrationOptions& options) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> cost(w.increments.size());
  SanisandState state = w.start;
  for (std::size_t i = 0; i < w.increments.size(); ++i) {
    const auto t0 = Clock::now();
    const auto r = update(w.params, state, w.increments[i], options);
    const auto t1 = Clock::now();
    state = r.state;
    cost[i] = std::chrono::duration<double, std::micro>(t1 - t0).count();
  }
  benchmark::DoNotOptimize(state);
  std::vector<double> overhead(10000);
  for (double& o : overhead) {
    const auto t0 = Clock::now();
    const auto t1 = Clock::now();
    o = std::chrono::duration<double, std::micro>(t1 - t0).count();
  }
  auto quantile = [](std::vector<double>& v, double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<std::size_t>(k)];
  };
  return {quantile(cost, 0.5), quantile(cost, 0.9), quantile(overhead, 0.5)};
}

void replay(benchmark::State& bench, const Workload& w, const IntegrationOptions& options) {
  long long substeps = 0, iterations = 0;
  for (auto _ : bench) {
    SanisandState state = w.start;
    substeps = 0;
    iterations = 0;
    for (const Sym3& d : w.increments) {
      const auto r = update(w.params, state, d, options);
      state = r.state;
      substeps += r.info.substeps;
      iterations += r.info.iterations;
    }
    benchmark::DoNotOptimize(state);
  }
  const auto n = static_cast<double>(w.increments.size());
  bench.counters["us_per_increment"] = benchmark::Counter(
      n * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  bench.counters["increments"] = n;
  bench.counters["substeps_per_increment"] = static_cast<double>(substeps) / n;
  bench.counters["iterations_per_substep"] =
      static_cast<double>(iterations) / static_cast<double>(substeps);
  const PerIncrement cost = per_increment_cost(w, options);
  bench.counters["median_us"] = cost.median_us;
  bench.counters["p90_us"] = cost.p90_us;
  bench.counters["clock_us"] = cost.clock_overhead_us;
}

// The error-controlled option (step doubling) at its default tolerance 1e-7, with the cutting
// plane.
const IntegrationOptions kErrorControlled{.substep_tolerance = 1e-3,
                                          .yield_tolerance = 1e-9,
                                          .substep_floor_ratio = 0.03,
                                          .rotation_tolerance = kNoRotationBound,
                                          .substepping = SubsteppingRule::error_controlled,
                                          .error_tolerance = 1e-7,
                                          .kernel = PlasticKernel::cutting_plane};
// The midpoint kernel at the rule its explicit n needs (ε_s 1e-2, θ 0.04, floor 0.01 p_at).
const IntegrationOptions kMidpoint{.substep_tolerance = 1e-2,
                                   .yield_tolerance = 1e-9,
                                   .substep_floor_ratio = 0.01,
                                   .rotation_tolerance = 0.04,
                                   .kernel = PlasticKernel::midpoint};

// One row per workload and option set, named <workload>_<suffix>. `only` limits a set to the
// workloads whose names it lists (empty: all).
struct RowSet {
  const char* suffix;
  IntegrationOptions options;
  std::vector<std::string> only;
};
const RowSet kRowSets[] = {
    // The library's default IntegrationOptions{} (relaxed-direction midpoint kernel): what a lab
    // or continuum run that sets no [integration] key gets.
    {"_Default", IntegrationOptions{}, {}},
    {"_Midpoint", kMidpoint, {}},
    // The cutting plane at the source's ε_s 1e-3 (the options the histories are recorded with).
    {"_CuttingPlane", kCuttingPlane, {}},
    // The 40-cycle Sf DSS is left out: at ≈ 20 times the pressure rule's sub-steps one
    // repetition would take minutes.
    {"_ErrorControlled",
     kErrorControlled,
     {"DrainedTriaxial_ToyouraDM04", "UndrainedTriaxial_ToyouraDM04", "UndrainedTriaxial_ToyouraSf",
      "CyclicTriaxial_ToyouraDM04", "CyclicTriaxial_ToyouraSf", "CyclicDSS_OttawaReference"}},
};

[[maybe_unused]] const bool kRegistered = [] {
  for (const RowSet& set : kRowSets) {
    for (const NamedWorkload& workload : benchmark_workloads()) {
      if (!set.only.empty() &&
          std::find(set.only.begin(), set.only.end(), workload.name) == set.only.end())
        continue;
      const IntegrationOptions options = set.options;
      const auto history = workload.history;
      benchmark::RegisterBenchmark(
          (std::string(workload.name) + set.suffix).c_str(),
          [options, history](benchmark::State& bench) { replay(bench, history(), options); })
          ->Unit(benchmark::kMillisecond);
    }
  }
  return true;
}();
}  // namespace
