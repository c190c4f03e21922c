#include "material/sanisand.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "material/integrator.hpp"
#include "material/linear_elastic.hpp"

namespace liquefy::material {
namespace {
const double kSqrt2over3 = std::sqrt(2.0 / 3.0);
const double kSqrt6 = std::sqrt(6.0);
/// Floor of (α − α_in) : n so h = b0 / (α − α_in) : n stays finite right after a reversal
/// (spec: "guard the denominator"); the response there is nearly elastic, as DM04 intends.
constexpr double kReversalDistanceFloor = 1e-10;
/// Relative size below which K_p + ∂f/∂σ:C^e:R counts as cancelled (ill-posed return).
constexpr double kIllPosedRatio = 1e-2;

double macaulay(double value) {
  return value > 0.0 ? value : 0.0;
}

/// A unit deviatoric direction when r − α vanishes (only reachable exactly on the cone's
/// axis, where f < 0 and the direction is not used by the return).
Sym3 axial_direction() {
  return tensor::from_components(-1.0, -1.0, 2.0, 0.0, 0.0, 0.0) / std::sqrt(6.0);
}

/// l after a plastic multiplier step Δλ of dl = k (1 − l)^n_l dλ, integrated exactly so
/// that l cannot pass 1 whatever the step size.
double grow_liquefaction_factor(double l, double rate, double n_l, double d_lambda) {
  const double kd = rate * d_lambda;
  if (kd <= 0.0) return l;
  const double one_minus = 1.0 - l;
  if (one_minus <= 0.0) return 1.0;
  if (n_l == 1.0) return 1.0 - one_minus * std::exp(-kd);
  if (n_l == 0.0) return std::min(1.0, l + kd);
  // (1 − l)^(1 − n) changes linearly in λ: (1 − l1)^(1−n) = (1 − l0)^(1−n) + (n − 1) k Δλ.
  const double base = std::pow(one_minus, 1.0 - n_l) + (n_l - 1.0) * kd;
  if (base <= 0.0) return 1.0;  // n_l < 1: the exact solution reaches 1 within the step
  return std::clamp(1.0 - std::pow(base, 1.0 / (1.0 - n_l)), 0.0, 1.0);
}
}  // namespace

double shear_modulus_coefficient(const SanisandParams& params, double void_ratio) {
  const double lever = 2.97 - void_ratio;
  return params.G0 * std::sqrt(params.p_at) * lever * lever / (1.0 + void_ratio);
}

double bulk_to_shear_ratio(const SanisandParams& params) {
  return 2.0 * (1.0 + params.nu) / (3.0 * (1.0 - 2.0 * params.nu));
}

double critical_void_ratio(const SanisandParams& params, double p) {
  return params.e_c0 - params.lambda_c * std::pow(p / params.p_at, params.xi);
}

double state_parameter(const SanisandParams& params, double void_ratio, double p) {
  return void_ratio - critical_void_ratio(params, p);
}

double lode_interpolation(double c, double cos3theta) {
  return 2.0 * c / ((1.0 + c) - (1.0 - c) * cos3theta);
}

double sf_factor(const SanisandParams& params, double p, double l) {
  if (!params.sf) return 1.0;
  const double p_r = p / params.p_th;
  const double base = 1.0 - macaulay(1.0 - p_r);
  // At p ≥ p_th (most of every cyclic path) the base is exactly 1, and pow(1, y) is exactly 1
  // for every y: skipping the libm call there leaves every result bitwise unchanged.
  if (base == 1.0) return 1.0 + params.f_l;
  return std::pow(base, params.x * l) + params.f_l;
}

double cyclic_pressure_factor(const SanisandParams& params, double p_in) {
  if (params.a == 0.0) return 1.0;
  return std::pow(p_in / params.p_inr, params.a);
}

double yield_function(const SanisandParams& params, const Sym3& stress, const Sym3& alpha) {
  const double p = tensor::mean(stress);
  const Sym3 s = tensor::deviator(stress);
  return tensor::norm(s - p * alpha) - kSqrt2over3 * params.m * p;
}

SanisandPoint evaluate(const SanisandParams& params, const SanisandState& state) {
  SanisandPoint pt;
  pt.p = tensor::mean(state.stress);
  const double sqrt_p = std::sqrt(pt.p);
  pt.G = shear_modulus_coefficient(params, state.void_ratio) * sqrt_p;
  pt.K = bulk_to_shear_ratio(params) * pt.G;

  const Sym3 r = tensor::deviator(state.stress) / pt.p;
  const Sym3 distance = r - state.alpha;
  const double distance_norm = tensor::norm(distance);
  pt.n = distance_norm > 0.0 ? Sym3(distance / distance_norm) : axial_direction();
  const Sym3 n2 = pt.n * pt.n;
  pt.tr_n3 = tensor::contract(n2, pt.n);
  pt.cos3theta = std::clamp(kSqrt6 * pt.tr_n3, -1.0, 1.0);
  pt.g = lode_interpolation(params.c, pt.cos3theta);
  pt.psi = state_parameter(params, state.void_ratio, pt.p);

  // α_θ^b, α_θ^d: images on the bounding and dilatancy surfaces along n.
  const double gM = pt.g * params.M;
  pt.alpha_b = kSqrt2over3 * (gM * std::exp(-params.n_b * pt.psi) - params.m) * pt.n;
  pt.alpha_d = kSqrt2over3 * (gM * std::exp(params.n_d * pt.psi) - params.m) * pt.n;

  // R' = B n − C (n² − I/3), B = 1 + (3/2)((1−c)/c) g cos3θ, C = 3 sqrt(3/2) ((1−c)/c) g.
  const double lode_weight = (1.0 - params.c) / params.c * pt.g;
  pt.B = 1.0 + 1.5 * lode_weight * pt.cos3theta;
  pt.C = 3.0 * std::sqrt(1.5) * lode_weight;
  pt.R_dev = pt.B * pt.n - pt.C * (n2 - Sym3::Identity() / 3.0);

  // Sf: h0 = h0' φ, A0 = A0' φ.
  pt.sf_factor = sf_factor(params, pt.p, state.liquefaction_factor);

  // D = A_d (α_θ^d − α) : n,  A_d = A0 (1 + <z : n>).
  pt.A_d = params.A0 * pt.sf_factor * (1.0 + macaulay(tensor::contract(state.fabric, pt.n)));
  pt.D = pt.A_d * tensor::contract(pt.alpha_d - state.alpha, pt.n);

  // h = b0 / ((α − α_in) : n),  b0 = G0 h0 (1 − c_h e) (p / p_at)^(−1/2).
  const double b0 = params.G0 * params.h0 * pt.sf_factor * (1.0 - params.c_h * state.void_ratio) *
                    std::sqrt(params.p_at) / sqrt_p;
  const double reversal_distance =
      std::max(tensor::contract(state.alpha - state.alpha_in, pt.n), kReversalDistanceFloor);
  pt.h = b0 / reversal_distance;
  // K_p = (2/3) p h (α_θ^b − α) : n
  pt.K_p = 2.0 / 3.0 * pt.p * pt.h * tensor::contract(pt.alpha_b - state.alpha, pt.n);

  // ∂f/∂σ = n − (1/3)(α : n + sqrt(2/3) m) I;  C^e : R = 2G R' + K D I.
  pt.n_alpha_coef = tensor::contract(state.alpha, pt.n) + kSqrt2over3 * params.m;
  pt.df_dsigma = pt.n - pt.n_alpha_coef / 3.0 * Sym3::Identity();
  pt.Ce_R = 2.0 * pt.G * pt.R_dev + pt.K * pt.D * Sym3::Identity();
  pt.df_Ce_R = 2.0 * pt.G * (pt.B - pt.C * pt.tr_n3) - pt.K * pt.D * pt.n_alpha_coef;
  return pt;
}

double loading_index_for_stress(const SanisandPoint& point, const Sym3& stress_increment) {
  return tensor::contract(point.df_dsigma, stress_increment) / point.K_p;
}

// --- integration traits --------------------------------------------------------------------
//
// The hot path of every update: one elastic predictor, one yield evaluation and (when
// plastic) about one cutting-plane correction per sub-increment. The correction evaluates
// only the scalars the return needs, using n : n = 1 and tr n = 0 so that the images
// α_θ^b, α_θ^d never become tensors: (α_θ^b − α) : n = sqrt(2/3)(g M e^(−n_b ψ) − m) − α : n.
// `evaluate` above builds the full point (tangent, drift correction, tests) from the same
// equations.

SanisandConstants::SanisandConstants(const SanisandParams& model)
    : params(&model),
      shear_factor(model.G0 * std::sqrt(model.p_at)),
      bulk_to_shear(bulk_to_shear_ratio(model)),
      inv_p_at(1.0 / model.p_at),
      b0_factor(model.G0 * model.h0 * std::sqrt(model.p_at)),
      lode_ratio((1.0 - model.c) / model.c),
      cone(kSqrt2over3 * model.m),
      inv_p_th(1.0 / model.p_th) {}

double SanisandConstants::cyclic_pressure_factor(double p_in) const {
  const auto bits = std::bit_cast<std::uint64_t>(p_in);
  if (bits != cached_p_in_bits_) {
    cached_p_cyc_ = material::cyclic_pressure_factor(*params, p_in);
    cached_p_in_bits_ = bits;
  }
  return cached_p_cyc_;
}

namespace {
/// (2.97 − e)² / (1 + e): the void-ratio part of G / (G0 sqrt(p_at) sqrt(p)).
double void_ratio_stiffness(double void_ratio) {
  const double lever = 2.97 - void_ratio;
  return lever * lever / (1.0 + void_ratio);
}

/// ψ = e − e_c with p / p_at as p · (1/p_at): the division sat on the chain p → pow → exp.
double state_parameter(const SanisandConstants& constants, double void_ratio, double p) {
  const SanisandParams& params = *constants.params;
  return void_ratio - params.e_c0 + params.lambda_c * std::pow(p * constants.inv_p_at, params.xi);
}

/// φ(p_r, l) as sf_factor(), with p_r = p · (1/p_th).
double sf_factor(const SanisandConstants& constants, double p, double l) {
  const SanisandParams& params = *constants.params;
  if (!params.sf) return 1.0;
  const double base = 1.0 - macaulay(1.0 - p * constants.inv_p_th);
  if (base == 1.0) return 1.0 + params.f_l;
  return std::pow(base, params.x * l) + params.f_l;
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
bool relaxed_direction(const Sym3& y0, const Sym3& move, double radius0, double radius,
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

/// The rates of the return at a state for a given loading direction n (the hot-path form of
/// evaluate(), with the constants precomputed): what a cutting-plane iterate and the relaxed
/// kernel's predictor both take.
struct ConeRates {
  double G, K;
  Sym3 n2;  ///< n n
  double tr_n3, cos3theta;
  double alpha_n;         ///< α : n
  double bound_coef;      ///< (α_θ^b) : n = sqrt(2/3) (g M e^(−n_b ψ) − m)
  double dilatancy_coef;  ///< (α_θ^d) : n
  double D, h, B, C, K_p;
  double df_Ce_R;  ///< ∂f/∂σ : C^e : R
};

/// `alpha_in` is passed apart from `state`: the relaxed predictor takes the start's rates with
/// the trial's α_in (after the reversal rule).
ConeRates cone_rates(const SanisandConstants& constants, const SanisandState& state,
                     const Sym3& alpha_in, const Sym3& n, double p, double sqrt_p) {
  const SanisandParams& params = *constants.params;
  ConeRates r;
  r.G = constants.shear_factor * void_ratio_stiffness(state.void_ratio) * sqrt_p;
  r.K = constants.bulk_to_shear * r.G;
  r.n2 = n * n;
  r.tr_n3 = r.n2.cwiseProduct(n).sum();
  r.cos3theta = std::clamp(kSqrt6 * r.tr_n3, -1.0, 1.0);
  const double g = lode_interpolation(params.c, r.cos3theta);
  const double psi = state_parameter(constants, state.void_ratio, p);
  r.alpha_n = state.alpha.cwiseProduct(n).sum();

  // (α_θ^b − α) : n and (α_θ^d − α) : n  (images along n, n : n = 1)
  const double gM = g * params.M;
  r.bound_coef = kSqrt2over3 * (gM * std::exp(-params.n_b * psi) - params.m);
  r.dilatancy_coef = kSqrt2over3 * (gM * std::exp(params.n_d * psi) - params.m);

  const double phi = sf_factor(constants, p, state.liquefaction_factor);
  // D = A_d (α_θ^d − α) : n,  A_d = A0 (1 + <z : n>)
  const double A_d = params.A0 * phi * (1.0 + macaulay(state.fabric.cwiseProduct(n).sum()));
  r.D = A_d * (r.dilatancy_coef - r.alpha_n);
  // h = b0 / ((α − α_in) : n),  b0 = G0 h0 (1 − c_h e) (p / p_at)^(−1/2)
  // (one division: b0 / sqrt(p) / ((α − α_in) : n) as b0 / (sqrt(p) (α − α_in) : n))
  const double reversal_distance =
      std::max(r.alpha_n - alpha_in.cwiseProduct(n).sum(), kReversalDistanceFloor);
  r.h = constants.b0_factor * phi * (1.0 - params.c_h * state.void_ratio) /
        (sqrt_p * reversal_distance);
  r.K_p = 2.0 / 3.0 * p * r.h * (r.bound_coef - r.alpha_n);

  // R' = B n − C (n² − I/3);  ∂f/∂σ : C^e : R = 2G (B − C tr n³) − K D (α : n + sqrt(2/3) m)
  const double lode_weight = constants.lode_ratio * g;
  r.B = 1.0 + 1.5 * lode_weight * r.cos3theta;
  r.C = 3.0 * std::sqrt(1.5) * lode_weight;
  r.df_Ce_R = 2.0 * r.G * (r.B - r.C * r.tr_n3) - r.K * r.D * (r.alpha_n + constants.cone);
  return r;
}
}  // namespace

double SanisandTraits::yield(const Params& constants, const State& state) {
  // f = |s − p α| − sqrt(2/3) m p, with s − p α = σ − p (α + I).
  const double p = tensor::mean(state.stress);
  const Sym3 distance = state.stress - p * (state.alpha + Sym3::Identity());
  return std::sqrt(distance.squaredNorm()) - constants.cone * p;
}

TrialMeasures SanisandTraits::trial_measures(const Params& constants, const State& state,
                                             const Sym3& d_strain, double p_rule,
                                             bool with_rotation) {
  const double p = tensor::mean(state.stress);
  const double G = constants.shear_factor * void_ratio_stiffness(state.void_ratio) * std::sqrt(p);
  const double K = constants.bulk_to_shear * G;
  const double volumetric = d_strain.trace();
  const Sym3 d_deviator = tensor::deviator(d_strain);
  const double deviatoric = tensor::norm(d_deviator);
  const double dp = K * volumetric;
  TrialMeasures measures;
  measures.stress_norm = std::sqrt(4.0 * G * G * deviatoric * deviatoric + 3.0 * dp * dp);
  if (!with_rotation) return measures;
  // The trial moves s − pα (α frozen) by 2G Δe − Δp α; only its part across n rotates n.
  const Sym3 move = (2.0 * G) * d_deviator - dp * state.alpha;
  // On the surface (|s − pα| = sqrt(2/3) m p) the part along n is move : n. Inside the cone the
  // direction of s − pα is set by the last few increments (on the axis, every initial state, it
  // is not defined) and says little about where the trial meets the cone: the projection fades
  // with |s − pα| / (sqrt(2/3) m p), so deep inside the whole move counts (a transition from the
  // axis in one large sub-increment is what the drained curve and the iso-error map are most
  // sensitive to), and the bound stays a smooth function of the state (no noisy direction).
  const Sym3 distance = state.stress - p * (state.alpha + Sym3::Identity());
  const double distance_norm = std::sqrt(distance.squaredNorm());
  const double along =
      move.cwiseProduct(distance).sum() / std::max(distance_norm, constants.cone * p);
  const double across = std::sqrt(std::max(move.squaredNorm() - along * along, 0.0));
  measures.rotation = across / (constants.cone * p_rule);
  return measures;
}

bool SanisandTraits::elastic_predictor(const Params& constants, State& state, const Sym3& d_strain,
                                       double p_min, StepFlags& flags) {
  const SanisandParams& params = *constants.params;
  const double p0 = tensor::mean(state.stress);
  const double sqrt_p0 = std::sqrt(p0);
  const double g_coef = constants.shear_factor * void_ratio_stiffness(state.void_ratio);
  const double k_coef = constants.bulk_to_shear * g_coef;
  const double volumetric = d_strain.trace();
  // sqrt(p_{n+1}) = sqrt(p_n) + (K_0 / 2) Δεv: exact for K ∝ sqrt(p) at fixed e.
  const double sqrt_p_exact = sqrt_p0 + 0.5 * k_coef * volumetric;
  double sqrt_p1 = sqrt_p_exact;
  if (sqrt_p_exact * std::abs(sqrt_p_exact) < p_min) {
    // The elastic path would leave p ≥ p_min (or cross zero): spec low-stress treatment.
    sqrt_p1 = std::sqrt(p_min);
    flags.cut_off = true;
  }
  // ds = 2G de with G ∝ sqrt(p) varying linearly along the step: the mean of sqrt(p).
  const double mean_sqrt_p = 0.5 * (sqrt_p0 + std::max(sqrt_p_exact, 0.0));
  const double shear_step = 2.0 * g_coef * mean_sqrt_p;
  const double p1 = sqrt_p1 * sqrt_p1;
  // σ1 = s0 + 2G Δe + p1 I, written as one pass over the components.
  const double diagonal_shift = p1 - p0 - shear_step * volumetric / 3.0;
  state.stress += shear_step * d_strain;
  state.stress.diagonal().array() += diagonal_shift;
  // Constant-volume paths (undrained triaxial, DSS) have Δεv = 0 exactly: exp(−0) is exactly 1,
  // so skipping the two libm calls there changes no bit of e or l.
  const bool volume_changes = volumetric != 0.0;
  state.void_ratio =
      (1.0 + state.void_ratio) * (volume_changes ? std::exp(-volumetric) : 1.0) - 1.0;
  if (volume_changes && params.sf && params.c_r > 0.0) {
    // dl = −c_r l |dεv| integrated exactly: l decays, never below 0.
    state.liquefaction_factor *= std::exp(-params.c_r * std::abs(volumetric));
  }
  return state.void_ratio > 0.0 && std::isfinite(p1) && tensor::all_finite(state.stress);
}

void SanisandTraits::begin_plastic(const Params& constants, const State& start, State& trial) {
  const SanisandParams& params = *constants.params;
  // n ∝ s − p α (p > 0), so the sign of (α − α_in) : n needs no normalisation.
  const double p = tensor::mean(trial.stress);
  const Sym3 scaled_distance = tensor::deviator(trial.stress) - p * start.alpha;
  if (tensor::contract(start.alpha - start.alpha_in, scaled_distance) > 0.0)
    return;  // same process
  const double distance_norm = tensor::norm(scaled_distance);
  if (!(distance_norm > 0.0)) return;
  const Sym3 n = scaled_distance / distance_norm;

  // Load reversal: α_in := f_α α_in* + (1 − f_α) α,  f_α = <1 − (e_eq^p / ē_eq^p)^n̄>.
  Sym3 alpha_in = start.alpha;
  if (params.overshooting) {
    const double f_alpha = macaulay(
        1.0 - std::pow(start.eq_plastic_strain / params.eq_plastic_strain_ref, params.n_bar));
    const Sym3 weighted = f_alpha * start.alpha_in_previous + (1.0 - f_alpha) * start.alpha;
    if (tensor::contract(start.alpha - weighted, n) > 0.0) alpha_in = weighted;
  }
  trial.alpha_in_previous = start.alpha_in;
  trial.alpha_in = alpha_in;
  trial.p_in = tensor::mean(start.stress);
  trial.eq_plastic_strain = 0.0;
}

bool SanisandTraits::plastic_correction(const Params& constants, State& state, double f,
                                        double p_min, StepFlags& flags) {
  const SanisandParams& params = *constants.params;
  const double p = tensor::mean(state.stress);
  const double sqrt_p = std::sqrt(p);

  // n = (r − α)/|r − α| = (s − p α)/|s − p α|; `f` is yield(state) (integrate_substep evaluates
  // it right before), so |s − p α| = f + sqrt(2/3) m p without a second square root.
  const Sym3 distance = state.stress - p * (state.alpha + Sym3::Identity());
  const double distance_norm = std::max(f + constants.cone * p, 0.0);
  const Sym3 n = distance_norm > 0.0 ? Sym3(distance * (1.0 / distance_norm)) : axial_direction();
  const ConeRates rates = cone_rates(constants, state, state.alpha_in, n, p, sqrt_p);
  const double G = rates.G, K = rates.K, D = rates.D, h = rates.h, B = rates.B, C = rates.C;
  const double K_p = rates.K_p, df_Ce_R = rates.df_Ce_R;
  const double bound_coef = rates.bound_coef;
  const Sym3& n2 = rates.n2;
  const double n_alpha_coef = rates.alpha_n + constants.cone;

  // ΔL = f / (∂f/∂σ : C^e : R + K_p)
  const double denominator = df_Ce_R + K_p;
  if (!std::isfinite(denominator)) return false;
  if (!(denominator > kIllPosedRatio * (std::abs(K_p) + std::abs(df_Ce_R)))) {
    // At or beyond the limit of strain controllability (strongly contractive D with a high K)
    // K_p and ∂f/∂σ:C^e:R cancel: ΔL is undetermined (or negative) and the iteration
    // diverges. Return along C^e : ∂f/∂σ with the internal variables frozen (Sloan's normal
    // correction) and say so in the status.
    const Sym3 df_dsigma = n - n_alpha_coef / 3.0 * Sym3::Identity();
    const Sym3 ce_df = 2.0 * G * n - K * n_alpha_coef * Sym3::Identity();
    state.stress -= f / tensor::contract(df_dsigma, ce_df) * ce_df;
    flags.normal_fallback = true;
    return tensor::mean(state.stress) > 0.0 && tensor::all_finite(state.stress);
  }
  const double d_lambda = f / denominator;

  const Sym3 R_dev = B * n - C * n2 + (C / 3.0) * Sym3::Identity();
  // σ −= ΔL C^e : R,  C^e : R = 2G R' + K D I
  state.stress -= (d_lambda * 2.0 * G) * R_dev;
  state.stress.diagonal().array() -= d_lambda * K * D;
  // dα = ΔL (2/3) h (α_θ^b − α)
  const double hardening = d_lambda * (2.0 / 3.0 * h);
  state.alpha += hardening * (bound_coef * n - state.alpha);
  // dz = −c_z <−dε_v^p> (z_max n + z), integrated exactly for frozen n (|z| ≤ z_max).
  const double plastic_volumetric = d_lambda * D;
  if (plastic_volumetric < 0.0) {
    const double decay = std::exp(params.c_z * plastic_volumetric);
    state.fabric = decay * state.fabric - ((1.0 - decay) * params.z_max) * n;
  }
  // e_eq^p += sqrt(2/3 de^p : de^p),  de^p = ΔL R'
  state.eq_plastic_strain += std::abs(d_lambda) * kSqrt2over3 * tensor::norm(R_dev);
  if (params.sf && d_lambda > 0.0 && p < params.p_th) {
    // dl = <L> p_cyc c_l <1 − p_r> (1 − l)^n_l  (zero at p ≥ p_th)
    const double rate =
        constants.cyclic_pressure_factor(state.p_in) * params.c_l * (1.0 - p * constants.inv_p_th);
    state.liquefaction_factor =
        grow_liquefaction_factor(state.liquefaction_factor, rate, params.n_l, d_lambda);
  }

  const double p_new = tensor::mean(state.stress);
  if (!(p_new > 0.0) || !tensor::all_finite(state.stress)) return false;
  if (p_new < p_min) {
    state.stress *= p_min / p_new;  // spec low-stress treatment: p := p_min keeping r
    flags.cut_off = true;
  }
  return true;
}

bool SanisandTraits::relaxed_prediction(const Params& constants, const State& start,
                                        const State& trial, double f, State& end,
                                        RelaxedFlow& flow) {
  const SanisandParams& params = *constants.params;
  const double p = tensor::mean(start.stress);
  const Sym3 distance = start.stress - p * (start.alpha + Sym3::Identity());
  const double distance_norm = std::sqrt(distance.squaredNorm());
  // y = s − pα at the start (σ − p(I + α) = s − pα) and its move by the trial, α frozen.
  const double p_trial = tensor::mean(trial.stress);
  const Sym3 move = trial.stress - p_trial * (start.alpha + Sym3::Identity()) - distance;
  const double radius = constants.cone * p;
  // The start's n is exact only on the cone; a start inside it (the sub-increment that
  // reaches the cone) is predicted by the cutting plane, and its direction is the relaxation
  // from where the trial meets the cone, without the flow's drive.
  if (!(distance_norm > 0.5 * constants.cone * p)) {
    flow.valid = relaxed_direction(distance, move, radius, radius, Sym3::Zero(), flow.direction);
    return false;
  }
  const Sym3 n = distance * (1.0 / distance_norm);
  // α_in of the trial: the reversal rule has run.
  const ConeRates rates = cone_rates(constants, start, trial.alpha_in, n, p, std::sqrt(p));
  const double G = rates.G, K = rates.K, D = rates.D, h = rates.h, B = rates.B, C = rates.C;
  const double K_p = rates.K_p, df_Ce_R = rates.df_Ce_R;
  const double bound_coef = rates.bound_coef;
  const Sym3& n2 = rates.n2;
  const double denominator = df_Ce_R + K_p;
  if (!(denominator > kIllPosedRatio * (std::abs(K_p) + std::abs(df_Ce_R)))) return false;
  const double d_lambda = f / denominator;
  // dy_⊥ = dL [2 G C (n² − I/3) + (K D + (2/3) p h) α]_⊥: the Lode term of the flow, the
  // dilatancy's change of p and the back-stress's hardening move y across n besides the strain.
  const Sym3 flow_drive = d_lambda * ((K * D + 2.0 / 3.0 * p * h) * start.alpha +
                                      (2.0 * G * C) * (n2 - Sym3::Identity() * (1.0 / 3.0)));
  if (!tensor::all_finite(flow_drive)) return false;
  Sym3 direction = n;  // kept where the closed form does not apply
  relaxed_direction(distance, move, radius, radius, flow_drive, direction);
  const Sym3 R_dev = B * direction - C * (direction * direction) + (C / 3.0) * Sym3::Identity();
  Sym3 stress = trial.stress - (d_lambda * 2.0 * G) * R_dev;
  stress.diagonal().array() -= d_lambda * K * D;
  if (!(tensor::mean(stress) > 0.0) || !tensor::all_finite(stress)) return false;
  end.stress = tensor::symmetrize(stress);
  end.alpha = tensor::symmetrize(
      Sym3(trial.alpha + (d_lambda * 2.0 / 3.0 * h) * (bound_coef * direction - trial.alpha)));
  // z and l as the cutting-plane iterate moves them: with c_z ≈ 500 the fabric changes by
  // O(1) of itself within a dilative sub-increment, and the midpoint's z : n must see that.
  const double plastic_volumetric = d_lambda * D;
  if (plastic_volumetric < 0.0) {
    const double decay = std::exp(params.c_z * plastic_volumetric);
    end.fabric = decay * trial.fabric - ((1.0 - decay) * params.z_max) * direction;
  }
  if (params.sf && d_lambda > 0.0 && p < params.p_th) {
    const double rate =
        constants.cyclic_pressure_factor(trial.p_in) * params.c_l * (1.0 - p * constants.inv_p_th);
    end.liquefaction_factor =
        grow_liquefaction_factor(trial.liquefaction_factor, rate, params.n_l, d_lambda);
  }
  flow.direction = direction;
  flow.valid = true;
  flow.d_lambda = d_lambda;
  return true;
}

bool SanisandTraits::midpoint_correction(const Params& constants, const State& start,
                                         const State& trial, const Sym3& d_strain, State& end,
                                         double p_min, double yield_tolerance, StepFlags& flags,
                                         Lag* lag, double d_lambda_start, const RelaxedFlow* flow) {
  const SanisandParams& params = *constants.params;
  // The cutting plane takes n, R, h, D at the trial and the iterates: when the trial leaves
  // the narrow cone sideways (simple shear: |r − α| = sqrt(2/3) m, a few per cent) n at the
  // trial is rotated from the true path's, and that rotation is the sub-increment's leading
  // error (docs/material.md, "Local error of a sub-increment"). The flow quantities are taken
  // at the midpoint of the start and the predicted end instead; ΔL follows from f = 0.
  const Sym3 stress_m = 0.5 * (start.stress + end.stress);
  const Sym3 alpha_m = 0.5 * (start.alpha + end.alpha);
  const double e_m = 0.5 * (start.void_ratio + end.void_ratio);
  const double l_m = 0.5 * (start.liquefaction_factor + end.liquefaction_factor);
  const double p = tensor::mean(stress_m);
  if (!(p > 0.0)) return false;
  const double sqrt_p = std::sqrt(p);
  const double G = constants.shear_factor * void_ratio_stiffness(e_m) * sqrt_p;
  const double K = constants.bulk_to_shear * G;

  // Relaxed-direction kernel: the flow direction of the rotation integrated over the
  // sub-increment replaces the midpoint's n (the midpoint state still places p, α, e, z, l and
  // gives the rates; taking the direction again with the midpoint's G and radius changed
  // nothing measurable: docs/material.md), so the midpoint's own n is not formed.
  const Sym3 distance = stress_m - p * (alpha_m + Sym3::Identity());
  const double distance_squared = distance.squaredNorm();
  if (!(distance_squared > 0.0)) return false;
  const bool relaxed = flow != nullptr && flow->valid;
  const Sym3 n = relaxed ? flow->direction : Sym3(distance * (1.0 / std::sqrt(distance_squared)));
  const Sym3 s_trial = tensor::deviator(start.stress) + (2.0 * G) * tensor::deviator(d_strain);
  const double p_trial = tensor::mean(trial.stress);
  const Sym3 n2 = n * n;
  const double tr_n3 = n2.cwiseProduct(n).sum();
  const double cos3theta = std::clamp(kSqrt6 * tr_n3, -1.0, 1.0);
  const double g = lode_interpolation(params.c, cos3theta);
  const double psi = state_parameter(constants, e_m, p);
  const double alpha_n = alpha_m.cwiseProduct(n).sum();
  const double gM = g * params.M;
  const double bound_coef = kSqrt2over3 * (gM * std::exp(-params.n_b * psi) - params.m);
  const double dilatancy_coef = kSqrt2over3 * (gM * std::exp(params.n_d * psi) - params.m);
  const double phi = sf_factor(constants, p, l_m);
  const Sym3 fabric_m = 0.5 * (start.fabric + end.fabric);
  const double A_d = params.A0 * phi * (1.0 + macaulay(fabric_m.cwiseProduct(n).sum()));
  const double D = A_d * (dilatancy_coef - alpha_n);
  const double reversal_distance =
      std::max(alpha_n - trial.alpha_in.cwiseProduct(n).sum(), kReversalDistanceFloor);
  const double h =
      constants.b0_factor * phi * (1.0 - params.c_h * e_m) / (sqrt_p * reversal_distance);
  const double lode_weight = constants.lode_ratio * g;
  const double B = 1.0 + 1.5 * lode_weight * cos3theta;
  const double C = 3.0 * std::sqrt(1.5) * lode_weight;
  const Sym3 R_dev = B * n - C * n2 + (C / 3.0) * Sym3::Identity();

  // σ(ΔL) = σ_trial − ΔL (2G R' + K D I), α(ΔL) = α_trial + ΔL a, a = (2/3) h (α_θ^b − α):
  // f(ΔL) = |s − p α| − sqrt(2/3) m p is a scalar equation, solved by Newton from the
  // cutting plane's linearisation at the midpoint.
  const Sym3 shear_rate = (2.0 * G) * R_dev;
  const Sym3 hardening_rate = (2.0 / 3.0 * h) * (bound_coef * n - alpha_m);
  // The elastic part is taken at the midpoint too. The exact elastic predictor integrates
  // sqrt(p) along the *elastic* path, but in a plastic step p moves by −K D ΔL (undrained
  // triaxial: tens of kPa per cycle), so 2G Δe with G at the trial's p is off by
  // 2 (G_m − G_trial) Δe = O(h²) per sub-increment: a first-order global error, independent of
  // the rotation of n (cyclic triaxial DM04 at one sub-increment per 1e-5 increment: 2.3e-4 p0
  // off an accurate path; 7e-6 with the midpoint modulus; docs/material.md). Deviatoric:
  // s = s_0 + 2 G_m Δe. Volumetric: sqrt(p) changes by (K/(2 sqrt p))(Δεv − ΔL D) at fixed e,
  // so the plastic part of Δp is ΔL D times K at the mean of sqrt(p) over the trial and the
  // predicted end (the elastic part, in p_trial, is exact).
  const double p_end = tensor::mean(end.stress);
  if (!(p_end > 0.0)) return false;
  const double pressure_rate = constants.bulk_to_shear * constants.shear_factor *
                               void_ratio_stiffness(e_m) * 0.5 *
                               (std::sqrt(p_trial) + std::sqrt(p_end)) * D;
  const double K_p = 2.0 / 3.0 * p * h * (bound_coef - alpha_n);
  const double df_Ce_R = 2.0 * G * (B - C * tr_n3) - K * D * (alpha_n + constants.cone);
  const double denominator = df_Ce_R + K_p;
  if (!(denominator > kIllPosedRatio * (std::abs(K_p) + std::abs(df_Ce_R)))) return false;
  // Newton from ΔL = 0, or from the lagged predictor's ΔL (O(h²) off the root): its first step
  // from 0 is the linearisation at the midpoint with the exact derivative along the line (no
  // separate evaluation of f at the trial).
  double d_lambda = d_lambda_start;
  bool converged = false;
  for (int iteration = 0; iteration < 20; ++iteration) {
    const double p_l = p_trial - d_lambda * pressure_rate;
    const Sym3 alpha_l = trial.alpha + d_lambda * hardening_rate;
    const Sym3 v = s_trial - d_lambda * shear_rate - p_l * alpha_l;
    // Newton on g = |v|² − (sqrt(2/3) m p)², which has the root of f = |v| − sqrt(2/3) m p
    // without a square root per iteration (the iteration is latency-bound); near the root
    // g ≈ 2 sqrt(2/3) m p f, so |f| ≤ 0.1 ε_f p is |g| ≤ 0.2 ε_f sqrt(2/3) m p².
    const double radius = constants.cone * p_l;
    const double residual = v.squaredNorm() - radius * radius;
    if (!std::isfinite(residual) || !(p_l > 0.0)) break;
    if (std::abs(residual) <= 0.2 * yield_tolerance * radius * p_l) {
      converged = true;
      break;
    }
    // dg/dΔL = 2 v : dv + 2 (sqrt(2/3) m)² p K D
    const Sym3 dv = pressure_rate * alpha_l - shear_rate - p_l * hardening_rate;
    const double dg_half = v.cwiseProduct(dv).sum() + constants.cone * radius * pressure_rate;
    if (!(dg_half < 0.0)) break;
    d_lambda -= 0.5 * residual / dg_half;
  }
  // On a large sub-increment the line σ_trial − ΔL (2G R' + K D I) can miss the moving cone
  // (n at the trial far from n at the midpoint): the caller keeps the cutting-plane result.
  // (Taking the cutting plane's ΔL plus a drift correction instead was measured to be far
  // worse on the cyclic DSS: docs/material.md.)
  if (!converged || !(d_lambda > 0.0)) return false;

  // n·n evaluated with fused multiply-adds is symmetric only to round-off, and through the
  // midpoint pass (unlike the cutting plane) a skew part of σ and α grows from sub-increment to
  // sub-increment (1e-13 → 65 Pa over the 512 sub-increments of a random 1 % increment, where
  // f then missed ε_f p): the updates are symmetrised.
  // The result is built in locals, not in a copy of `trial`: `end`, the cutting-plane iterate
  // from `trial`, differs from `trial` only in the five fields a return changes (σ, α, z,
  // e_eq^p, l), and only those are written, on success.
  Sym3 stress = s_trial - d_lambda * tensor::symmetrize(shear_rate);
  stress.diagonal().array() += p_trial - d_lambda * pressure_rate;
  stress = tensor::symmetrize(stress);
  const Sym3 alpha =
      tensor::symmetrize(Sym3(trial.alpha + d_lambda * tensor::symmetrize(hardening_rate)));
  const double plastic_volumetric = d_lambda * D;
  const double p_new = tensor::mean(stress);
  if (!(p_new > 0.0) || !tensor::all_finite(stress)) return false;
  bool cut_off = false;
  if (p_new < p_min) {
    stress *= p_min / p_new;
    cut_off = true;
    // Scaling σ at fixed α moves it off the surface: check, as the cutting plane's caller does.
    const double p_cut = tensor::mean(stress);
    const double f_cut = std::sqrt((stress - p_cut * (alpha + Sym3::Identity())).squaredNorm()) -
                         constants.cone * p_cut;
    if (!(std::abs(f_cut) <= yield_tolerance * p_min)) return false;
  }
  // Otherwise σ and α are those of the last Newton iterate, where |f| ≤ 0.1 ε_f p.
  end.stress = stress;
  end.alpha = alpha;
  end.fabric = trial.fabric;
  if (plastic_volumetric < 0.0) {
    const double decay = std::exp(params.c_z * plastic_volumetric);
    end.fabric = decay * trial.fabric - ((1.0 - decay) * params.z_max) * n;
  }
  end.eq_plastic_strain = trial.eq_plastic_strain + d_lambda * kSqrt2over3 * tensor::norm(R_dev);
  end.liquefaction_factor = trial.liquefaction_factor;
  if (params.sf && p < params.p_th) {
    const double rate =
        constants.cyclic_pressure_factor(trial.p_in) * params.c_l * (1.0 - p * constants.inv_p_th);
    end.liquefaction_factor =
        grow_liquefaction_factor(trial.liquefaction_factor, rate, params.n_l, d_lambda);
  }
  flags.cut_off = flags.cut_off || cut_off;
  if (lag != nullptr && params.sf) {
    lag->p_in = std::numeric_limits<double>::quiet_NaN();  // no p_in matches: never read
  } else if (lag != nullptr) {
    const double inv_d_lambda = 1.0 / d_lambda;
    lag->stress_rate = tensor::symmetrize(shear_rate);
    lag->stress_rate.diagonal().array() += pressure_rate;
    lag->alpha_rate = tensor::symmetrize(hardening_rate);
    lag->fabric_rate = (end.fabric - trial.fabric) * inv_d_lambda;
    lag->liquefaction_rate = (end.liquefaction_factor - trial.liquefaction_factor) * inv_d_lambda;
    lag->denominator = denominator;
    lag->alpha_in = trial.alpha_in;
    lag->p_in = trial.p_in;
  }
  return true;
}

bool SanisandTraits::lagged_prediction(const Params& constants, const Lag& lag, const State& trial,
                                       double f, State& end, double& d_lambda) {
  const SanisandParams& params = *constants.params;
  // The rates are one sub-increment old, an O(h) lag: the predicted end is O(h²) off, as the
  // first cutting-plane iterate is, and the midpoint it places stays O(h²) accurate. Across a
  // load reversal h = b0 / ((α − α_in) : n) jumps, so the rates are not reused there.
  if (trial.p_in != lag.p_in || trial.alpha_in != lag.alpha_in) return false;
  // Not for Sf models (the option leaves their results those of the default): below
  // p_th φ = p_r^(x l) and l change by orders of magnitude over a few sub-increments of the
  // liquefied state (the lag there moved the Sf DSS 9 times further from the accurate
  // reference), and above it the liquefied path turns a 1e-5 p0 difference before liquefaction
  // into 1e-2 p0 and sub-step counts 1.7 times apart on the 40-cycle DSS (docs/material.md,
  // "Lagged-rate predictor").
  if (params.sf) return false;
  d_lambda = f / lag.denominator;
  Sym3 stress = trial.stress - d_lambda * lag.stress_rate;
  if (!(d_lambda > 0.0) || !(tensor::mean(stress) > 0.0) || !tensor::all_finite(stress))
    return false;
  end.stress = stress;
  end.alpha = trial.alpha + d_lambda * lag.alpha_rate;
  end.fabric = trial.fabric + d_lambda * lag.fabric_rate;
  end.liquefaction_factor =
      std::clamp(trial.liquefaction_factor + d_lambda * lag.liquefaction_rate, 0.0, 1.0);
  return true;
}

Mat6 SanisandTraits::elastic_tangent(const Params& constants, const State& state) {
  const double G = constants.shear_factor * void_ratio_stiffness(state.void_ratio) *
                   std::sqrt(tensor::mean(state.stress));
  return elastic_stiffness(constants.bulk_to_shear * G, G);
}

Mat6 SanisandTraits::elastoplastic_tangent(const Params& constants, const State& state) {
  const SanisandPoint pt = evaluate(*constants.params, state);
  const Mat6 elastic = elastic_stiffness(pt.K, pt.G);
  const double denominator = pt.K_p + pt.df_Ce_R;
  if (!(denominator > 0.0) || !std::isfinite(denominator)) return elastic;
  // C^ep = C^e − (C^e:R) ⊗ (∂f/∂σ : C^e) / (K_p + ∂f/∂σ : C^e : R)
  const Voigt6 ce_r = tensor::to_voigt_stress(pt.Ce_R);
  const Sym3 ce_df = 2.0 * pt.G * pt.n - pt.K * pt.n_alpha_coef * Sym3::Identity();
  const Voigt6 df_ce = tensor::to_voigt_stress(ce_df);
  return elastic - ce_r * df_ce.transpose() / denominator;
}

UpdateResult<SanisandState> update(const SanisandParams& params, const SanisandState& start,
                                   const Sym3& strain_increment,
                                   const IntegrationOptions& options) {
  const SanisandConstants constants(params);
  return integrate<SanisandTraits>(constants, start, strain_increment, options, params.p_at);
}

SanisandState sanisand_initial_state(const SanisandParams& params, const Sym3& stress,
                                     double void_ratio) {
  const double p = tensor::mean(stress);
  if (!tensor::all_finite(stress) || !(p > 0.0)) {
    throw input_error("the initial mean effective stress must be positive (compression positive)",
                      {.key = "p", .value = std::to_string(p), .allowed = "> 0 Pa"});
  }
  if (!(void_ratio > 0.0) || !std::isfinite(void_ratio)) {
    throw input_error("the initial void ratio must be positive",
                      {.key = "e0", .value = std::to_string(void_ratio), .allowed = "> 0"});
  }
  SanisandState state;
  state.stress = tensor::symmetrize(stress);
  state.void_ratio = void_ratio;
  // Stage switch: α at the current stress ratio puts the stress on the cone's axis (f < 0).
  state.alpha = tensor::deviator(state.stress) / p;
  state.alpha_in = state.alpha;
  state.alpha_in_previous = state.alpha;
  state.fabric = Sym3::Zero();
  state.p_in = p;
  state.eq_plastic_strain = 0.0;
  state.liquefaction_factor = 0.0;
  if (yield_function(params, state.stress, state.alpha) > 0.0) {
    throw input_error("initial state outside the yield surface", {.key = "stress"});
  }
  return state;
}

double void_ratio_from_relative_density(const SanisandParams& params, double relative_density) {
  if (!(relative_density >= 0.0 && relative_density <= 1.0)) {
    throw input_error("relative density out of range", {.key = "relative_density",
                                                        .value = std::to_string(relative_density),
                                                        .allowed = "[0, 1]"});
  }
  return params.e_max - relative_density * (params.e_max - params.e_min);
}

UpdateResult<SanisandState> drift_correct(const SanisandParams& params, const SanisandState& state,
                                          const IntegrationOptions& options) {
  UpdateResult<SanisandState> result{state, {}, Mat6::Zero()};
  SanisandState current = state;
  double f = yield_function(params, current.stress, current.alpha);
  double p = tensor::mean(current.stress);
  if (!(p > 0.0) || !std::isfinite(f)) {
    result.info.status = Status::failed;
    return result;
  }
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (f <= options.yield_tolerance * p) {
      result.state = current;
      result.info.yield_ratio = std::max(f, 0.0) / p;
      result.info.plastic = iteration > 0;
      return result;
    }
    ++result.info.iterations;
    const SanisandPoint pt = evaluate(params, current);
    SanisandState candidate = current;
    const double denominator = pt.df_Ce_R + pt.K_p;
    bool improved = false;
    if (denominator > 0.0 && std::isfinite(denominator)) {
      const double d_lambda = f / denominator;
      candidate.stress -= d_lambda * pt.Ce_R;
      candidate.alpha += d_lambda * (2.0 / 3.0 * pt.h) * (pt.alpha_b - current.alpha);
      const double f_candidate = yield_function(params, candidate.stress, candidate.alpha);
      improved = tensor::mean(candidate.stress) > 0.0 && std::abs(f_candidate) < std::abs(f);
    }
    if (!improved) {
      // Normal correction σ − L ∂f/∂σ with α fixed, L = f / (∂f/∂σ : ∂f/∂σ).
      candidate = current;
      candidate.stress -= f / tensor::contract(pt.df_dsigma, pt.df_dsigma) * pt.df_dsigma;
    }
    current = candidate;
    f = yield_function(params, current.stress, current.alpha);
    p = tensor::mean(current.stress);
    if (!(p > 0.0) || !std::isfinite(f)) break;
  }
  result.info.status = Status::failed;
  return result;
}

}  // namespace liquefy::material
