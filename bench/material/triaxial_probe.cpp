// Where a cyclic workload's path error comes from (docs/material.md, "Sub-increments where they
// buy accuracy"): records the closed-loop cyclic triaxial of bench_material (Toyoura DM04, or the
// Sf set with --sf; --dss: the Ottawa reference DSS, 10 cycles) with a reference option set,
// replays its strain history open-loop with a candidate (the worst path difference per
// half-cycle: integration error only, no reversal timing), and integrates every increment once
// from the reference state with the candidate: the local error of a whole increment, summed by
// kind of increment (elastic, plastic, with a load reversal, elastic-to-plastic transition), by
// sub-steps and by p.
//
//   build/release/bench/material/triaxial_probe [--sf | --dss] [--eps ε_s] [--floor ratio]
//       [--theta θ] [--cp] [--ref-mid] [--ref-eps ε_s]
// Candidate: midpoint kernel at --eps (default 2e-2), floor 0.01 p_at, no rotation bound unless
// --theta (--cp: cutting plane). Reference: cutting plane (--ref-mid: midpoint) at --ref-eps
// (default 1e-4), no floor.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "material/sanisand_table.hpp"

using namespace liquefy;
using namespace liquefy::material;

namespace {
Sym3 axisymmetric(double axial, double lateral) {
  return tensor::from_components(lateral, lateral, axial, 0, 0, 0);
}
double q_of(const SanisandState& s) {
  return s.stress(2, 2) - s.stress(0, 0);
}
IntegrationOptions opts(PlasticKernel k, double eps, double floor) {
  IntegrationOptions o;
  o.kernel = k;
  o.substep_tolerance = eps;
  o.substep_floor_ratio = floor;
  o.rotation_tolerance = std::numeric_limits<double>::infinity();
  return o;
}
}  // namespace

