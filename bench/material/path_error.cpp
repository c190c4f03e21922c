// Open-loop path error: each cyclic workload's *recorded* strain-increment history (workloads.hpp)
// is replayed with an option set and with an accurate reference, and the stress and back-stress
// paths are compared increment by increment. The closed-loop bar of substep_study reverses at
// the stress amplitude, so a ≈ 1 Pa error can move a reversal by one increment and shift the
// rest of the path (docs/material.md, "Reversal transient and the near-ties of the closed
// loop"): it tells whether a row is within the bar, not how far. Here the increments are the
// same for every row, there is no event to flip, and the difference is the integration error
// alone, so it ranks option sets.
//
//   build/rel/bench/material/path_error [--case N] [--filter TEXT]... [--to-strain-criterion]
//                                       [--midpoint-reference]
//
// --case N replays only workload N (0 cyclic triaxial DM04, 1 cyclic triaxial Sf, 2 DSS
// reference, 3 DSS Sf: substep_study's numbering); --filter TEXT (repeatable) keeps the rows
// whose label contains one of the TEXTs (the reference always runs); --to-strain-criterion
// compares the Sf DSS up to |γ| 3 % rather than up to liquefaction (see main);
// --midpoint-reference compares with the midpoint kernel at ε_s 1e-4 (floor 0, no rotation
// bound) instead of the cutting plane, whose own first-order error is as large as the best rows'
// (the check row). Prints markdown tables; increments are counted from 0, as substep_study's
// markers.
//
// |Δσ| is the Frobenius norm of the stress tensor difference (a shear component counts twice,
// as in the tensor), over p0 = the mean stress of the history's start state (68 kPa on the DSS,
// not substep_study's σ'v0 102 kPa); |Δα| the Frobenius norm of the back-stress difference.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "workloads.hpp"

using namespace liquefy;
using namespace liquefy::material;
using namespace liquefy::material::bench;

namespace {

struct Row {
  std::string label;
  IntegrationOptions options;
};

/// The reference's path: every increment's stress, back-stress and status.
struct Path {
  std::vector<Sym3> stress, alpha;
  std::vector<UpdateInfo> info;
  void truncate(std::size_t n) {
    stress.resize(n);
    alpha.resize(n);
    info.resize(n);
  }
};

struct Error {
  long substeps = 0, not_ok = 0, failed = 0;
  double max_stress = 0.0;  ///< max |Δσ| / p0
  long max_at = -1;         ///< increment (0-based) of max_stress
  double sum_sq = 0.0;      ///< Σ (|Δσ| / p0)²
  double max_alpha = 0.0;   ///< max |Δα|
};

void count(const UpdateInfo& info, long& substeps, long& not_ok, long& failed) {
  substeps += info.substeps;
  not_ok += info.status != Status::ok;
  failed += info.status == Status::failed;
}

Path reference_path(const Workload& w, std::size_t n, const IntegrationOptions& options) {
  Path path;
  path.stress.reserve(n);
  path.alpha.reserve(n);
  path.info.reserve(n);
  SanisandState state = w.start;
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = update(w.params, state, w.increments[i], options);
    // A failed update returns its start state: the replay goes on from it, as a solver would
    // that does not stop at the first failure, and the count says how often it happened.
    state = r.state;
    path.stress.push_back(state.stress);
    path.alpha.push_back(state.alpha);
    path.info.push_back(r.info);
  }
  return path;
}

Error replay(const Workload& w, const Path& reference, const IntegrationOptions& options,
             double p0) {
  Error e;
  SanisandState state = w.start;
  for (std::size_t i = 0; i < reference.stress.size(); ++i) {
    const auto r = update(w.params, state, w.increments[i], options);
    count(r.info, e.substeps, e.not_ok, e.failed);
    state = r.state;
    const double d = (state.stress - reference.stress[i]).norm() / p0;
    // A non-finite difference is the worst there is (comparisons with NaN are false).
    if (!(d <= e.max_stress)) {
      e.max_stress = std::isfinite(d) ? d : std::numeric_limits<double>::infinity();
      e.max_at = static_cast<long>(i);
    }
    e.sum_sq += d * d;
    const double da = (state.alpha - reference.alpha[i]).norm();
    if (!(da <= e.max_alpha))
      e.max_alpha = std::isfinite(da) ? da : std::numeric_limits<double>::infinity();
  }
  return e;
}

/// First increment at which the recorded history has reached |γ| = `limit` (the DSS's
/// closed-loop strain criterion; γ = 2 ε_xz), or the history's length.
std::size_t strain_criterion(const Workload& w, double limit) {
  double gamma = 0.0;
  for (std::size_t i = 0; i < w.increments.size(); ++i) {
    gamma += 2.0 * w.increments[i](0, 2);
    if (std::abs(gamma) >= limit) return i;
  }
  return w.increments.size();
}

