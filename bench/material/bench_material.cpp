// µs per strain increment of the SANISAND update on the four workloads of issue 3.
// Each workload's strain-increment history is recorded once by a small driver (drained:
// lateral stress held by Newton on the tangent; undrained: constant volume; cyclic: reversal
// at the stress amplitude), then the timed loop replays it: one update per increment, from
// the initial state, with the cutting plane at ε_s = 1e-3, floor 0.03 p_at, ε_f = 1e-9 set
// explicitly (kCuttingPlane: the numbers must not move when the defaults do).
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

using namespace liquefy;
using namespace liquefy::material;

namespace {
struct Workload {
  SanisandParams params;
  SanisandState start;
  std::vector<Sym3> increments;
};

/// The options every history is recorded with and the plain rows replay with: written out so
/// that a change of the IntegrationOptions defaults does not change what is measured.
const IntegrationOptions kCuttingPlane{.substep_tolerance = 1e-3,
                                       .yield_tolerance = 1e-9,
                                       .substep_floor_ratio = 0.03,
                                       .kernel = PlasticKernel::cutting_plane};

IntegrationOptions with_tangent(IntegrationOptions options) {
  options.tangent = TangentKind::elastoplastic;
  return options;
}

Sym3 axisymmetric(double axial, double lateral) {
  return tensor::from_components(lateral, lateral, axial, 0, 0, 0);
}

/// Drained triaxial compression: axial steps, σ_xx held at its initial value.
Workload drained_triaxial(const char* preset, double p0, double e0, double d_axial,
                          double final_axial) {
  Workload w{sanisand_from_table(preset, {}, {.sf = false}), {}, {}};
  w.start = sanisand_initial_state(w.params, p0 * Sym3::Identity(), e0);
  SanisandState state = w.start;
  const IntegrationOptions options = with_tangent(kCuttingPlane);
  for (double axial = 0; axial < final_axial; axial += d_axial) {
    double lateral = -0.3 * d_axial;
    UpdateResult<SanisandState> r;
    for (int it = 0; it < 20; ++it) {
      r = update(w.params, state, axisymmetric(d_axial, lateral), options);
      const double residual = r.state.stress(0, 0) - p0;
      if (std::abs(residual) < 1e-7 * p0) break;
      lateral -= residual / (r.tangent(0, 0) + r.tangent(0, 1));
    }
    w.increments.push_back(axisymmetric(d_axial, lateral));
    state = r.state;
  }
  return w;
}

Workload undrained_triaxial(const char* preset, bool sf, double p0, double e0, double d_axial,
                            double final_axial) {
  Workload w{sanisand_from_table(preset, {}, {.sf = sf}), {}, {}};
  w.start = sanisand_initial_state(w.params, p0 * Sym3::Identity(), e0);
  const auto steps = static_cast<int>(std::lround(final_axial / d_axial));
  w.increments.assign(static_cast<std::size_t>(steps), axisymmetric(d_axial, -0.5 * d_axial));
  return w;
}

/// Undrained cyclic triaxial: reverse the axial strain rate whenever |q| reaches q_amp;
/// stops at `max_increments` or |ε_a| = 5 %.
Workload cyclic_triaxial(const char* preset, bool sf, double p0, double e0, double q_amp,
                         double d_axial, int max_increments) {
  Workload w{sanisand_from_table(preset, {}, {.sf = sf}), {}, {}};
  w.start = sanisand_initial_state(w.params, p0 * Sym3::Identity(), e0);
  SanisandState state = w.start;
  double direction = 1.0, axial = 0.0;
  for (int i = 0; i < max_increments && std::abs(axial) < 0.05; ++i) {
    const Sym3 d = direction * axisymmetric(d_axial, -0.5 * d_axial);
    state = update(w.params, state, d, kCuttingPlane).state;
    axial += direction * d_axial;
    w.increments.push_back(d);
    const double q = state.stress(2, 2) - state.stress(0, 0);
    if (direction * q >= q_amp) direction = -direction;
  }
  return w;
}

/// Undrained cyclic direct simple shear (constant volume, shear γ_xz), reversal at
/// |τ| = CSR σ'v0, for `cycles` cycles or γ = 10 %.
Workload cyclic_dss(const char* preset, bool sf, double csr, int cycles, double d_gamma) {
  Workload w{sanisand_from_table(preset, {}, {.sf = sf}), {}, {}};
  const double sigma_v = 102e3, sigma_h = 51e3;
  w.start = sanisand_initial_state(
      w.params, tensor::from_components(sigma_h, sigma_h, sigma_v, 0, 0, 0), 0.5836);
  SanisandState state = w.start;
  double direction = 1.0, gamma = 0.0;
  int reversals = 0;
  while (reversals < 2 * cycles && std::abs(gamma) < 0.1 && w.increments.size() < 2000000) {
    const Sym3 d = tensor::from_components(0, 0, 0, 0, 0, 0.5 * direction * d_gamma);
    state = update(w.params, state, d, kCuttingPlane).state;
    gamma += direction * d_gamma;
    w.increments.push_back(d);
    if (direction * state.stress(0, 2) >= csr * sigma_v) {
      direction = -direction;
      ++reversals;
    }
  }
  return w;
}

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

void replay(benchmark::State& bench, const Workload& w,
            const IntegrationOptions& options = kCuttingPlane) {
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

// The workloads of issue 3. Each history is recorded once, on first use, and shared by
// every row set below.
struct NamedWorkload {
  const char* name;
  const Workload& (*history)();
};
template <class Record>
const Workload& once(Record record) {
  static const Workload workload = record();
  return workload;
}
#define LIQUEFY_HISTORY(...) []() -> const Workload& { return once([] { return __VA_ARGS__; }); }
const NamedWorkload kWorkloads[] = {
    // Toyoura DM04, e0 0.833, p0 100 kPa, 1e-5 axial increments to 25 %.
    {"DrainedTriaxial_ToyouraDM04",
     LIQUEFY_HISTORY(drained_triaxial("toyoura-dm04", 100e3, 0.833, 1e-5, 0.25))},
    {"UndrainedTriaxial_ToyouraDM04",
     LIQUEFY_HISTORY(undrained_triaxial("toyoura-dm04", false, 100e3, 0.833, 1e-5, 0.25))},
    {"UndrainedTriaxial_ToyouraSf",
     LIQUEFY_HISTORY(undrained_triaxial("toyoura", true, 100e3, 0.833, 1e-5, 0.25))},
    // p0 293 kPa, e0 0.808, q_amp 114.2 kPa.
    {"CyclicTriaxial_ToyouraDM04",
     LIQUEFY_HISTORY(cyclic_triaxial("toyoura-dm04", false, 293e3, 0.808, 114.2e3, 1e-5, 400000))},
    {"CyclicTriaxial_ToyouraSf",
     LIQUEFY_HISTORY(cyclic_triaxial("toyoura", true, 293e3, 0.808, 114.2e3, 1e-5, 400000))},
    // Ottawa F-65, σ'v0 102 kPa, e0 0.5836, CSR 0.174, 40 cycles.
    {"CyclicDSS_OttawaReference",
     LIQUEFY_HISTORY(cyclic_dss("ottawa-f65", false, 0.174, 40, 1e-5))},
    {"CyclicDSS_OttawaSf", LIQUEFY_HISTORY(cyclic_dss("ottawa-f65", true, 0.174, 40, 1e-5))},
};
#undef LIQUEFY_HISTORY

// ε_s = 1e-2 (drained-curve error 1e-3 instead of 5e-5 against ε_s = 1e-4, see
// docs/material.md): the cost is dominated by the number of sub-increments.
const IntegrationOptions kLoose{.substep_tolerance = 1e-2,
                                .yield_tolerance = 1e-9,
                                .substep_floor_ratio = 0.03,
                                .kernel = PlasticKernel::cutting_plane};
// The error-controlled (step-doubling) option at its default tolerance 1e-7, the loosest that
// is as accurate as the pressure rule on all the cyclic workloads (docs/material.md,
// "Error-controlled sub-stepping").
const IntegrationOptions kErrorControlled{.substep_tolerance = 1e-3,
                                          .yield_tolerance = 1e-9,
                                          .substep_floor_ratio = 0.03,
                                          .substepping = SubsteppingRule::error_controlled,
                                          .error_tolerance = 1e-7,
                                          .kernel = PlasticKernel::cutting_plane};
// The midpoint kernel at ε_s = 3e-3 (docs/material.md, "Midpoint kernel"), floor 0.03 p_at:
// the loosest ε_s at which it is at least as accurate as the former default on all four cyclic
// workloads of substep_study.
const IntegrationOptions kMidpoint{.substep_tolerance = 3e-3,
                                   .yield_tolerance = 1e-9,
                                   .substep_floor_ratio = 0.03,
                                   .kernel = PlasticKernel::midpoint};
// The midpoint kernel at ε_s = 7e-3: within the accuracy bar on the cyclic triaxials and the Sf
// DSS; on the reference DSS one reversal comes one increment early, as under the former default
// (path difference 2.15e-3 p0 against 2.12e-3), and the drained curve is 6.8e-5 off ε_s = 1e-4
// (former default 5.4e-5; docs/material.md).
const IntegrationOptions kMidpointLoose{.substep_tolerance = 7e-3,
                                        .yield_tolerance = 1e-9,
                                        .substep_floor_ratio = 0.03,
                                        .kernel = PlasticKernel::midpoint};

// One row per workload and option set, named <workload><suffix>. `only` limits a set to the
// workloads whose names it lists (empty: all).
struct RowSet {
  const char* suffix;
  IntegrationOptions options;
  std::vector<std::string> only;
};
const RowSet kRowSets[] = {
    {"", kCuttingPlane, {}},
    {"_eps_s_1e2", kLoose, {"DrainedTriaxial_ToyouraDM04", "CyclicTriaxial_ToyouraDM04"}},
    // The 40-cycle Sf DSS is left out: at ≈ 20 times the pressure rule's sub-steps one
    // repetition would take minutes.
    {"_ErrorControlled",
     kErrorControlled,
     {"DrainedTriaxial_ToyouraDM04", "UndrainedTriaxial_ToyouraDM04", "UndrainedTriaxial_ToyouraSf",
      "CyclicTriaxial_ToyouraDM04", "CyclicTriaxial_ToyouraSf", "CyclicDSS_OttawaReference"}},
    {"_Midpoint", kMidpoint, {}},
    {"_Midpoint7e3", kMidpointLoose, {}},
    // The library's default IntegrationOptions{} (midpoint kernel, ε_s = 3e-3, floor 0.01 p_at
    // since 13 Dec 2026; docs/material.md "Why the default changed"): what a lab or continuum
    // run that sets no [integration] key gets.
    {"_Default", IntegrationOptions{}, {}},
};

[[maybe_unused]] const bool kRegistered = [] {
  for (const RowSet& set : kRowSets) {
    for (const NamedWorkload& workload : kWorkloads) {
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
