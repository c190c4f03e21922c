// Sub-stepping near the apex (docs/material.md (M26)): how the cyclic responses of the
// benchmark workloads depend on a cap on k (`max_substeps`), on a pressure floor in the rule
// (`substep_floor_ratio`: |Δσ_trial| ≤ ε_s max(p, floor p_at)) and on ε_s.
//
// Each variant runs the closed-loop workloads of bench_material (reversal at the stress
// amplitude, so a different response gives a different strain history) and is compared with
// the source's plain rule (ε_s = 1e-3, no cap, no floor), the first row. Prints markdown tables.
//
//   build/release/bench/material/substep_study [--quick] [--case N] [--filter TEXT]
//
// The last column repeats the whole-run path difference allowing each row to lag or lead the
// reference by a few increments, which separates a drift from a reversal reached one increment
// earlier or later (an event that shifts the rest of the closed-loop path).
//
// --quick runs the Sf DSS only to |γ| 3 % plus 2 cycles instead of 40 cycles; --case N runs
// only workload N (0 cyclic triaxial DM04, 1 cyclic triaxial Sf, 2 DSS reference, 3 DSS Sf).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>
#include <string>
#include <vector>

#include "material/sanisand_table.hpp"

using namespace liquefy;
using namespace liquefy::material;

namespace {
struct Sample {
  double p, q;
};

/// What a run produced: the liquefaction marker, the end state, a sampled stress path.
struct Run {
  long increments = 0;
  long marker = -1;  ///< increment at which the strain criterion was first reached
  int reversals_at_marker = -1;
  int reversals = 0;
  double p_end = 0, q_end = 0, l_end = 0;
  std::vector<Sample> path;   ///< every kSampleEvery increments
  std::vector<Sample> dense;  ///< every increment (for the phase-tolerant difference)
  double substeps_per_increment = 0;
  long unreliable = 0, cap_hits = 0, failed = 0;
  double cpu_us_per_increment = 0;
  /// Per reversal: its increment, how far the controlled stress was short of the amplitude one
  /// increment before and how far past it at the reversal [Pa]. A row whose error there is
  /// larger than either reverses an increment early or late, which shifts the rest of the path.
  std::vector<long> reversal_increment;
  std::vector<double> short_before, past_at;
  void reversed(long increment, double before, double at, double amplitude) {
    reversal_increment.push_back(increment);
    short_before.push_back(amplitude - before);
    past_at.push_back(at - amplitude);
  }
};

constexpr int kSampleEvery = 50;

Sym3 axisymmetric(double axial, double lateral) {
  return tensor::from_components(lateral, lateral, axial, 0, 0, 0);
}

struct Counter {
  long substeps = 0, unreliable = 0, cap_hits = 0, failed = 0;
  void add(const UpdateInfo& info) {
    substeps += info.substeps;
    unreliable += info.status == Status::unreliable;
    cap_hits += info.substep_cap_hit;
    failed += info.status == Status::failed;
  }
  void into(Run& run, std::clock_t started) const {
    run.substeps_per_increment =
        static_cast<double>(substeps) / static_cast<double>(run.increments);
    run.unreliable = unreliable;
    run.cap_hits = cap_hits;
    run.failed = failed;
    run.cpu_us_per_increment = 1e6 * static_cast<double>(std::clock() - started) / CLOCKS_PER_SEC /
                               static_cast<double>(run.increments);
  }
};

/// Undrained cyclic triaxial (p0 293 kPa, e0 0.808, q_amp 114.2 kPa, 1e-5 axial increments),
/// to |ε_a| = 5 %; marker: |ε_a| = 2.5 %.
Run cyclic_triaxial(const char* preset, bool sf, const IntegrationOptions& options) {
  const SanisandParams params = sanisand_from_table(preset, {}, {.sf = sf});
  SanisandState state = sanisand_initial_state(params, 293e3 * Sym3::Identity(), 0.808);
  Run run;
  Counter counter;
  const std::clock_t started = std::clock();
  double direction = 1.0, axial = 0.0, q_before = 0.0;
  for (long i = 0; i < 400000 && std::abs(axial) < 0.05; ++i) {
    const auto result = update(params, state, direction * axisymmetric(1e-5, -0.5e-5), options);
    counter.add(result.info);
    state = result.state;
    axial += direction * 1e-5;
    ++run.increments;
    const double q = state.stress(2, 2) - state.stress(0, 0);
    run.dense.push_back({tensor::mean(state.stress), q});
    if (i % kSampleEvery == 0) run.path.push_back(run.dense.back());
    if (run.marker < 0 && std::abs(axial) >= 0.025) {
      run.marker = i;
      run.reversals_at_marker = run.reversals;
    }
    if (direction * q >= 114.2e3) {
      run.reversed(i, direction * q_before, direction * q, 114.2e3);
      direction = -direction;
      ++run.reversals;
    }
    q_before = q;
  }
  counter.into(run, started);
  run.p_end = tensor::mean(state.stress);
  run.q_end = state.stress(2, 2) - state.stress(0, 0);
  run.l_end = state.liquefaction_factor;
  return run;
}

/// Undrained cyclic DSS, Ottawa F-65 (σ'v0 102 kPa, σ'h0 51 kPa, e0 0.5836, CSR 0.174,
/// 1e-5 shear increments), 40 cycles or γ 10 %; marker: |γ| = 3 %. `cycles_after` > 0 stops
/// that many cycles after the marker.
Run cyclic_dss(bool sf, const IntegrationOptions& options, int cycles_after) {
  const SanisandParams params = sanisand_from_table("ottawa-f65", {}, {.sf = sf});
  SanisandState state =
      sanisand_initial_state(params, tensor::from_components(51e3, 51e3, 102e3, 0, 0, 0), 0.5836);
  Run run;
  Counter counter;
  const std::clock_t started = std::clock();
  double direction = 1.0, gamma = 0.0, tau_before = 0.0;
  for (long i = 0; run.reversals < 80 && std::abs(gamma) < 0.1 && i < 2000000; ++i) {
    const Sym3 d = tensor::from_components(0, 0, 0, 0, 0, 0.5 * direction * 1e-5);
    const auto result = update(params, state, d, options);
    counter.add(result.info);
    state = result.state;
    gamma += direction * 1e-5;
    ++run.increments;
    run.dense.push_back({tensor::mean(state.stress), state.stress(0, 2)});
    if (i % kSampleEvery == 0) run.path.push_back(run.dense.back());
    if (run.marker < 0 && std::abs(gamma) >= 0.03) {
      run.marker = i;
      run.reversals_at_marker = run.reversals;
    }
    if (direction * state.stress(0, 2) >= 0.174 * 102e3) {
      run.reversed(i, direction * tau_before, direction * state.stress(0, 2), 0.174 * 102e3);
      direction = -direction;
      ++run.reversals;
    }
    tau_before = state.stress(0, 2);
    if (cycles_after > 0 && run.marker >= 0 &&
        run.reversals >= run.reversals_at_marker + 2 * cycles_after)
      break;
  }
  counter.into(run, started);
  run.p_end = tensor::mean(state.stress);
  run.q_end = state.stress(0, 2);
  run.l_end = state.liquefaction_factor;
  return run;
}

/// Largest stress-path difference before `until` (sampled), relative to `scale`.
double path_difference(const Run& a, const Run& b, long until, double scale) {
  double worst = 0.0;
  const std::size_t n =
      std::min({a.path.size(), b.path.size(), static_cast<std::size_t>(until / kSampleEvery + 1)});
  for (std::size_t i = 0; i < n; ++i) {
    worst = std::max({worst, std::abs(a.path[i].p - b.path[i].p) / scale,
                      std::abs(a.path[i].q - b.path[i].q) / scale});
  }
  return worst;
}

/// The path difference when a row may lag or lead the reference by up to `kPhaseSlack`
/// increments: a reversal reached one increment earlier or later (the closed loop reverses at
/// the stress amplitude) shifts the rest of the path by a whole increment's response (≈ 2e-3 p0
/// on the DSS), a discrete event the largest-difference columns cannot tell from a drift.
/// Each sample of `a` is compared with the nearest of the reference's increments within the slack.
constexpr long kPhaseSlack = 8;

double phase_tolerant_difference(const Run& a, const Run& reference, double scale) {
  double worst = 0.0;
  const long n_ref = static_cast<long>(reference.dense.size());
  for (std::size_t k = 0; k < a.path.size(); ++k) {
    const long i = static_cast<long>(k) * kSampleEvery;
    double nearest = std::numeric_limits<double>::infinity();
    for (long j = std::max(0L, i - kPhaseSlack); j <= std::min(n_ref - 1, i + kPhaseSlack); ++j) {
      nearest = std::min(nearest, std::max(std::abs(a.path[k].p - reference.dense[j].p),
                                           std::abs(a.path[k].q - reference.dense[j].q)) /
                                      scale);
    }
    if (std::isfinite(nearest)) worst = std::max(worst, nearest);
  }
  return worst;
}

// Rows name every option they depend on: the library's default (relaxed-direction midpoint
// kernel, ε_s 2e-2, θ 0.3, floor 0.01 p_at) is one of the rows, and the study's reference is the
// cutting plane. The pressure rule alone (no rotation bound, which came later) is the base of every
// row.
IntegrationOptions pressure_rule(PlasticKernel kernel, double substep_tolerance,
                                 double floor_ratio) {
  IntegrationOptions options;
  options.rotation_tolerance = std::numeric_limits<double>::infinity();
  options.kernel = kernel;
  options.substep_tolerance = substep_tolerance;
  options.substep_floor_ratio = floor_ratio;
  return options;
}

IntegrationOptions cutting_plane(double substep_tolerance, double floor_ratio) {
  return pressure_rule(PlasticKernel::cutting_plane, substep_tolerance, floor_ratio);
}

IntegrationOptions with_yield_tolerance(IntegrationOptions options, double yield_tolerance) {
  options.yield_tolerance = yield_tolerance;
  return options;
}

IntegrationOptions with_cap(IntegrationOptions options, int max_substeps) {
  options.max_substeps = max_substeps;
  return options;
}

IntegrationOptions controlled(double tolerance) {
  IntegrationOptions options = cutting_plane(1e-3, 0.03);
  options.substepping = SubsteppingRule::error_controlled;
  options.error_tolerance = tolerance;
  return options;
}

IntegrationOptions midpoint(double substep_tolerance, double floor_ratio = 0.03) {
  return pressure_rule(PlasticKernel::midpoint, substep_tolerance, floor_ratio);
}

IntegrationOptions with_rotation(IntegrationOptions options, double rotation_tolerance) {
  options.rotation_tolerance = rotation_tolerance;
  return options;
}

IntegrationOptions relaxed(double substep_tolerance, double rotation_tolerance) {
  return with_rotation(pressure_rule(PlasticKernel::relaxed_midpoint, substep_tolerance, 0.01),
                       rotation_tolerance);
}

struct Variant {
  std::string label;
  IntegrationOptions options;
};

/// Near-ties of the closed loop: the reference's reversals where the controlled stress came
/// closest to the amplitude (one increment before it, or at it), and where each row first
/// reversed at a different increment. A margin of a few Pa turns an error of a few Pa into a
/// reversal one increment off, worth ≈ 2e-3 p0 on the DSS (docs/material.md, "Reversal
/// transient").
void report_reversals(const std::vector<Variant>& variants, const std::vector<Run>& runs) {
  const Run& reference = runs[0];
  constexpr std::size_t kClosest = 4;
  std::vector<std::size_t> order(reference.reversal_increment.size());
  for (std::size_t j = 0; j < order.size(); ++j) order[j] = j;
  const auto margin = [&](std::size_t j) {
    return std::min(reference.short_before[j], reference.past_at[j]);
  };
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return margin(a) < margin(b); });
  std::printf("\nreference's reversals closest to the amplitude:");
  for (std::size_t k = 0; k < std::min(kClosest, order.size()); ++k) {
    const std::size_t j = order[k];
    std::printf(" #%zu (increment %ld) %s by %.2f Pa;", j, reference.reversal_increment[j],
                reference.short_before[j] < reference.past_at[j] ? "short one increment before"
                                                                 : "past at it",
                margin(j));
  }
  std::printf("\n\n| variant | first reversal at another increment than the reference's |\n");
  std::printf("|---|---|\n");
  for (std::size_t v = 1; v < runs.size(); ++v) {
    const Run& r = runs[v];
    const std::size_t n =
        std::min(r.reversal_increment.size(), reference.reversal_increment.size());
    std::size_t j = 0;
    while (j < n && r.reversal_increment[j] == reference.reversal_increment[j]) ++j;
    if (j < n) {
      std::printf("| %s | #%zu, %+ld increments |\n", variants[v].label.c_str(), j,
                  r.reversal_increment[j] - reference.reversal_increment[j]);
    } else {
      std::printf("| %s | none (%zu reversals) |\n", variants[v].label.c_str(), n);
    }
  }
}

