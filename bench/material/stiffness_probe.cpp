// Where the cutting-plane sub-increment's local error comes from (docs/material.md,
// "Local error of a sub-increment"): replays the closed-loop cyclic DSS (Ottawa reference) and the
// cyclic triaxial (Toyoura DM04) of bench_material under the default rule and, for every
// sub-increment of every `--every`-th increment, integrates that sub-increment once (as the
// rule does) and as 64 kernel steps (converged to ≈ 1/64 of the error). The local error
// max(|Δσ|, p|Δα|)/p is binned against x = (α − α_in):n at the start of the sub-increment,
// against the hardening step u = |Δα| / |α_b − α| (the cutting plane’s ΔL (2/3) h), and
// against the rotation of n over the sub-increment and at its elastic trial, and against the number
// of sub-increments since the last reversal.
//
//   build/release/bench/material/stiffness_probe [--every N] [--kernel cutting_plane|midpoint]
//       [--eps-s ε_s]   (sub-increments of the rule at ε_s; default 1e-3)

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "material/sanisand_table.hpp"

using namespace liquefy;
using namespace liquefy::material;

namespace {
constexpr int kFine = 64;

struct Bins {
  const char* name;
  std::vector<double> edges;  ///< bin i = [edges[i-1], edges[i]); last bin open
  std::vector<std::vector<double>> errors;
  explicit Bins(const char* n, std::vector<double> e)
      : name(n), edges(std::move(e)), errors(edges.size() + 1) {}
  void add(double key, double error) {
    std::size_t i = 0;
    while (i < edges.size() && key >= edges[i]) ++i;
    errors[i].push_back(error);
  }
  void print(double total_sq) const {
    std::printf("\n| %s | sub-increments | median error | 90 %% | max | share of Σ error² |\n",
                name);
    std::printf("|---|---|---|---|---|---|\n");
    for (std::size_t i = 0; i < errors.size(); ++i) {
      std::vector<double> e = errors[i];
      if (e.empty()) continue;
      std::sort(e.begin(), e.end());
      double sq = 0;
      for (double v : e) sq += v * v;
      const double lo = i == 0 ? -INFINITY : edges[i - 1];
      const double hi = i == edges.size() ? INFINITY : edges[i];
      std::printf("| [%.0e, %.0e) | %zu | %.1e | %.1e | %.1e | %.1f %% |\n", lo, hi, e.size(),
                  e[e.size() / 2], e[e.size() * 9 / 10], e.back(), 100.0 * sq / total_sq);
    }
  }
};

double local_error(const SanisandState& a, const SanisandState& b) {
  const double p = tensor::mean(b.stress);
  return SanisandTraits::state_difference(a, b) / p;
}

struct Probe {
  Bins by_x{"x = (α − α_in):n at start", {1e-9, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1}};
  Bins by_u{"u = |Δα| / |α_b − α| (ΔL (2/3) h)", {1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1}};
  Bins by_rotation{"rotation of n over the sub-increment, |n1 − n0|",
                   {1e-5, 1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1}};
  Bins by_trial_rotation{"rotation of n at the elastic trial, |n_trial − n0|",
                         {1e-3, 3e-3, 1e-2, 3e-2, 1e-1, 3e-1}};
  Bins by_age{"sub-increments since reversal", {1, 2, 4, 8, 16, 64, 256, 1024, 8192}};
  double total_sq = 0;
  long samples = 0;
  PlasticKernel kernel = PlasticKernel::cutting_plane;  ///< kernel of the probed single step
};

/// Integrates one increment as the default rule does, probing each sub-increment.
SanisandState probe_increment(const SanisandParams& params, const SanisandState& start,
                              const Sym3& d, const IntegrationOptions& options, long& age,
                              Probe& probe) {
  const auto whole = update(params, start, d, options);
  const int k = whole.info.substeps;
  IntegrationOptions one = options;
  one.substep_tolerance = std::numeric_limits<double>::infinity();
  IntegrationOptions probed = one;
  probed.kernel = probe.kernel;
  SanisandState state = start;
  for (int j = 0; j < k; ++j) {
    const Sym3 part = d / static_cast<double>(k);
    const auto coarse = update(params, state, part, probed);
    SanisandState fine = state;
    for (int i = 0; i < kFine; ++i)
      fine = update(params, fine, part / static_cast<double>(kFine), one).state;
    const SanisandState& end = coarse.state;
    if (!(end.alpha_in == state.alpha_in)) age = 0;
    if (coarse.info.plastic) {
      const SanisandPoint pt = evaluate(params, end);
      const double x = tensor::contract(state.alpha - end.alpha_in, pt.n);
      const double u = tensor::norm(end.alpha - state.alpha) /
                       std::max(tensor::norm(pt.flow.bound_coef * pt.n - state.alpha), 1e-30);
      const double error = local_error(end, fine);
      probe.by_x.add(x, error);
      probe.by_u.add(u, error);
      probe.by_rotation.add(tensor::norm(pt.n - evaluate(params, state).n), error);
      IntegrationOptions elastic = one;
      elastic.yield_tolerance = 1e300;  // the elastic predictor alone
      const SanisandState trial = update(params, state, part, elastic).state;
      probe.by_trial_rotation.add(
          tensor::norm(evaluate(params, trial).n - evaluate(params, state).n), error);
      probe.by_age.add(static_cast<double>(age), error);
      probe.total_sq += error * error;
      ++probe.samples;
    }
    ++age;
    state = end;
  }
  return whole.state;
}

SanisandState step(const SanisandParams& params, const SanisandState& state, const Sym3& d,
                   const IntegrationOptions& options, bool probed, long& age, Probe& probe) {
  if (probed) return probe_increment(params, state, d, options, age, probe);
  const auto r = update(params, state, d, options);
  age = r.state.alpha_in == state.alpha_in ? age + r.info.substeps : 0;
  return r.state;
}

void dss(int every, const IntegrationOptions& options, PlasticKernel kernel) {
  const SanisandParams params = sanisand_from_table("ottawa-f65", {}, {.sf = false});
  SanisandState state =
      sanisand_initial_state(params, tensor::from_components(51e3, 51e3, 102e3, 0, 0, 0), 0.5836);
  Probe probe;
  probe.kernel = kernel;
  double direction = 1.0;
  int reversals = 0;
  long age = 0;
  for (long i = 0; reversals < 20; ++i) {
    const Sym3 d = tensor::from_components(0, 0, 0, 0, 0, 0.5 * direction * 1e-5);
    state = step(params, state, d, options, i % every == 0, age, probe);
    if (direction * state.stress(0, 2) >= 0.174 * 102e3) {
      direction = -direction;
      ++reversals;
    }
  }
  std::printf("\n## cyclic DSS, Ottawa reference, 10 cycles (%ld plastic sub-increments)\n",
              probe.samples);
  probe.by_x.print(probe.total_sq);
  probe.by_u.print(probe.total_sq);
  probe.by_rotation.print(probe.total_sq);
  probe.by_trial_rotation.print(probe.total_sq);
  probe.by_age.print(probe.total_sq);
}

void triaxial(int every, const IntegrationOptions& options, PlasticKernel kernel) {
  const SanisandParams params = sanisand_from_table("toyoura-dm04", {}, {.sf = false});
  SanisandState state = sanisand_initial_state(params, 293e3 * Sym3::Identity(), 0.808);
  Probe probe;
  probe.kernel = kernel;
  double direction = 1.0, axial = 0.0;
  long age = 0;
  for (long i = 0; std::abs(axial) < 0.05; ++i) {
    const Sym3 d = direction * tensor::from_components(-0.5e-5, -0.5e-5, 1e-5, 0, 0, 0);
    state = step(params, state, d, options, i % every == 0, age, probe);
    axial += direction * 1e-5;
    if (direction * (state.stress(2, 2) - state.stress(0, 0)) >= 114.2e3) direction = -direction;
  }
  std::printf("\n## cyclic triaxial, Toyoura DM04 (%ld plastic sub-increments)\n", probe.samples);
  probe.by_x.print(probe.total_sq);
  probe.by_u.print(probe.total_sq);
  probe.by_rotation.print(probe.total_sq);
  probe.by_trial_rotation.print(probe.total_sq);
  probe.by_age.print(probe.total_sq);
}
}  // namespace

