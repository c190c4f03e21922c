#pragma once
// Strain-driven explicit integration of a bounding-surface/cone model, separate from the
// model's formulas (spec 01, "Integration algorithm"): pressure-dependent sub-stepping
// (LeBlanc et al. 2008), cutting-plane return (Simo & Ortiz 1985) with halving of a
// sub-increment that does not converge, low-stress cut-off, and a status the caller must read.
//
// A model plugs in through a traits type `M` with static members (see SanisandTraits):
//   using Params; using State;
//   double pressure(const State&);
//   TrialMeasures trial_measures(const Params&, const State&, const Sym3& d_strain,
//                                double p_rule, bool with_rotation);
//                                                 // |Δσ_trial| and |Δ(s − pα)_⊥n| / cone
//                                                 // radius at p_rule (0 unless requested)
//   bool elastic_predictor(const Params&, State& state, const Sym3& d_strain, double p_min,
//                          StepFlags&);           // exact elastic step; false = cannot (halve)
//   void begin_plastic(const Params&, const State& start, State& trial);  // reversal rules
//   double yield(const Params&, const State&);    // f, same units as stress
//   bool plastic_correction(const Params&, State&, double f, double p_min, StepFlags&);
//   bool midpoint_correction(const Params&, const State& start, const State& trial,
//                            const Sym3& d_strain, State& end, double p_min,
//                            double yield_tolerance, StepFlags&, Lag* lag,
//                            double d_lambda_start, const RelaxedFlow* flow);
//                                                 // PlasticKernel::midpoint (second pass);
//                                                 // stores its rates in *lag when given;
//                                                 // flow: direction of relaxed_midpoint
//   struct RelaxedFlow { Sym3 direction; bool valid; double d_lambda; ... };
//   bool relaxed_prediction(const Params&, const State& start, const State& trial, double f,
//                           State& end, RelaxedFlow& flow);  // relaxed_midpoint's predictor
//   using Lag;                                    // rates of one midpoint return
//   bool lagged_prediction(const Params&, const Lag&, const State& trial, double f,
//                          State& end, double& d_lambda);  // predictor from the last rates
//   Mat6 elastic_tangent(const Params&, const State&);
//   Mat6 elastoplastic_tangent(const Params&, const State&);
//   double state_difference(const State& a, const State& b);  // stress units, for step doubling
// Nothing here allocates; states are copied by value on the stack.

#include <algorithm>
#include <cmath>
#include <limits>

#include "material/update.hpp"