void report(const char* workload, double scale, const std::vector<Variant>& variants,
            const std::vector<Run>& runs, const char* marker_name) {
  const Run& reference = runs[0];
  std::printf("\n### %s\n\n", workload);
  std::printf(
      "| variant | sub-steps/incr | CPU µs/incr | cap hits | unreliable | incr to %s "
      "(half-cycles) | Δ vs plain | path Δ/p0 before it | path Δ/p0 whole run | "
      "increments | end p [kPa] | end q or τ [kPa] | end l | path Δ/p0 whole run, ±%ld "
      "increments of phase |\n",
      marker_name, kPhaseSlack);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t v = 0; v < runs.size(); ++v) {
    const Run& r = runs[v];
    const long until = reference.marker >= 0 ? reference.marker : reference.increments;
    const double marker_change = (r.marker >= 0 && reference.marker > 0)
                                     ? static_cast<double>(r.marker - reference.marker) /
                                           static_cast<double>(reference.marker)
                                     : std::nan("");
    std::printf(
        "| %s | %.1f | %.2f | %ld | %ld | %ld (%d) | %+.2f %% | %.2e | %.2e | %ld | %.3f | "
        "%.3f | %.4f | %.2e |\n",
        variants[v].label.c_str(), r.substeps_per_increment, r.cpu_us_per_increment, r.cap_hits,
        r.unreliable, r.marker, r.reversals_at_marker, 100.0 * marker_change,
        path_difference(r, reference, until, scale),
        path_difference(r, reference, reference.increments, scale), r.increments, r.p_end / 1e3,
        r.q_end / 1e3, r.l_end, phase_tolerant_difference(r, reference, scale));
  }
  report_reversals(variants, runs);
  std::fflush(stdout);
}
}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  int only = -1;  // --case N runs only the N-th workload (0..3)
  // --filter TEXT (repeatable) runs the reference (first) row and the rows whose label
  // contains one of the TEXTs.
  std::vector<std::string> filters;
  // --accurate-reference compares every row with the ε_s = 1e-4 row instead of the plain rule.
  bool accurate_reference = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) quick = true;
    if (std::strcmp(argv[i], "--case") == 0 && i + 1 < argc) only = std::atoi(argv[++i]);
    if (std::strcmp(argv[i], "--filter") == 0 && i + 1 < argc) filters.emplace_back(argv[++i]);
    if (std::strcmp(argv[i], "--accurate-reference") == 0) accurate_reference = true;
  }
  // Every variant but the floors sets the floor to 0: the reference is the source's plain rule.
  std::vector<Variant> variants = {
      {"plain rule (ε_s 1e-3, no floor)", cutting_plane(1e-3, 0.0)},
      {"ε_s 1e-4", cutting_plane(1e-4, 0.0)},
      // Not a sub-stepping change: shows how far a 1e-10 perturbation alone carries the path.
      {"plain, ε_f 1e-10 (noise floor)", with_yield_tolerance(cutting_plane(1e-3, 0.0), 1e-10)},
      {"ε_s 3e-3", cutting_plane(3e-3, 0.0)},
      {"ε_s 1e-2", cutting_plane(1e-2, 0.0)},
      {"cap k ≤ 16", with_cap(cutting_plane(1e-3, 0.0), 16)},
      {"cap k ≤ 32", with_cap(cutting_plane(1e-3, 0.0), 32)},
      {"cap k ≤ 64", with_cap(cutting_plane(1e-3, 0.0), 64)},
      {"cap k ≤ 128", with_cap(cutting_plane(1e-3, 0.0), 128)},
      {"floor 0.01 p_at", cutting_plane(1e-3, 0.01)},
      {"floor 0.03 p_at (former default)", cutting_plane(1e-3, 0.03)},
      {"floor 0.1 p_at", cutting_plane(1e-3, 0.1)},
      // Step doubling (floor 0.03 p_at as the error's absolute scale, as in the default).
      {"error-controlled tol 1e-4", controlled(1e-4)},
      {"error-controlled tol 1e-5", controlled(1e-5)},
      {"error-controlled tol 1e-6", controlled(1e-6)},
      {"error-controlled tol 3e-7", controlled(3e-7)},
      {"error-controlled tol 1e-7 (option default)", controlled(1e-7)},
      // Midpoint kernel (floor 0.03 p_at as the default); its ε_s 1e-4 row checks that both
      // kernels converge to the same limit.
      {"midpoint ε_s 1e-4", midpoint(1e-4)},
      {"midpoint ε_s 1e-3", midpoint(1e-3)},
      {"midpoint ε_s 3e-3", midpoint(3e-3)},
      // Same absolute tolerance below the floor as the default (ε_s p_floor = 3 Pa).
      {"midpoint ε_s 3e-3, floor 0.01 p_at (previous default)", midpoint(3e-3, 0.01)},
      {"midpoint ε_s 5e-3", midpoint(5e-3)},
      {"midpoint ε_s 7e-3", midpoint(7e-3)},
      {"midpoint ε_s 1e-2", midpoint(1e-2)},
      {"midpoint ε_s 2e-2", midpoint(2e-2)},
      {"midpoint ε_s 5e-2", midpoint(5e-2)},
      // The default's floor at larger ε_s (the DSS reference reaches p ≈ 5 kPa, where the floor
      // 0.03 p_at sets the rule's absolute tolerance).
      {"midpoint ε_s 5e-3, floor 0.01 p_at", midpoint(5e-3, 0.01)},
      {"midpoint ε_s 7e-3, floor 0.01 p_at", midpoint(7e-3, 0.01)},
      {"midpoint ε_s 1e-2, floor 0.01 p_at", midpoint(1e-2, 0.01)},
      {"midpoint ε_s 2e-2, floor 0.01 p_at", midpoint(2e-2, 0.01)},
      {"midpoint ε_s 5e-2, floor 0.01, θ 0.3", with_rotation(midpoint(5e-2, 0.01), 0.3)},
      {"midpoint ε_s 5e-2, floor 0.01, θ 0.2", with_rotation(midpoint(5e-2, 0.01), 0.2)},
      {"midpoint ε_s 5e-2, floor 0.01, θ 0.1", with_rotation(midpoint(5e-2, 0.01), 0.1)},
      {"midpoint ε_s 5e-2, floor 0.01, θ 0.05", with_rotation(midpoint(5e-2, 0.01), 0.05)},
      {"midpoint ε_s 5e-2, floor 0.01, θ 0.04", with_rotation(midpoint(5e-2, 0.01), 0.04)},
      {"midpoint ε_s 1e-2, floor 0.01, θ 0.04 (midpoint default)",
       with_rotation(midpoint(1e-2, 0.01), 0.04)},
      {"midpoint ε_s 2e-2, floor 0.01, θ 0.04", with_rotation(midpoint(2e-2, 0.01), 0.04)},
      {"midpoint ε_s 5e-2, floor 0.01, θ 0.03", with_rotation(midpoint(5e-2, 0.01), 0.03)},
      {"midpoint ε_s 5e-2, floor 0.01, θ 0.02", with_rotation(midpoint(5e-2, 0.01), 0.02)},
      {"midpoint ε_s 1e-2, floor 0.01, θ 0.03", with_rotation(midpoint(1e-2, 0.01), 0.03)},
      {"midpoint ε_s 2e-2, floor 0.015, θ 0.04", with_rotation(midpoint(2e-2, 0.015), 0.04)},
      {"midpoint ε_s 2e-2, floor 0.02, θ 0.04", with_rotation(midpoint(2e-2, 0.02), 0.04)},
      {"midpoint ε_s 5e-2, floor 0.03, θ 0.04", with_rotation(midpoint(5e-2, 0.03), 0.04)},
      {"midpoint ε_s 5e-2, floor 0.02, θ 0.04", with_rotation(midpoint(5e-2, 0.02), 0.04)},
      {"midpoint ε_s 5e-2, floor 0.05, θ 0.04", with_rotation(midpoint(5e-2, 0.05), 0.04)},
      {"midpoint ε_s 2e-3, floor 0.01", midpoint(2e-3, 0.01)},
      {"midpoint ε_s 1.5e-3, floor 0.01", midpoint(1.5e-3, 0.01)},
      // Relaxed-direction midpoint kernel (floor 0.01 p_at).
      {"relaxed ε_s 1e-2, θ 0.04", relaxed(1e-2, 0.04)},
      {"relaxed ε_s 1e-2, θ 0.2", relaxed(1e-2, 0.2)},
      {"relaxed ε_s 1e-2, θ 0.3", relaxed(1e-2, 0.3)},
      {"relaxed ε_s 2e-2, θ 0.2", relaxed(2e-2, 0.2)},
      {"relaxed ε_s 2e-2, θ 0.3 (default)", relaxed(2e-2, 0.3)},
      {"relaxed ε_s 3e-2, θ 0.3", relaxed(3e-2, 0.3)},
      {"relaxed ε_s 5e-2, θ 0.3", relaxed(5e-2, 0.3)},
  };
  if (accurate_reference) {
    std::swap(variants[0], variants[1]);
    std::printf("# --accurate-reference: first row is ε_s 1e-4; read \"plain\" as that row\n");
  }
  if (!filters.empty()) {
    std::vector<Variant> kept = {variants.front()};
    for (std::size_t v = 1; v < variants.size(); ++v) {
      for (const std::string& text : filters) {
        if (variants[v].label.find(text) != std::string::npos) {
          kept.push_back(variants[v]);
          break;
        }
      }
    }
    variants = kept;
  }

  std::printf(
      "# sub-stepping study (marker: first increment at the strain criterion; Δ relative "
      "to the plain rule; path Δ = max |Δp|, |Δq| over samples before the plain rule's marker / "
      "p0)\n");
  struct Case {
    const char* name;
    double scale;
    const char* marker;
    Run (*run)(const IntegrationOptions&, bool);
  };
  const Case cases[] = {
      {"cyclic triaxial, Toyoura DM04 (reference model)", 293e3, "\\|ε_a\\| 2.5 %",
       [](const IntegrationOptions& o, bool) { return cyclic_triaxial("toyoura-dm04", false, o); }},
      {"cyclic triaxial, Toyoura Sf", 293e3, "\\|ε_a\\| 2.5 %",
       [](const IntegrationOptions& o, bool) { return cyclic_triaxial("toyoura", true, o); }},
      {"cyclic DSS, Ottawa F-65 reference", 102e3, "\\|γ\\| 3 %",
       [](const IntegrationOptions& o, bool) { return cyclic_dss(false, o, 0); }},
      {"cyclic DSS, Ottawa F-65 Sf", 102e3, "\\|γ\\| 3 %",
       [](const IntegrationOptions& o, bool q) { return cyclic_dss(true, o, q ? 2 : 0); }},
  };
  for (int index = 0; index < 4; ++index) {
    if (only >= 0 && index != only) continue;
    const Case& c = cases[index];
    std::vector<Run> runs;
    for (const Variant& v : variants) {
      runs.push_back(c.run(v.options, quick));
      // Only the reference's every-increment path is read (17 MB per 40-cycle Sf DSS run).
      if (runs.size() > 1) std::vector<Sample>().swap(runs.back().dense);
    }
    report(c.name, c.scale, variants, runs, c.marker);
  }
  return 0;
}