int main(int argc, char** argv) {
  int every = 7;
  // The path and the 64-step reference use the cutting plane at the rule of the former
  // default (ε_s 1e-3, floor 0.03 p_at) whatever the library's default, so the tables in
  // docs/material.md stay reproducible; --eps-s and --kernel change the probed rule and kernel.
  IntegrationOptions options{.substep_tolerance = 1e-3,
                             .substep_floor_ratio = 0.03,
                             .kernel = PlasticKernel::cutting_plane};
  PlasticKernel kernel = PlasticKernel::cutting_plane;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--every") == 0 && i + 1 < argc) every = std::atoi(argv[++i]);
    if (std::strcmp(argv[i], "--eps-s") == 0 && i + 1 < argc)
      options.substep_tolerance = std::atof(argv[++i]);
    if (std::strcmp(argv[i], "--kernel") == 0 && i + 1 < argc) {
      ++i;
      kernel = std::strcmp(argv[i], "midpoint") == 0 ? PlasticKernel::midpoint
                                                     : PlasticKernel::cutting_plane;
    }
  }
  std::printf("# probed kernel: %s (the 64-step reference uses the cutting plane)\n",
              kernel == PlasticKernel::midpoint ? "midpoint" : "cutting plane");
  dss(every, options, kernel);
  triaxial(every, options, kernel);
  return 0;
}
