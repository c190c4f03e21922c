#pragma once
// Strain-driven explicit integration, separate from the model's law (docs/material.md,
// (M26)–(M33); the MFront split): the sub-stepping rules (pressure-dependent sub-stepping after
// LeBlanc et al. 2008 with the rotation bound, or step doubling), the plastic kernel of each
// sub-increment chosen by name (IntegrationOptions::kernel: the return algorithms of
// return_mapping.hpp), halving of a sub-increment that does not converge, the low-stress
// cut-off (low_stress_cutoff.hpp), and a status the caller must read.
//
// A model plugs in through a traits type `M` (SanisandTraits is the example): the members
// return_mapping.hpp lists, plus
//   ElasticModuli-like elastic_moduli(const Params&, const State&);  // .G, .K at the state
//   bool elastic_step(const Params&, State&, const Sym3& d_strain, const LowStressCutoff&,
//                     bool& cut_off);        // exact elastic step; false = cannot (halve)
//   void begin_plastic(const Params&, const State& start, State& trial);  // reversal rule
//   Mat6 elastic_tangent(const Params&, const State&);
//   Mat6 elastoplastic_tangent(const Params&, const State&);
//   double state_difference(const State& a, const State& b);  // stress units, for step doubling
// Nothing here allocates; states are copied by value on the stack.

#include <algorithm>
#include <cmath>
#include <limits>

#include "material/low_stress_cutoff.hpp"
#include "material/return_mapping.hpp"
#include "material/update.hpp"