namespace liquefy::material {

/// What a model reports from inside a sub-increment.
struct StepFlags {
  bool cut_off = false;  ///< the low-stress cut-off set p = p_min
  bool normal_fallback =
      false;  ///< the flow-rule return was ill-posed; a normal correction was used
};

/// Smallest fraction of the increment a sub-increment may be halved to before giving up.
inline constexpr int kMaxHalvings = 24;

namespace detail {
/// Number of equal sub-increments so that each elastic trial stress increment stays within
/// ε_s·p (spec step 1): the smallest power of two k with |Δσ_trial|/k ≤ ε_s p.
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

/// What the sub-stepping rule measures of an increment's elastic trial (traits `trial_measures`).
struct TrialMeasures {
  double stress_norm = 0.0;  ///< |Δσ_trial|
  double rotation = 0.0;     ///< trial move across n in cone radii at p_rule (0 if not asked)
};

/// The previous sub-increment's midpoint rates (IntegrationOptions::lagged_predictor), valid
/// only right after a plastic sub-increment returned by the midpoint pass without a cut-off.
/// `rates` is written before it is read (`valid`); left uninitialised so that an update with
/// the option off pays nothing for it.
template <class M>
struct LaggedRates {
  typename M::Lag rates;
  bool valid = false;
  bool store = false;  ///< another sub-increment follows this one: keep its rates
};

/// Elastic predictor + cutting-plane return over one sub-increment. `state` enters as a copy
/// of `start`; on success it is the end state, on failure it is unspecified. `lag` (null: not
/// used) is read for the predictor and updated.
template <class M>
bool integrate_substep(const typename M::Params& params, const typename M::State& start,
                       typename M::State& state, const Sym3& d_strain,
                       const IntegrationOptions& options, double p_min, UpdateInfo& info,
                       bool& plastic, LaggedRates<M>* lag = nullptr) {
  StepFlags flags;
  const bool lag_was_valid = lag != nullptr && lag->valid;
  if (lag != nullptr) lag->valid = false;
  if (!M::elastic_predictor(params, state, d_strain, p_min, flags)) return false;
  double f = M::yield(params, state);
  double p = M::pressure(state);
  plastic = false;
  if (f <= options.yield_tolerance * p) {
    info.low_stress_cutoff = info.low_stress_cutoff || flags.cut_off;
    return true;
  }
  plastic = true;
  M::begin_plastic(params, start, state);
  const bool relaxed = options.kernel == PlasticKernel::relaxed_midpoint;
  const bool midpoint = options.kernel == PlasticKernel::midpoint || relaxed;
  // The midpoint kernels read the trial after the predictor has moved `state`. Constructed as a
  // copy whatever the kernel: default construction zeroes as many bytes as the copy moves.
  const typename M::State trial = state;
  typename M::Lag* rates_out = lag != nullptr && lag->store ? &lag->rates : nullptr;
  // Lagged predictor: the previous return's rates place the midpoint instead of a fresh
  // cutting-plane iterate (the predictor only places the midpoint, to O(h²), and an O(h) lag
  // in the rates keeps it there). Not after a cut-off in the elastic step; a midpoint pass
  // that does not converge from it starts over from the trial with the cutting plane. One call
  // site of the midpoint pass for both predictors (a second one cost the default 3 % in
  // inlining).
  double d_lambda_start = 0.0;
  // `predicted`: `state` holds a predictor other than the cutting-plane iterate.
  bool predicted = midpoint && !relaxed && lag_was_valid && !flags.cut_off &&
                   M::lagged_prediction(params, lag->rates, trial, f, state, d_lambda_start);
  // Relaxed-direction kernel: its own predictor (the start state's rates along the relaxed
  // direction) in place of the cutting-plane iterate, and that direction for the midpoint
  // pass. Where the start is not on the cone the cutting-plane iterate predicts.
  typename M::RelaxedFlow relaxed_flow;
  if (relaxed && !flags.cut_off &&
      M::relaxed_prediction(params, start, trial, f, state, relaxed_flow)) {
    predicted = true;
    d_lambda_start = relaxed_flow.d_lambda;
  }
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    ++info.iterations;
    if (!predicted && !M::plastic_correction(params, state, f, p_min, flags)) return false;
    // Midpoint kernel: the first cutting-plane iterate is predictor enough (it only places the
    // midpoint, to O(h²)); the midpoint pass solves f = 0 itself. If it cannot converge (its
    // line from the trial misses the cone, or the return was ill-posed) the cutting plane goes
    // on and its converged, first-order result is kept.
    if (midpoint && iteration == 0 && !flags.normal_fallback &&
        M::midpoint_correction(params, start, trial, d_strain, state, p_min,
                               options.yield_tolerance, flags, rates_out, d_lambda_start,
                               relaxed ? &relaxed_flow : nullptr)) {
      info.low_stress_cutoff = info.low_stress_cutoff || flags.cut_off;
      if (lag != nullptr) lag->valid = rates_out != nullptr && !flags.cut_off;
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
      return true;
    }
  }
  return false;
}

namespace detail {
/// Spec step 1: k equal sub-increments (halving one that does not converge). `end` enters as a
/// copy of `start` and is the end state on success (unspecified on failure).
template <class M>
bool integrate_pressure_rule(const typename M::Params& params, const typename M::State& start,
                             const Sym3& d_strain, const IntegrationOptions& options, double p_min,
                             double p_at, UpdateInfo& info, typename M::State& end,
                             bool& last_plastic) {
  using State = typename M::State;
  const double p_start = M::pressure(start);
  bool cap_hit = false;
  const double p_rule = std::max(p_start, options.substep_floor_ratio * p_at);
  // The rotation bound is a second bound of the same rule: ε_s = inf still disables sub-stepping.
  const bool rotation_bound = options.substep_tolerance < std::numeric_limits<double>::infinity() &&
                              options.rotation_tolerance < std::numeric_limits<double>::infinity();
  // One call for both measures: they share the trial's moduli.
  const TrialMeasures trial = M::trial_measures(params, start, d_strain, p_rule, rotation_bound);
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
  LaggedRates<M> lag;
  LaggedRates<M>* lag_in_use =
      options.lagged_predictor && options.kernel == PlasticKernel::midpoint ? &lag : nullptr;
  while (done < total) {
    const long long size = std::min(chunk, total - done);
    const double fraction = static_cast<double>(size) / static_cast<double>(total);
    const State& from = *buffers[current_index];
    State& next = *buffers[1 - current_index];
    next = from;
    bool plastic = false;
    // The last sub-increment's rates would not be read: not stored.
    lag.store = done + size < total;
    if (integrate_substep<M>(params, from, next, fraction * d_strain, substep_options, p_min, info,
                             plastic, lag_in_use)) {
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
/// pressure rule), and the extrapolation was measured to bias the cyclic DSS by 0.2–0.3 p0
/// (right after a reversal h = b0/((α − α_in):n) is huge and α's evolution is stiff, where
/// extrapolating a first-order step is unstable; docs/material.md).
template <class M>
bool integrate_error_controlled(const typename M::Params& params, const typename M::State& start,
                                const Sym3& d_strain, const IntegrationOptions& options,
                                double p_min, double p_at, UpdateInfo& info, typename M::State& end,
                                bool& last_plastic) {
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
    bool converged = integrate_substep<M>(params, current, coarse, h * d_strain, options, p_min,
                                          coarse_info, coarse_plastic);
    if (converged) {
      half = current;
      converged = integrate_substep<M>(params, current, half, (0.5 * h) * d_strain, options, p_min,
                                       fine_info, first_plastic);
    }
    if (converged) {
      fine = half;
      converged = integrate_substep<M>(params, half, fine, (0.5 * h) * d_strain, options, p_min,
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

/// The strain-driven update of spec 01: never throws for numerical trouble, never returns a
/// NaN; a failure returns the start state with Status::failed.
template <class M>
UpdateResult<typename M::State> integrate(const typename M::Params& params,
                                          const typename M::State& start, const Sym3& d_strain,
                                          const IntegrationOptions& options, double p_at) {
  using State = typename M::State;
  UpdateResult<State> result{start, {}, Mat6::Zero()};
  UpdateInfo& info = result.info;
  info.substeps = 0;
  const double p_start = M::pressure(start);
  // Every return names `result`, so it is built in the caller's storage (no copy of it).
  auto mark_failed = [&]() {
    result.state = start;
    info.status = Status::failed;
  };
  if (!tensor::all_finite(d_strain) || !(p_start > 0.0) || !std::isfinite(p_start)) {
    mark_failed();
    return result;
  }

  const double p_min = options.low_stress_ratio * p_at;
  State& current = result.state;  // a copy of `start` until the rule writes the end state
  bool last_plastic = false;
  bool integrated = false;
  switch (options.substepping) {
    case SubsteppingRule::error_controlled:
      integrated = detail::integrate_error_controlled<M>(params, start, d_strain, options, p_min,
                                                         p_at, info, current, last_plastic);
      break;
    case SubsteppingRule::pressure_rule:
      integrated = detail::integrate_pressure_rule<M>(params, start, d_strain, options, p_min, p_at,
                                                      info, current, last_plastic);
      break;
  }
  if (!integrated) {
    mark_failed();
    return result;
  }

  const double p_end = M::pressure(current);
  const double f_end = M::yield(params, current);
  if (!tensor::all_finite(current.stress) || !(p_end > 0.0) || !std::isfinite(f_end)) {
    mark_failed();
    return result;
  }
  info.yield_ratio = std::max(f_end, 0.0) / p_end;
  if (info.substep_cap_hit || info.low_stress_cutoff || info.normal_fallback) {
    info.status = Status::unreliable;
  }
  if (options.tangent == TangentKind::elastic ||
      (options.tangent == TangentKind::elastoplastic && !last_plastic)) {
    result.tangent = M::elastic_tangent(params, current);
  } else if (options.tangent == TangentKind::elastoplastic) {
    result.tangent = M::elastoplastic_tangent(params, current);
  }
  return result;
}

}  // namespace liquefy::material
