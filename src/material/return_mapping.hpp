#pragma once
// The return algorithms of the integrator for cone models (docs/material.md, (M28)–(M33)):
// for a law whose yield surface is the narrow cone f = |s − p α| − k p around a back-stress
// ratio α, with a flow R = R' + (1/3) D I, R' = B n − C (n² − I/3), and a hardening
// dα = L (2/3) h (α_θ^b − α) — the SANISAND family. They know the law only through its traits
// `M` (SanisandTraits is the example):
//   using Params; using State;              // State has `stress`, `alpha`, `alpha_in`,
//   `void_ratio` using Flow;                             // G(), K(), n2, tr_n3, alpha_n,
//   bound_coef, D, h, B, C,
//                                           // K_p, df_Ce_R, denominator()
//   double pressure(const State&);
//   double cone(const Params&);             // k
//   double yield(const Params&, const State&);
//   Flow flow(const Params&, const State&, const Sym3& alpha_in, const Sym3& n, double p,
//             double sqrt_p);
//   Flow midpoint_flow(const Params&, const State& a, const State& b, const Sym3& alpha_in,
//                      const Sym3& n, double p, double sqrt_p);
//   void apply_flow(const Params&, State&, const Flow&, const Sym3& n, double p, double ΔL);
//   void advance_fabric_and_liquefaction(const Params&, const State& from, State& to,
//                                        const Flow&, const Sym3& n, double p, double ΔL);
// and the law's free functions deviatoric_flow, back_stress_rate, return_stress,
// eq_plastic_strain_increment, secant_bulk_modulus, yield_gradient, elastic_yield_gradient.
//
//   cutting_plane_iteration   one iterate of the cutting plane (Simo & Ortiz 1985)
//   midpoint_return           the return with the rates frozen at the midpoint (Newton on f = 0)
//   relaxed_prediction        the relaxed-direction kernel's predictor and flow direction
//   correct_drift             Sloan et al. (2001) drift correction of an averaged state
// Nothing here allocates.

#include <algorithm>
#include <cmath>
#include <limits>

#include "material/low_stress_cutoff.hpp"
#include "material/update.hpp"