namespace liquefy::material {

/// Smallest fraction of the increment a sub-increment may be halved to before giving up.
inline constexpr int kMaxHalvings = 24;

namespace detail {
/// Number of equal sub-increments so that each elastic trial stress increment stays within
/// ε_s·p (M26): the smallest power of two k with |Δσ_trial|/k ≤ ε_s p.
inline int substep_count(double trial_norm, double p, double tolerance, int max_substeps,
                         bool& cap_hit) {
  cap_hit = false;
  if (!(tolerance < std::numeric_limits<double>::infinity())) return 1;
  const double needed = trial_norm / (tolerance * p);
  int k = 1;
  while (k < needed) {
    if (2 * k > max_substeps) {
      cap_hit = true;
      return k;
    }
    k *= 2;
  }
  return k;
}
}  // namespace detail

/// What the sub-stepping rule measures of an increment's elastic trial.
struct TrialMeasures {
  double stress_norm = 0.0;  ///< |Δσ_trial|
  double rotation = 0.0;     ///< trial move across n in cone radii at p_rule (0 if not asked)
};

/// The measures of the sub-stepping rule (M26): |Δσ_trial| = sqrt(4 G² |Δe|² + 3 (K Δεv)²) of
/// `d_strain` from `state`, and, when asked, the
/// part of the trial's move of s − pα (α frozen) across n in units of the cone's radius at
/// p_rule: what rotates n within the sub-increment.
template <class M>
TrialMeasures trial_measures(const typename M::Params& params, const typename M::State& state,
                             const Sym3& d_strain, double p_rule, bool with_rotation) {
  const double cone = M::cone(params);
  const double p = M::pressure(state);
  const auto moduli = M::elastic_moduli(params, state);
  const double G = moduli.G, K = moduli.K;
  const double volumetric = d_strain.trace();
  const Sym3 d_deviator = tensor::deviator(d_strain);
  const double deviatoric = tensor::norm(d_deviator);
  const double dp = K * volumetric;
  TrialMeasures measures;
  measures.stress_norm = std::sqrt(4.0 * G * G * deviatoric * deviatoric + 3.0 * dp * dp);
  if (!with_rotation) return measures;
  // The trial moves s − pα (α frozen) by 2G Δe − Δp α; only its part across n rotates n.
  const Sym3 move = (2.0 * G) * d_deviator - dp * state.alpha;
  // On the surface (|s − pα| = k p) the part along n is move : n. Inside the cone the direction
  // of s − pα is set by the last few increments (on the axis, every initial state, it is not
  // defined) and says little about where the trial meets the cone: the projection fades with
  // |s − pα| / (k p), so deep inside the whole move counts and the bound stays a smooth function
  // of the state.
  const Sym3 distance = state.stress - p * (state.alpha + Sym3::Identity());
  const double distance_norm = std::sqrt(distance.squaredNorm());
  const double along = move.cwiseProduct(distance).sum() / std::max(distance_norm, cone * p);
  const double across = std::sqrt(std::max(move.squaredNorm() - along * along, 0.0));
  measures.rotation = across / (cone * p_rule);
  return measures;
}

/// Elastic step, reversal rule and the plastic kernel over one sub-increment. `state` enters as
/// a copy of `start`; on success it is the end state, on failure it is unspecified. With
/// `end_yield`, *end_yield is M::yield of the end state where the sub-increment evaluated it
/// (an elastic one, a converged cutting plane), else NaN.
template <class M>
bool integrate_substep(const typename M::Params& params, const typename M::State& start,
                       typename M::State& state, const Sym3& d_strain,
                       const IntegrationOptions& options, const LowStressCutoff& cutoff,
                       UpdateInfo& info, bool& plastic, double* end_yield = nullptr) {
  StepFlags flags;
  if (end_yield != nullptr) *end_yield = std::numeric_limits<double>::quiet_NaN();
  if (!M::elastic_step(params, state, d_strain, cutoff, flags.cut_off)) return false;
  double f = M::yield(params, state);
  double p = M::pressure(state);
  plastic = false;
  if (f <= options.yield_tolerance * p) {
    info.low_stress_cutoff = info.low_stress_cutoff || flags.cut_off;
    if (end_yield != nullptr) *end_yield = f;
    return true;
  }
  plastic = true;
  M::begin_plastic(params, start, state);
  const bool relaxed = options.kernel == PlasticKernel::relaxed_midpoint;
  const bool midpoint = options.kernel == PlasticKernel::midpoint || relaxed;
  // The midpoint kernels read the trial after the predictor has moved `state`. Constructed as a
  // copy whatever the kernel: default construction zeroes as many bytes as the copy moves.
  const typename M::State trial = state;
  // `predicted`: `state` holds the relaxed predictor, not the cutting-plane iterate. Where the
  // start is not on the cone the cutting-plane iterate predicts.
  bool predicted = false;
  double d_lambda_start = 0.0;
  RelaxedFlow relaxed_flow;
  if (relaxed && !flags.cut_off &&
      relaxed_prediction<M>(params, start, trial, f, state, relaxed_flow)) {
    predicted = true;
    d_lambda_start = relaxed_flow.d_lambda;
  }
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    ++info.iterations;
    if (!predicted && !cutting_plane_iteration<M>(params, state, f, cutoff, flags)) return false;
    // Midpoint kernels: the predictor only places the midpoint (to O(h²)); the midpoint pass
    // solves f = 0 itself. If it cannot converge (its line from the trial misses the cone, or the
    // return was ill-posed) the cutting plane goes on and its converged, first-order result is
    // kept.
    if (midpoint && iteration == 0 && !flags.normal_fallback &&
        midpoint_return<M>(params, start, trial, d_strain, state, cutoff, options.yield_tolerance,
                           flags, d_lambda_start, relaxed ? &relaxed_flow : nullptr)) {
      info.low_stress_cutoff = info.low_stress_cutoff || flags.cut_off;
      return true;
    }
    if (predicted) {
      predicted = false;
      d_lambda_start = 0.0;
      state = trial;
      iteration = -1;  // the cutting-plane predictor's first iteration next
      continue;
    }
    f = M::yield(params, state);
    p = M::pressure(state);
    if (!std::isfinite(f) || !(p > 0.0)) return false;
    if (std::abs(f) <= options.yield_tolerance * p) {
      info.low_stress_cutoff = info.low_stress_cutoff || flags.cut_off;
      info.normal_fallback = info.normal_fallback || flags.normal_fallback;
      if (end_yield != nullptr) *end_yield = f;
      return true;
    }
  }
  return false;
}