/// First increment at which the reference's p is below `ratio` p0, or the path's length.
std::size_t pressure_criterion(const Path& path, double p0, double ratio) {
  for (std::size_t i = 0; i < path.stress.size(); ++i) {
    if (tensor::mean(path.stress[i]) < ratio * p0) return i;
  }
  return path.stress.size();
}

IntegrationOptions midpoint(double substep_tolerance, double rotation_tolerance) {
  IntegrationOptions options;  // floor 0.01 p_at, ε_f 1e-9 as the default
  options.kernel = PlasticKernel::midpoint;
  options.substep_tolerance = substep_tolerance;
  options.rotation_tolerance = rotation_tolerance;
  return options;
}

IntegrationOptions relaxed(double substep_tolerance, double rotation_tolerance) {
  IntegrationOptions options = midpoint(substep_tolerance, rotation_tolerance);
  options.kernel = PlasticKernel::relaxed_midpoint;
  return options;
}

}  // namespace

int main(int argc, char** argv) {
  int only = -1;
  std::vector<std::string> filters;
  bool to_strain_criterion = false;
  bool midpoint_reference = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--to-strain-criterion") == 0) {
      to_strain_criterion = true;
    } else if (std::strcmp(argv[i], "--midpoint-reference") == 0) {
      midpoint_reference = true;
    } else if (std::strcmp(argv[i], "--case") == 0 && i + 1 < argc) {
      only = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--filter") == 0 && i + 1 < argc) {
      filters.emplace_back(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--case N] [--filter TEXT]... [--to-strain-criterion] "
                   "[--midpoint-reference]\n",
                   argv[0]);
      return 1;
    }
  }

  // substep_study's accurate reference row, written out.
  IntegrationOptions reference = kCuttingPlane;
  reference.substep_tolerance = 1e-4;
  reference.substep_floor_ratio = 0.0;
  reference.rotation_tolerance = kNoRotationBound;
  IntegrationOptions converged = midpoint(1e-4, kNoRotationBound);
  converged.substep_floor_ratio = 0.0;
  const char* reference_label = "reference: cutting plane ε_s 1e-4, floor 0, no rotation bound";

  // Each label names the options it depends on, so it stays true when the defaults move; the
  // default's row is IntegrationOptions{} itself, and its label says what that was when written.
  const std::vector<Row> all_rows = {
      {"spec rule: cutting plane ε_s 1e-3, floor 0.03 (former default)", kCuttingPlane},
      {"default: relaxed midpoint ε_s 2e-2, θ 0.3, floor 0.01", IntegrationOptions{}},
      {"relaxed midpoint ε_s 1e-2, θ 0.3", relaxed(1e-2, 0.3)},
      {"relaxed midpoint ε_s 2e-2, θ 0.2", relaxed(2e-2, 0.2)},
      {"relaxed midpoint ε_s 5e-2, θ 0.3", relaxed(5e-2, 0.3)},
      {"relaxed midpoint ε_s 1e-2, θ 0.04", relaxed(1e-2, 0.04)},
      {"midpoint ε_s 1e-2, θ 0.04 (midpoint default)", midpoint(1e-2, 0.04)},
      {"midpoint ε_s 1e-2, θ 0.05", midpoint(1e-2, 0.05)},
      {"midpoint ε_s 1e-2, θ 0.06", midpoint(1e-2, 0.06)},
      {"midpoint ε_s 1e-2, θ 0.08", midpoint(1e-2, 0.08)},
      {"midpoint ε_s 1e-2, θ 0.1", midpoint(1e-2, 0.1)},
      {"midpoint ε_s 1e-2, θ 0.2", midpoint(1e-2, 0.2)},
      {"midpoint ε_s 1e-2, θ 0.3", midpoint(1e-2, 0.3)},
      {"midpoint ε_s 5e-2, θ 0.06", midpoint(5e-2, 0.06)},
      {"midpoint ε_s 5e-2, θ 0.1", midpoint(5e-2, 0.1)},
      {"midpoint ε_s 3e-3, no rotation bound (default before the rotation bound)",
       midpoint(3e-3, kNoRotationBound)},
      // Not an option set to rank: how far the reference itself is from a converged path. The
      // cutting plane is first order, so at ε_s 1e-4 it is still ≈ 1e-5 p0 off on the cyclic
      // triaxial, as far as the best rows are from it; the midpoint kernel at ε_s 1e-4 agrees
      // with itself at 3e-5 (checked once when written, docs/material.md).
      {"check: midpoint ε_s 1e-4, floor 0, no rotation bound", converged},
  };
  std::vector<Row> rows;
  for (Row row : all_rows) {
    // --midpoint-reference: the check row and the reference trade places.
    if (midpoint_reference && row.label.starts_with("check:")) {
      row = {"check: cutting plane ε_s 1e-4, floor 0 (substep_study's accurate reference)",
             reference};
    }
    bool keep = filters.empty();
    for (const std::string& text : filters)
      keep = keep || row.label.find(text) != std::string::npos;
    if (keep) rows.push_back(row);
  }
  if (midpoint_reference) {
    reference = converged;
    reference_label = "reference: midpoint ε_s 1e-4, floor 0, no rotation bound";
  }

  struct Case {
    std::size_t workload;  ///< index in benchmark_workloads()
    const char* title;
    bool stop_at_liquefaction;
  };
  const Case cases[] = {
      {3, "cyclic triaxial, Toyoura DM04 (reference model)", false},
      {4, "cyclic triaxial, Toyoura Sf", false},
      {5, "cyclic DSS, Ottawa F-65 reference", false},
      {6, "cyclic DSS, Ottawa F-65 Sf", true},
  };

  std::printf(
      "# open-loop path error against the %s, ε_f 1e-9 (same recorded strain increments for "
      "every row; |Δσ|/p0 and |Δα| at the same increment)\n",
      reference_label + std::strlen("reference: "));
  const auto workloads = benchmark_workloads();
  for (int index = 0; index < 4; ++index) {
    if (only >= 0 && index != only) continue;
    const Case& c = cases[index];
    const auto started = std::chrono::steady_clock::now();
    const Workload& w = workloads[c.workload].history();
    const double p0 = tensor::mean(w.start.stress);
    // The Sf DSS is compared only before the sample liquefies. Its strains were recorded
    // closed-loop by another integrator; once p is a few kPa the open-loop replay is a liquefied
    // sample driven by strains nobody chose for it, and there any 1e-9 difference grows to O(p0)
    // (state_hash's replays of two builds: up to 4.2 p0, docs/material.md appendix). A fixed
    // count (the closed-loop Sf DSS reaches |γ| 3 % at increment ≈ 5 654) would hold only for
    // one recording; the stop is the first increment where the accurate reference's p falls
    // below 0.05 p0 (pore pressure ratio 0.95: initial liquefaction), or |γ| 3 % on the history
    // if that comes first. It depends on the history and the reference only, so every row is
    // compared over the same increments. --to-strain-criterion compares up to |γ| 3 % instead:
    // the closed-loop bar's window, through the cycles of near-zero p before it.
    std::string compared = "whole history";
    Path ref;
    if (c.stop_at_liquefaction) {
      const std::size_t at_gamma = strain_criterion(w, 0.03);
      ref = reference_path(w, at_gamma, reference);
      const std::size_t at_p = pressure_criterion(ref, p0, 0.05);
      const std::size_t stop = to_strain_criterion ? at_gamma : std::min(at_gamma, at_p);
      char text[200];
      std::snprintf(text, sizeof text,
                    "increments before %zu; the reference's p first < 0.05 p0 at %zu, the "
                    "history's |γ| 3 %% at %zu",
                    stop, at_p, at_gamma);
      compared = text;
      ref.truncate(stop);
    } else {
      ref = reference_path(w, w.increments.size(), reference);
    }
    const std::size_t n = ref.stress.size();

    std::printf("\n### %s (%s; %zu of %zu recorded increments compared, %s; p0 %.1f kPa)\n\n",
                c.title, workloads[c.workload].name, n, w.increments.size(), compared.c_str(),
                p0 / 1e3);
    std::printf(
        "| option set | sub-steps/incr | not ok (failed) | max \\|Δσ\\|/p0 (at increment) | "
        "rms \\|Δσ\\|/p0 | max \\|Δα\\| |\n");
    std::printf("|---|---|---|---|---|---|\n");
    const double incr = static_cast<double>(n);
    long substeps = 0, not_ok = 0, failed = 0;
    for (const UpdateInfo& info : ref.info) count(info, substeps, not_ok, failed);
    std::printf("| %s | %.1f | %.2e (%ld) | – | – | – |\n", reference_label,
                static_cast<double>(substeps) / incr, static_cast<double>(not_ok) / incr, failed);
    for (const Row& row : rows) {
      const Error e = replay(w, ref, row.options, p0);
      std::printf("| %s | %.2f | %.2e (%ld) | %.2e (%ld) | %.2e | %.2e |\n", row.label.c_str(),
                  static_cast<double>(e.substeps) / incr, static_cast<double>(e.not_ok) / incr,
                  e.failed, e.max_stress, e.max_at, std::sqrt(e.sum_sq / incr), e.max_alpha);
      std::fflush(stdout);
    }
    std::printf("\n(%.1f s, the history's recording included)\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  }
  return 0;
}
