#pragma once
// The seven benchmark workloads (four loadings, with the model variants), shared by
// bench_material and state_hash. Each strain-increment history is recorded once by a small
// driver (drained: lateral stress held by Newton on the tangent; undrained: constant volume;
// cyclic: reversal at the stress amplitude) with the cutting plane at ε_s = 1e-3, floor
// 0.03 p_at, ε_f = 1e-9 set explicitly (kCuttingPlane), so the histories do not move when the
// defaults do.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "material/sanisand_table.hpp"

namespace liquefy::material::bench {

struct Workload {
  SanisandParams params;
  SanisandState start;
  std::vector<Sym3> increments;
};

/// IntegrationOptions::rotation_tolerance off.
inline constexpr double kNoRotationBound = std::numeric_limits<double>::infinity();

/// The options every history is recorded with and the plain rows replay with: written out so
/// that a change of the IntegrationOptions defaults does not change what is measured.
inline const IntegrationOptions kCuttingPlane{.substep_tolerance = 1e-3,
                                              .yield_tolerance = 1e-9,
                                              .substep_floor_ratio = 0.03,
                                              .rotation_tolerance = kNoRotationBound,
                                              .kernel = PlasticKernel::cutting_plane};

inline IntegrationOptions with_tangent(IntegrationOptions options) {
  options.tangent = TangentKind::elastoplastic;
  return options;
}

inline Sym3 axisymmetric(double axial, double lateral) {
  return tensor::from_components(lateral, lateral, axial, 0, 0, 0);
}

/// Drained triaxial compression: axial steps, σ_xx held at its initial value.
inline Workload drained_triaxial(const char* preset, double p0, double e0, double d_axial,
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

inline Workload undrained_triaxial(const char* preset, bool sf, double p0, double e0,
                                   double d_axial, double final_axial) {
  Workload w{sanisand_from_table(preset, {}, {.sf = sf}), {}, {}};
  w.start = sanisand_initial_state(w.params, p0 * Sym3::Identity(), e0);
  const auto steps = static_cast<int>(std::lround(final_axial / d_axial));
  w.increments.assign(static_cast<std::size_t>(steps), axisymmetric(d_axial, -0.5 * d_axial));
  return w;
}

/// Undrained cyclic triaxial: reverse the axial strain rate whenever |q| reaches q_amp;
/// stops at `max_increments` or |ε_a| = 5 %.
inline Workload cyclic_triaxial(const char* preset, bool sf, double p0, double e0, double q_amp,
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
inline Workload cyclic_dss(const char* preset, bool sf, double csr, int cycles, double d_gamma) {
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

// Each history is recorded once, on first use, and shared by every row set.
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
/// The workloads; each history is recorded on first use.
inline std::span<const NamedWorkload> benchmark_workloads() {
  static const NamedWorkload workloads[] = {
      // Toyoura DM04, e0 0.833, p0 100 kPa, 1e-5 axial increments to 25 %.
      {"DrainedTriaxial_ToyouraDM04",
       LIQUEFY_HISTORY(drained_triaxial("toyoura-dm04", 100e3, 0.833, 1e-5, 0.25))},
      {"UndrainedTriaxial_ToyouraDM04",
       LIQUEFY_HISTORY(undrained_triaxial("toyoura-dm04", false, 100e3, 0.833, 1e-5, 0.25))},
      {"UndrainedTriaxial_ToyouraSf",
       LIQUEFY_HISTORY(undrained_triaxial("toyoura", true, 100e3, 0.833, 1e-5, 0.25))},
      // p0 293 kPa, e0 0.808, q_amp 114.2 kPa.
      {"CyclicTriaxial_ToyouraDM04",
       LIQUEFY_HISTORY(
           cyclic_triaxial("toyoura-dm04", false, 293e3, 0.808, 114.2e3, 1e-5, 400000))},
      {"CyclicTriaxial_ToyouraSf",
       LIQUEFY_HISTORY(cyclic_triaxial("toyoura", true, 293e3, 0.808, 114.2e3, 1e-5, 400000))},
      // Ottawa F-65, σ'v0 102 kPa, e0 0.5836, CSR 0.174, 40 cycles.
      {"CyclicDSS_OttawaReference",
       LIQUEFY_HISTORY(cyclic_dss("ottawa-f65", false, 0.174, 40, 1e-5))},
      {"CyclicDSS_OttawaSf", LIQUEFY_HISTORY(cyclic_dss("ottawa-f65", true, 0.174, 40, 1e-5))},
  };
  return workloads;
}
#undef LIQUEFY_HISTORY

}  // namespace liquefy::material::bench