namespace detail {
/// Spec step 1: k equal sub-increments (halving one that does not converge). `end` enters as a
/// copy of `start` and is the end state on success (unspecified on failure); `end_yield` is
/// M::yield of it where the last sub-increment evaluated that, else NaN.
template <class M>
bool integrate_pressure_rule(const typename M::Params& params, const typename M::State& start,
                             const Sym3& d_strain, const IntegrationOptions& options,
                             const LowStressCutoff& cutoff, double p_at, UpdateInfo& info,
                             typename M::State& end, bool& last_plastic, double& end_yield) {
  using State = typename M::State;
  const double p_start = M::pressure(start);
  bool cap_hit = false;
  const double p_rule = std::max(p_start, options.substep_floor_ratio * p_at);
  // The rotation bound is a second bound of the same rule: ε_s = inf still disables sub-stepping.
  const bool rotation_bound = options.substep_tolerance < std::numeric_limits<double>::infinity() &&
                              options.rotation_tolerance < std::numeric_limits<double>::infinity();
  // One call for both measures: they share the trial's moduli.
  const TrialMeasures trial = trial_measures<M>(params, start, d_strain, p_rule, rotation_bound);
  int k = substep_count(trial.stress_norm, p_rule, options.substep_tolerance, options.max_substeps,
                        cap_hit);
  if (rotation_bound) {
    bool rotation_cap_hit = false;
    k = std::max(k, substep_count(trial.rotation, 1.0, options.rotation_tolerance,
                                  options.max_substeps, rotation_cap_hit));
    cap_hit = cap_hit || rotation_cap_hit;
  }
  info.substep_cap_hit = cap_hit;
  info.substep_floor_applied = p_rule > p_start;
  // Where the trial hardly crosses n the relaxed direction is the midpoint's to within its
  // error and costs more than it (continuum zones' small steps): the midpoint kernel there.
  IntegrationOptions substep_options = options;
  if (options.kernel == PlasticKernel::relaxed_midpoint && rotation_bound &&
      trial.rotation <= options.relaxed_min_rotation * k)
    substep_options.kernel = PlasticKernel::midpoint;

  // Progress is counted in units of 1/(k·2^kMaxHalvings) so halving never accumulates
  // round-off in the fraction of the increment already integrated.
  constexpr long long kUnitsPerSubstep = 1LL << kMaxHalvings;
  const long long total = static_cast<long long>(k) * kUnitsPerSubstep;
  long long done = 0;
  long long chunk = kUnitsPerSubstep;
  // Two buffers swapped by index, `end` one of them: one state copy per sub-increment, and one
  // more at the end when the last sub-increment landed in the other.
  State scratch;
  State* buffers[2] = {&end, &scratch};
  int current_index = 0;
  while (done < total) {
    const long long size = std::min(chunk, total - done);
    const double fraction = static_cast<double>(size) / static_cast<double>(total);
    const State& from = *buffers[current_index];
    State& next = *buffers[1 - current_index];
    next = from;
    bool plastic = false;
    if (integrate_substep<M>(params, from, next, fraction * d_strain, substep_options, cutoff, info,
                             plastic, &end_yield)) {
      current_index = 1 - current_index;
      done += size;
      ++info.substeps;
      last_plastic = plastic;
      info.plastic = info.plastic || plastic;
      if (chunk < kUnitsPerSubstep && (done % (2 * chunk)) == 0) chunk *= 2;  // recover pace
    } else {
      if (chunk == 1) return false;
      chunk /= 2;
    }
    if (info.substeps + 1 > options.max_substeps * 64) return false;
  }
  if (current_index == 1) end = scratch;
  return true;
}

/// Step doubling. The cutting-plane sub-increment is first order, so the whole step and its
/// two halves differ by ≈ the halves' own local error, O(h²): h is scaled by
/// 0.9 sqrt(tol/error), within [0.1, 2] (no growth right after a rejection), as in Sloan's
/// schemes. The two-half result is kept, not the Richardson extrapolation 2·fine − coarse:
/// the fine result is a genuine sequence of kernel steps (on the yield surface, l ∈ [0, 1],
/// |z| ≤ z_max, the reversal rule run at the start of every sub-increment exactly as under the
/// pressure rule), while right after a reversal h = b0/((α − α_in):n) is huge and α's evolution
/// is stiff, where extrapolating a first-order step is unstable.
template <class M>
bool integrate_error_controlled(const typename M::Params& params, const typename M::State& start,
                                const Sym3& d_strain, const IntegrationOptions& options,
                                const LowStressCutoff& cutoff, double p_at, UpdateInfo& info,
                                typename M::State& end, bool& last_plastic) {
  using State = typename M::State;
  constexpr double kSafety = 0.9, kMinScale = 0.1, kMaxScale = 2.0;
  const double tolerance = options.error_tolerance;
  // The relative error turns absolute below p_floor, as the pressure rule's floor does.
  const double stress_floor = std::max(options.substep_floor_ratio * p_at, 1e-300);
  const double h_min = 1.0 / static_cast<double>(std::max(options.max_substeps, 1));
  const double h_fail = std::ldexp(1.0, -kMaxHalvings);
  info.substep_floor_applied = M::pressure(start) < options.substep_floor_ratio * p_at;
  State current = start, coarse = start, half = start, fine = start;
  double done = 0.0, h = 1.0;
  bool after_rejection = false;
  while (true) {
    const double remaining = 1.0 - done;
    const bool last = h >= remaining * (1.0 - 1e-12);
    if (last) h = remaining;
    UpdateInfo coarse_info, fine_info;
    coarse_info.substeps = fine_info.substeps = 0;
    bool coarse_plastic = false, first_plastic = false, second_plastic = false;
    coarse = current;
    bool converged = integrate_substep<M>(params, current, coarse, h * d_strain, options, cutoff,
                                          coarse_info, coarse_plastic);
    if (converged) {
      half = current;
      converged = integrate_substep<M>(params, current, half, (0.5 * h) * d_strain, options, cutoff,
                                       fine_info, first_plastic);
    }
    if (converged) {
      fine = half;
      converged = integrate_substep<M>(params, half, fine, (0.5 * h) * d_strain, options, cutoff,
                                       fine_info, second_plastic);
    }
    info.iterations += coarse_info.iterations + fine_info.iterations;
    info.substeps += 3;
    if (info.substeps > options.max_substeps * 64) return false;
    if (!converged) {
      if (h <= h_fail) return false;
      h *= 0.5;
      after_rejection = true;
      continue;
    }
    const double scale = std::max(std::sqrt(fine.stress.squaredNorm()), stress_floor);
    const double error = M::state_difference(fine, coarse) / scale;
    if (!std::isfinite(error)) return false;
    if (error > tolerance && h > h_min) {
      h = std::max(h * std::max(kMinScale, kSafety * std::sqrt(tolerance / error)), h_min);
      after_rejection = true;
      continue;
    }
    if (error > tolerance) info.substep_cap_hit = true;  // at h_min: accepted, not controlled
    current = fine;
    last_plastic = second_plastic;
    info.plastic = info.plastic || first_plastic || second_plastic;
    info.low_stress_cutoff = info.low_stress_cutoff || fine_info.low_stress_cutoff;
    info.normal_fallback = info.normal_fallback || fine_info.normal_fallback;
    if (last) break;
    done += h;
    const double growth =
        error > 0.0 ? std::min(kMaxScale, kSafety * std::sqrt(tolerance / error)) : kMaxScale;
    h *= after_rejection ? std::min(growth, 1.0) : growth;
    h = std::max(h, h_min);
    after_rejection = false;
  }
  end = current;
  return true;
}
}  // namespace detail