int main(int argc, char** argv) {
  bool sf = false;
  double eps = 2e-2, floor_ratio = 0.01;
  double ref_eps = 1e-4;
  double theta = std::numeric_limits<double>::infinity();
  bool cp = false;
  bool dss = false;
  bool ref_mid = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--sf")) sf = true;
    if (!std::strcmp(argv[i], "--dss")) dss = true;
    if (!std::strcmp(argv[i], "--cp")) cp = true;
    if (!std::strcmp(argv[i], "--ref-mid")) ref_mid = true;
    if (!std::strcmp(argv[i], "--eps") && i + 1 < argc) eps = std::atof(argv[++i]);
    if (!std::strcmp(argv[i], "--floor") && i + 1 < argc) floor_ratio = std::atof(argv[++i]);
    if (!std::strcmp(argv[i], "--theta") && i + 1 < argc) theta = std::atof(argv[++i]);
    if (!std::strcmp(argv[i], "--ref-eps") && i + 1 < argc) ref_eps = std::atof(argv[++i]);
  }
  const SanisandParams params =
      dss ? sanisand_from_table("ottawa-f65", {}, {.sf = sf})
          : sanisand_from_table(sf ? "toyoura" : "toyoura-dm04", {}, {.sf = sf});
  const IntegrationOptions ref =
      opts(ref_mid ? PlasticKernel::midpoint : PlasticKernel::cutting_plane, ref_eps, 0.0);
  IntegrationOptions cand =
      opts(cp ? PlasticKernel::cutting_plane : PlasticKernel::midpoint, eps, floor_ratio);
  cand.rotation_tolerance = theta;
  const double p0 = dss ? 102e3 : 293e3;
  SanisandState state =
      dss ? sanisand_initial_state(params, tensor::from_components(51e3, 51e3, 102e3, 0, 0, 0),
                                   0.5836)
          : sanisand_initial_state(params, 293e3 * Sym3::Identity(), 0.808);
  std::vector<SanisandState> refs{state};
  std::vector<Sym3> incs;
  std::vector<int> halfcycle;
  double direction = 1.0, axial = 0.0;
  int reversals = 0;
  long marker = -1;
  for (long i = 0; i < 400000 && std::abs(axial) < (dss ? 0.1 : 0.05); ++i) {
    const Sym3 d = dss ? tensor::from_components(0, 0, 0, 0, 0, 0.5 * direction * 1e-5)
                       : direction * axisymmetric(1e-5, -0.5e-5);
    state = update(params, state, d, ref).state;
    axial += direction * 1e-5;
    incs.push_back(d);
    refs.push_back(state);
    halfcycle.push_back(reversals);
    if (marker < 0 && std::abs(axial) >= (dss ? 0.03 : 0.025)) marker = i;
    const double q = dss ? state.stress(0, 2) : q_of(state);
    if (direction * q >= (dss ? 0.174 * 102e3 : 114.2e3)) {
      direction = -direction;
      ++reversals;
    }
    if (dss && reversals >= 20) break;
  }
  const long n = static_cast<long>(incs.size());
  if (marker < 0) marker = n - 1;
  std::printf("increments %ld marker %ld reversals %d\n", n, marker, reversals);

  // Open-loop replay and local errors.
  SanisandState c = refs[0];
  double worst = 0;
  long worst_at = 0;
  std::vector<double> worst_per_half(reversals + 1, 0.0);
  // Categories of local error: signed q error and |error|.
  struct Cat {
    long count = 0;
    double sum_dq = 0, sum_dp = 0, sum_abs = 0, substeps = 0;
  };
  std::map<std::string, Cat> cats;
  std::map<int, Cat> by_k;
  std::map<int, Cat> by_p;
  for (long i = 0; i < n; ++i) {
    const auto r = update(params, c, incs[i], cand);
    c = r.state;
    const double e = std::max(std::abs(tensor::mean(c.stress) - tensor::mean(refs[i + 1].stress)),
                              std::abs(q_of(c) - q_of(refs[i + 1]))) /
                     p0;
    if (i <= marker) {
      if (e > worst) {
        worst = e;
        worst_at = i;
      }
      worst_per_half[halfcycle[i]] = std::max(worst_per_half[halfcycle[i]], e);
    }
    // local error from the reference state
    const SanisandState& s0 = refs[i];
    const auto l = update(params, s0, incs[i], cand);
    const SanisandState& s1 = refs[i + 1];
    const double dq = (q_of(l.state) - q_of(s1)) / p0;
    const double dp = (tensor::mean(l.state.stress) - tensor::mean(s1.stress)) / p0;
    const double f0 = yield_function(params, s0.stress, s0.alpha);
    const bool start_on = f0 > -1e-6 * tensor::mean(s0.stress);
    const bool reversal = (s1.alpha_in - s0.alpha_in).norm() > 0;
    std::string cat;
    if (!l.info.plastic)
      cat = "elastic";
    else if (reversal)
      cat = "reversal incr";
    else if (!start_on)
      cat = "transition (start inside)";
    else
      cat = "plastic";
    auto add = [&](Cat& k) {
      ++k.count;
      k.sum_dq += dq;
      k.sum_dp += dp;
      k.sum_abs += std::max(std::abs(dq), std::abs(dp));
      k.substeps += l.info.substeps;
    };
    add(cats[cat]);
    add(by_k[l.info.substeps]);
    const double pk = tensor::mean(s0.stress) / 1e3;
    const int pb = pk < 5     ? 0
                   : pk < 10  ? 5
                   : pk < 20  ? 10
                   : pk < 50  ? 20
                   : pk < 100 ? 50
                   : pk < 200 ? 100
                              : 200;
    add(by_p[pb]);
  }
  std::printf("open-loop worst path error before marker %.3e at %ld (half-cycle %d)\n", worst,
              worst_at, halfcycle[worst_at]);
  for (int h = 0; h <= reversals && h <= halfcycle[std::max(marker, 0L)]; ++h)
    std::printf("  half-cycle %d worst %.3e\n", h, worst_per_half[h]);
  std::printf(
      "\n| category | incr | Σ dq/p0 | Σ dp/p0 | Σ|err| | mean sub-steps "
      "|\n|---|---|---|---|---|---|\n");
  for (auto& [k, v] : cats)
    std::printf("| %s | %ld | %.3e | %.3e | %.3e | %.2f |\n", k.c_str(), v.count, v.sum_dq,
                v.sum_dp, v.sum_abs, v.substeps / static_cast<double>(v.count));
  std::printf("\n| sub-steps | incr | Σ dq/p0 | Σ dp/p0 | Σ|err| |\n|---|---|---|---|---|\n");
  for (auto& [k, v] : by_k)
    std::printf("| %d | %ld | %.3e | %.3e | %.3e |\n", k, v.count, v.sum_dq, v.sum_dp, v.sum_abs);
  std::printf(
      "\n| p ≥ kPa | incr | Σ dq/p0 | Σ dp/p0 | Σ|err| | mean sub-steps "
      "|\n|---|---|---|---|---|---|\n");
  for (auto& [k, v] : by_p)
    std::printf("| %d | %ld | %.3e | %.3e | %.3e | %.2f |\n", k, v.count, v.sum_dq, v.sum_dp,
                v.sum_abs, v.substeps / static_cast<double>(v.count));
  return 0;
}