namespace liquefy::material {

/// What a return reports from inside a sub-increment.
struct StepFlags {
  bool cut_off = false;  ///< the low-stress cut-off applied
  bool normal_fallback =
      false;  ///< the flow-rule return was ill-posed; a normal correction was used
};

namespace detail {
/// Relative size below which K_p + ∂f/∂σ:C^e:R counts as cancelled (ill-posed return).
inline constexpr double kIllPosedRatio = 1e-2;

inline bool well_posed(double K_p, double df_Ce_R) {
  const double denominator = df_Ce_R + K_p;
  return denominator > kIllPosedRatio * (std::abs(K_p) + std::abs(df_Ce_R));
}

/// A unit deviatoric direction when s − p α vanishes (only reachable exactly on the cone's
/// axis, where f < 0 and the direction is not used by the return).
inline Sym3 axial_direction() {
  return tensor::from_components(-1.0, -1.0, 2.0, 0.0, 0.0, 0.0) / std::sqrt(6.0);
}
}  // namespace detail

/// One cutting-plane iteration from `state` (M28; Simo & Ortiz 1985): the flow at the iterate, ΔL =
/// f / (∂f/∂σ : C^e : R + K_p), the law's plastic update along R, then the low-stress cut-off.
/// `f` must be M::yield(params, state) (n takes |s − p α| = f + k p from it). Where K_p and
/// ∂f/∂σ:C^e:R cancel (at or beyond the limit of strain controllability, a strongly contractive
/// D with a high K) ΔL is undetermined and the iteration would diverge: σ returns along
/// C^e : ∂f/∂σ with the internal variables frozen (Sloan's normal correction), said in `flags`.
template <class M>
bool cutting_plane_iteration(const typename M::Params& params, typename M::State& state, double f,
                             const LowStressCutoff& cutoff, StepFlags& flags) {
  const double cone = M::cone(params);
  const double p = M::pressure(state);
  const double sqrt_p = std::sqrt(p);
  // n = (s − p α)/|s − p α|, |s − p α| = f + k p
  const Sym3 distance = state.stress - p * (state.alpha + Sym3::Identity());
  const double distance_norm = std::max(f + cone * p, 0.0);
  const Sym3 n =
      distance_norm > 0.0 ? Sym3(distance * (1.0 / distance_norm)) : detail::axial_direction();
  const typename M::Flow flow = M::flow(params, state, state.alpha_in, n, p, sqrt_p);
  const double denominator = flow.denominator();
  if (!std::isfinite(denominator)) return false;
  if (!detail::well_posed(flow.K_p, flow.df_Ce_R)) {
    const double n_alpha_coef = flow.alpha_n + cone;
    const Sym3 df_dsigma = yield_gradient(n, n_alpha_coef);
    const Sym3 ce_df = elastic_yield_gradient(flow.moduli, n, n_alpha_coef);
    state.stress -= f / tensor::contract(df_dsigma, ce_df) * ce_df;
    flags.normal_fallback = true;
    return tensor::mean(state.stress) > 0.0 && tensor::all_finite(state.stress);
  }
  M::apply_flow(params, state, flow, n, p, f / denominator);
  const double p_new = M::pressure(state);
  if (!(p_new > 0.0) || !tensor::all_finite(state.stress)) return false;
  if (cutoff.limit(state.stress, p_new)) flags.cut_off = true;
  return true;
}

/// Flow direction of a plastic sub-increment on the narrow cone (PlasticKernel::relaxed_midpoint).
/// The elastic trial moves y = s − pα by M. y first moves elastically until it meets the cone
/// (at once when the start is on it and M points out), then n = y/|y| turns along the great
/// circle towards ê = unit(M + drive): with the cone's radius ρ and the drive frozen,
/// dn/dλ = (ê − (ê·n) n) |M + drive| / ρ, so tan(φ/2) = tan(φ_c/2) e^(−μλ), μ = |M + drive|/ρ
/// over the rest of the sub-increment. The strain drives the plastic multiplier, dL ∝ n · M, so
/// the flow direction is ∫ n (n · ê_M) dλ, in closed form from ∫cos²φ = 1 − Δcos φ/μ and
/// ∫sin φ cos φ = Δ(−sin φ)/μ. `y0` is y at the start, `move` the trial's change of it (α
/// frozen), `radius0` the cone's radius at the start and `radius` the one the rotation runs on.
/// False where the model does not apply (the trial does not leave the cone, or y would have to
/// move against the flow); the caller keeps its own n.
inline bool relaxed_direction(const Sym3& y0, const Sym3& move, double radius0, double radius,
                              const Sym3& drive, Sym3& direction) {
  // Everything lies in the span of y0, M and the drive: six dot products, scalar algebra, and
  // one combination of the three at the end.
  const double inv_radius0 = 1.0 / radius0, inv_radius = 1.0 / radius;
  // In cone radii: Y = y0/ρ0 (|Y| ≤ 1 inside the cone), M = move/ρ, Dr = drive/ρ.
  const double YY = y0.squaredNorm() * inv_radius0 * inv_radius0;
  const double YM = y0.cwiseProduct(move).sum() * inv_radius0 * inv_radius;
  const double YD = y0.cwiseProduct(drive).sum() * inv_radius0 * inv_radius;
  const double MM = move.squaredNorm() * inv_radius * inv_radius;
  const double MD = move.cwiseProduct(drive).sum() * inv_radius * inv_radius;
  const double DD = drive.squaredNorm() * inv_radius * inv_radius;
  if (!(MM > 1e-30)) return false;
  // Elastic part: |Y + λ M| = 1 at the outgoing root λ_c (0 when on the cone moving out).
  const double lambda_c = (-YM + std::sqrt(YM * YM + MM * std::max(1.0 - YY, 0.0))) / MM;
  if (!(lambda_c < 1.0)) return false;
  const double crossing = std::sqrt(YY + lambda_c * (2.0 * YM + lambda_c * MM));  // |C|
  if (!(crossing > 0.5)) return false;
  const double total = std::sqrt(std::max(MM + 2.0 * MD + DD, 0.0));  // |M + Dr|
  if (!(total > 1e-15)) return false;
  const double move_norm = std::sqrt(MM);
  // n_c = C/|C|, ê = (M + Dr)/|M + Dr|, t = (n_c − cos φ0 ê)/sin φ0, strain direction M/|M|.
  const double cos0 = ((YM + YD) + lambda_c * (MM + MD)) / (crossing * total);
  if (!(cos0 > 0.0)) return false;
  const double sin0 = std::sqrt(std::max(1.0 - cos0 * cos0, 0.0));
  const double mu = total * (1.0 - lambda_c);
  const double coef_c = 1.0 / crossing;  // n_c = coef_c (Y + λ_c M)
  if (!(sin0 > 1e-8) || !(mu > 1e-12)) {
    direction = (coef_c * inv_radius0) * y0 + (coef_c * lambda_c * inv_radius) * move;
    return true;
  }
  // u = tan(φ/2); the changes of cos φ and sin φ over the step with expm1, so that they keep
  // their digits for small μ (e^(−2μ) − 1 = (e^(−μ) − 1)(e^(−μ) + 1)).
  const double u0 = sin0 / (1.0 + cos0);
  const double em1 = std::expm1(-mu);
  const double u1 = u0 * (1.0 + em1);
  const double inv_denominator = 1.0 / ((1.0 + u0 * u0) * (1.0 + u1 * u1));
  const double d_cos = -2.0 * u0 * u0 * em1 * (2.0 + em1) * inv_denominator;
  const double d_minus_sin = -2.0 * u0 * em1 * (1.0 - u0 * u1) * inv_denominator;
  const double mean_cos2 = 1.0 - d_cos / mu, mean_sin_cos = d_minus_sin / mu;
  const double e_along = (MM + MD) / (total * move_norm);
  const double nc_along = (YM + lambda_c * MM) / (crossing * move_norm);
  const double t_along = (nc_along - cos0 * e_along) / sin0;
  const double w_e = mean_cos2 * e_along + mean_sin_cos * t_along;
  const double w_t = mean_sin_cos * e_along + (1.0 - mean_cos2) * t_along;
  const double w_norm = std::sqrt(w_e * w_e + w_t * w_t);
  if (!(w_norm > 0.0)) return false;
  // w_e ê + w_t t in Y, M, Dr, then back to stress units.
  const double a_e = w_e / (w_norm * total), a_t = w_t / (w_norm * sin0);
  const double coef_y = a_t * coef_c;
  const double coef_d = a_e - a_t * cos0 / total;
  const double coef_m = coef_d + a_t * coef_c * lambda_c;
  direction =
      (coef_y * inv_radius0) * y0 + (coef_m * inv_radius) * move + (coef_d * inv_radius) * drive;
  return true;
}

/// Flow direction of a sub-increment under PlasticKernel::relaxed_midpoint.
struct RelaxedFlow {
  Sym3 direction;
  bool valid = false;
  double d_lambda = 0.0;  ///< the predictor's ΔL (0 without one): where Newton starts
};

/// Predictor of PlasticKernel::relaxed_midpoint (M31): `flow` := the flow direction of the
/// sub-increment with n relaxing along the great circle (with the plastic flow's own drive of
/// y = s − pα, ΔL [(K D + (2/3) p h) α + 2 G C (n² − I/3)], from the rates of `start`, whose n is
/// exact on the cone), and `end` := `trial` returned along it with those rates, ΔL from the
/// linearisation at the start (f = yield(trial)). False (`end` unchanged) when the start is inside
/// the cone (then `flow` is the relaxation from where the trial meets the cone, when there is
/// one) or the rates are ill-posed.
template <class M>
bool relaxed_prediction(const typename M::Params& params, const typename M::State& start,
                        const typename M::State& trial, double f, typename M::State& end,
                        RelaxedFlow& relaxed) {
  const double cone = M::cone(params);
  const double p = M::pressure(start);
  const Sym3 distance = start.stress - p * (start.alpha + Sym3::Identity());
  const double distance_norm = std::sqrt(distance.squaredNorm());
  // y = s − pα at the start (σ − p(I + α) = s − pα) and its move by the trial, α frozen.
  const double p_trial = M::pressure(trial);
  const Sym3 move = trial.stress - p_trial * (start.alpha + Sym3::Identity()) - distance;
  const double radius = cone * p;
  // The start's n is exact only on the cone; a start inside it (the sub-increment that
  // reaches the cone) is predicted by the cutting plane, and its direction is the relaxation
  // from where the trial meets the cone, without the flow's drive.
  if (!(distance_norm > 0.5 * cone * p)) {
    relaxed.valid =
        relaxed_direction(distance, move, radius, radius, Sym3::Zero(), relaxed.direction);
    return false;
  }
  const Sym3 n = distance * (1.0 / distance_norm);
  // α_in of the trial: the reversal rule has run.
  const typename M::Flow flow = M::flow(params, start, trial.alpha_in, n, p, std::sqrt(p));
  const double G = flow.G(), K = flow.K(), D = flow.D, h = flow.h, C = flow.C;
  if (!detail::well_posed(flow.K_p, flow.df_Ce_R)) return false;
  const double d_lambda = f / flow.denominator();
  // dy_⊥ = dL [2 G C (n² − I/3) + (K D + (2/3) p h) α]_⊥: the Lode term of the flow, the
  // dilatancy's change of p and the back-stress's hardening move y across n besides the strain.
  const Sym3 flow_drive = d_lambda * ((K * D + 2.0 / 3.0 * p * h) * start.alpha +
                                      (2.0 * G * C) * (flow.n2 - Sym3::Identity() * (1.0 / 3.0)));
  if (!tensor::all_finite(flow_drive)) return false;
  Sym3 direction = n;  // kept where the closed form does not apply
  relaxed_direction(distance, move, radius, radius, flow_drive, direction);
  const Sym3 R_dev = deviatoric_flow(flow, direction, direction * direction);
  Sym3 stress = trial.stress;
  return_stress(stress, flow, R_dev, d_lambda);
  if (!(tensor::mean(stress) > 0.0) || !tensor::all_finite(stress)) return false;
  end.stress = tensor::symmetrize(stress);
  // α along the relaxed direction, α + ΔL (2/3) h (α_θ^b − α) with the image on `direction`
  end.alpha = tensor::symmetrize(
      Sym3(trial.alpha + (d_lambda * 2.0 / 3.0 * h) * (flow.bound_coef * direction - trial.alpha)));
  // z and l as the cutting-plane iterate moves them: with c_z ≈ 500 the fabric changes by
  // O(1) of itself within a dilative sub-increment, and the midpoint's z : n must see that.
  M::advance_fabric_and_liquefaction(params, trial, end, flow, direction, p, d_lambda);
  relaxed.direction = direction;
  relaxed.valid = true;
  relaxed.d_lambda = d_lambda;
  return true;
}

/// Second pass of PlasticKernel::midpoint and relaxed_midpoint (M30): `end` enters as a predicted
/// end of the sub-increment (the first cutting-plane iterate from `trial`, the elastic step of
/// `d_strain` with the reversal rule applied, or the relaxed predictor) and is replaced by the
/// return with the elastic moduli and the flow frozen at the midpoint of `start` and `end`, ΔL
/// from f = 0 by Newton from `d_lambda_start`. With `relaxed` valid its direction replaces the
/// midpoint's n. False (and `end` unchanged) when that return does not converge.
///
/// The cutting plane takes n, R, h, D at the trial and the iterates: when the trial leaves the
/// narrow cone sideways (simple shear: |r − α| = sqrt(2/3) m, a few per cent) n at the trial is
/// rotated from the true path's, and that rotation is the sub-increment's leading error. At the
/// midpoint it is one order higher. The elastic part is taken at the midpoint too: in a plastic
/// step p moves by −K D ΔL, so 2G Δe with G at the trial's p would be off by O(h²) per
/// sub-increment. Deviatoric: s = s_0 + 2 G_m Δe. Volumetric: the plastic part of Δp is ΔL D times
/// the secant bulk modulus over the trial and the predicted end (the elastic part, in p_trial, is
/// exact).
template <class M>
bool midpoint_return(const typename M::Params& params, const typename M::State& start,
                     const typename M::State& trial, const Sym3& d_strain, typename M::State& end,
                     const LowStressCutoff& cutoff, double yield_tolerance, StepFlags& flags,
                     double d_lambda_start, const RelaxedFlow* relaxed) {
  const double cone = M::cone(params);
  const Sym3 stress_m = 0.5 * (start.stress + end.stress);
  const Sym3 alpha_m = 0.5 * (start.alpha + end.alpha);
  const double p = tensor::mean(stress_m);
  if (!(p > 0.0)) return false;
  const double sqrt_p = std::sqrt(p);
  // The relaxed direction replaces the midpoint's n (the midpoint still places p, α, e, z, l and
  // gives the rates), so the midpoint's own n is not formed then.
  const Sym3 distance = stress_m - p * (alpha_m + Sym3::Identity());
  const double distance_squared = distance.squaredNorm();
  if (!(distance_squared > 0.0)) return false;
  const bool use_relaxed = relaxed != nullptr && relaxed->valid;
  const Sym3 n =
      use_relaxed ? relaxed->direction : Sym3(distance * (1.0 / std::sqrt(distance_squared)));
  const typename M::Flow flow = M::midpoint_flow(params, start, end, trial.alpha_in, n, p, sqrt_p);
  const double G = flow.G();
  const Sym3 s_trial = tensor::deviator(start.stress) + (2.0 * G) * tensor::deviator(d_strain);
  const double p_trial = M::pressure(trial);
  const Sym3 R_dev = deviatoric_flow(flow, n, flow.n2);

  // σ(ΔL) = σ_trial − ΔL (2G R' + K D I), α(ΔL) = α_trial + ΔL a, a = (2/3) h (α_θ^b − α):
  // f(ΔL) = |s − p α| − k p is a scalar equation, solved by Newton from the cutting plane's
  // linearisation at the midpoint.
  const Sym3 shear_rate = (2.0 * G) * R_dev;
  const Sym3 hardening_rate = back_stress_rate(flow, n, alpha_m);
  const double p_end = M::pressure(end);
  if (!(p_end > 0.0)) return false;
  const double e_m = 0.5 * (start.void_ratio + end.void_ratio);
  const double pressure_rate =
      secant_bulk_modulus(params, e_m, std::sqrt(p_trial), std::sqrt(p_end)) * flow.D;
  if (!detail::well_posed(flow.K_p, flow.df_Ce_R)) return false;
  // Newton from ΔL = 0 (its first step is the linearisation at the midpoint with the exact
  // derivative along the line), or from the relaxed predictor's ΔL.
  double d_lambda = d_lambda_start;
  bool converged = false;
  for (int iteration = 0; iteration < 20; ++iteration) {
    const double p_l = p_trial - d_lambda * pressure_rate;
    const Sym3 alpha_l = trial.alpha + d_lambda * hardening_rate;
    const Sym3 v = s_trial - d_lambda * shear_rate - p_l * alpha_l;
    // Newton on g = |v|² − (k p)², which has the root of f = |v| − k p without a square root
    // per iteration; near the root g ≈ 2 k p f, so |f| ≤ 0.1 ε_f p is |g| ≤ 0.2 ε_f k p².
    const double radius = cone * p_l;
    const double residual = v.squaredNorm() - radius * radius;
    if (!std::isfinite(residual) || !(p_l > 0.0)) break;
    if (std::abs(residual) <= 0.2 * yield_tolerance * radius * p_l) {
      converged = true;
      break;
    }
    // dg/dΔL = 2 v : dv + 2 k² p K D
    const Sym3 dv = pressure_rate * alpha_l - shear_rate - p_l * hardening_rate;
    const double dg_half = v.cwiseProduct(dv).sum() + cone * radius * pressure_rate;
    if (!(dg_half < 0.0)) break;
    d_lambda -= 0.5 * residual / dg_half;
  }
  // On a large sub-increment the line σ_trial − ΔL (2G R' + K D I) can miss the moving cone
  // (n at the trial far from n at the midpoint): the caller keeps the cutting-plane result.
  if (!converged || !(d_lambda > 0.0)) return false;

  // n·n is symmetric only to round-off, and through the midpoint pass (unlike the cutting plane)
  // a skew part of σ and α would grow from sub-increment to sub-increment: the updates are
  // symmetrised. Only the fields a return changes (σ, α, z, e_eq^p, l) are written, on success.
  Sym3 stress = s_trial - d_lambda * tensor::symmetrize(shear_rate);
  stress.diagonal().array() += p_trial - d_lambda * pressure_rate;
  stress = tensor::symmetrize(stress);
  const Sym3 alpha =
      tensor::symmetrize(Sym3(trial.alpha + d_lambda * tensor::symmetrize(hardening_rate)));
  const double p_new = tensor::mean(stress);
  if (!(p_new > 0.0) || !tensor::all_finite(stress)) return false;
  const bool cut_off = cutoff.limit(stress, p_new);
  if (cut_off) {
    // Scaling σ at fixed α moves it off the surface: check, as the cutting plane's caller does.
    const double p_cut = tensor::mean(stress);
    const double f_cut =
        std::sqrt((stress - p_cut * (alpha + Sym3::Identity())).squaredNorm()) - cone * p_cut;
    if (!(std::abs(f_cut) <= yield_tolerance * cutoff.p_min)) return false;
  }
  // Otherwise σ and α are those of the last Newton iterate, where |f| ≤ 0.1 ε_f p.
  end.stress = stress;
  end.alpha = alpha;
  M::advance_fabric_and_liquefaction(params, trial, end, flow, n, p, d_lambda);
  end.eq_plastic_strain = trial.eq_plastic_strain + eq_plastic_strain_increment(d_lambda, R_dev);
  flags.cut_off = flags.cut_off || cut_off;
  return true;
}

namespace detail {
/// correct_drift on `current` in place, from its f = M::yield and p = M::pressure: `current`
/// becomes the corrected state, or stays as it was with Status::failed.
template <class M>
UpdateInfo correct_drift_in_place(const typename M::Params& params, typename M::State& current,
                                  double f, double p, const IntegrationOptions& options) {
  using State = typename M::State;
  UpdateInfo info;
  const double cone = M::cone(params);
  if (!(p > 0.0) || !std::isfinite(f)) {
    info.status = Status::failed;
    return info;
  }
  const State start = current;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (f <= options.yield_tolerance * p) {
      info.yield_ratio = std::max(f, 0.0) / p;
      info.plastic = iteration > 0;
      return info;
    }
    ++info.iterations;
    // f > 0 here: |s − p α| = f + k p > 0.
    const Sym3 n =
        (current.stress - p * (current.alpha + Sym3::Identity())) * (1.0 / (f + cone * p));
    const typename M::Flow flow = M::flow(params, current, current.alpha_in, n, p, std::sqrt(p));
    State candidate = current;
    const double denominator = flow.denominator();
    bool improved = false;
    double f_candidate = 0.0;
    if (denominator > 0.0 && std::isfinite(denominator)) {
      const double d_lambda = f / denominator;
      return_stress(candidate.stress, flow, deviatoric_flow(flow, n, flow.n2), d_lambda);
      harden_back_stress(candidate.alpha, flow, n, d_lambda);
      f_candidate = M::yield(params, candidate);
      improved = M::pressure(candidate) > 0.0 && std::abs(f_candidate) < std::abs(f);
    }
    if (!improved) {
      candidate = current;
      const Sym3 df_dsigma = yield_gradient(n, flow.alpha_n + cone);
      candidate.stress -= f / tensor::contract(df_dsigma, df_dsigma) * df_dsigma;
    }
    current = candidate;
    // The consistent correction's f is that of `current` already (the same state).
    f = improved ? f_candidate : M::yield(params, current);
    p = M::pressure(current);
    if (!(p > 0.0) || !std::isfinite(f)) break;
  }
  current = start;
  info.status = Status::failed;
  return info;
}
}  // namespace detail

/// Sloan et al. (2001) drift correction (M33) back to f ≈ 0 of a state that is no result of a
/// return (the continuum's averaged sub-zone states): consistent corrections σ −= L C^e:R, α += L
/// (2/3) h (α_θ^b − α), L = f / (∂f/∂σ:C^e:R + K_p), with the flow at the current point; where that
/// does not decrease |f|, the normal correction σ −= f ∂f/∂σ / |∂f/∂σ|² at fixed α. Status failed
/// (the state returned unchanged) when |f| ≤ ε_f p is not reached.
template <class M>
UpdateResult<typename M::State> correct_drift(const typename M::Params& params,
                                              const typename M::State& state,
                                              const IntegrationOptions& options) {
  UpdateResult<typename M::State> result{state, {}, Mat6::Zero()};
  result.info = detail::correct_drift_in_place<M>(params, result.state, M::yield(params, state),
                                                  M::pressure(state), options);
  return result;
}

}  // namespace liquefy::material