namespace detail {
/// The strain-driven update (M26)–(M32) into the caller's storage: `current` enters as a copy
/// of `start` (a different object) and leaves as the end state, or as `start` again with
/// Status::failed; the tangent is formed only with `tangent` given.
template <class M>
void integrate_into(const typename M::Params& params, const typename M::State& start,
                    const Sym3& d_strain, const IntegrationOptions& options, double p_at,
                    typename M::State& current, UpdateInfo& info, Mat6* tangent) {
  info.substeps = 0;
  const double p_start = M::pressure(start);
  auto mark_failed = [&]() {
    current = start;
    info.status = Status::failed;
  };
  if (!tensor::all_finite(d_strain) || !(p_start > 0.0) || !std::isfinite(p_start)) {
    mark_failed();
    return;
  }

  const LowStressCutoff cutoff{options.low_stress_ratio * p_at};
  bool last_plastic = false;
  bool integrated = false;
  // M::yield of the end state where the rule's last sub-increment evaluated it (the same state,
  // so the same value), else NaN: evaluated below.
  double f_end = std::numeric_limits<double>::quiet_NaN();
  switch (options.substepping) {
    case SubsteppingRule::error_controlled:
      integrated = integrate_error_controlled<M>(params, start, d_strain, options, cutoff, p_at,
                                                 info, current, last_plastic);
      break;
    case SubsteppingRule::pressure_rule:
      integrated = integrate_pressure_rule<M>(params, start, d_strain, options, cutoff, p_at, info,
                                              current, last_plastic, f_end);
      break;
  }
  if (!integrated) {
    mark_failed();
    return;
  }

  const double p_end = M::pressure(current);
  if (std::isnan(f_end)) f_end = M::yield(params, current);
  if (!tensor::all_finite(current.stress) || !(p_end > 0.0) || !std::isfinite(f_end)) {
    mark_failed();
    return;
  }
  info.yield_ratio = std::max(f_end, 0.0) / p_end;
  if (info.substep_cap_hit || info.low_stress_cutoff || info.normal_fallback) {
    info.status = Status::unreliable;
  }
  if (tangent == nullptr) return;
  if (options.tangent == TangentKind::elastic ||
      (options.tangent == TangentKind::elastoplastic && !last_plastic)) {
    *tangent = M::elastic_tangent(params, current);
  } else if (options.tangent == TangentKind::elastoplastic) {
    *tangent = M::elastoplastic_tangent(params, current);
  }
}
}  // namespace detail

/// The strain-driven update (M26)–(M32): never throws for numerical trouble, never returns a
/// NaN; a failure returns the start state with Status::failed.
template <class M>
UpdateResult<typename M::State> integrate(const typename M::Params& params,
                                          const typename M::State& start, const Sym3& d_strain,
                                          const IntegrationOptions& options, double p_at) {
  // Every return names `result`, so it is built in the caller's storage (no copy of it).
  UpdateResult<typename M::State> result{start, {}, Mat6::Zero()};
  detail::integrate_into<M>(params, start, d_strain, options, p_at, result.state, result.info,
                            &result.tangent);
  return result;
}

/// integrate() in place, no tangent: `state` becomes the end state, or stays as it was when the
/// update failed. Bitwise the state and info integrate() returns; one state copy (the start)
/// instead of the result's state and tangent and the caller's copy back.
template <class M>
UpdateInfo integrate_in_place(const typename M::Params& params, typename M::State& state,
                              const Sym3& d_strain, const IntegrationOptions& options,
                              double p_at) {
  const typename M::State start = state;
  UpdateInfo info;
  detail::integrate_into<M>(params, start, d_strain, options, p_at, state, info, nullptr);
  return info;
}

}  // namespace liquefy::material
