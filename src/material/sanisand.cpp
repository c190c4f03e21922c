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
/// (M17); the response there is nearly elastic, as DM04 intends.
constexpr double kReversalDistanceFloor = 1e-10;

double macaulay(double value) {
  return value > 0.0 ? value : 0.0;
}
}  // namespace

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

double SanisandConstants::liquefaction_power(double one_minus_l) const {
  const auto bits = std::bit_cast<std::uint64_t>(one_minus_l);
  if (bits != cached_one_minus_l_bits_) {
    cached_liquefaction_power_ = std::pow(one_minus_l, 1.0 - params->n_l);
    cached_one_minus_l_bits_ = bits;
  }
  return cached_liquefaction_power_;
}

// --- elasticity ------------------------------------------------------------------------------

double void_ratio_stiffness(double void_ratio) {
  const double lever = 2.97 - void_ratio;
  return lever * lever / (1.0 + void_ratio);
}

double shear_modulus_coefficient(const SanisandConstants& constants, double void_ratio) {
  return constants.shear_factor * void_ratio_stiffness(void_ratio);
}

double bulk_to_shear_ratio(const SanisandParams& params) {
  return 2.0 * (1.0 + params.nu) / (3.0 * (1.0 - 2.0 * params.nu));
}

ElasticModuli elastic_moduli(const SanisandConstants& constants, double void_ratio, double sqrt_p) {
  const double G = shear_modulus_coefficient(constants, void_ratio) * sqrt_p;
  return {G, constants.bulk_to_shear * G};
}

double secant_bulk_modulus(const SanisandConstants& constants, double void_ratio, double sqrt_p_a,
                           double sqrt_p_b) {
  return constants.bulk_to_shear * constants.shear_factor * void_ratio_stiffness(void_ratio) * 0.5 *
         (sqrt_p_a + sqrt_p_b);
}

double void_ratio_after(double void_ratio, double volumetric_strain) {
  // Constant-volume paths (undrained triaxial, DSS) have Δεv = 0 exactly: exp(−0) is exactly 1,
  // so skipping the libm call there changes no bit of e.
  return (1.0 + void_ratio) * (volumetric_strain != 0.0 ? std::exp(-volumetric_strain) : 1.0) - 1.0;
}

// --- critical state --------------------------------------------------------------------------

double critical_void_ratio_drop(const SanisandConstants& constants, double p) {
  const SanisandParams& params = *constants.params;
  return params.lambda_c * std::pow(p * constants.inv_p_at, params.xi);
}

double critical_void_ratio(const SanisandConstants& constants, double p) {
  return constants.params->e_c0 - critical_void_ratio_drop(constants, p);
}

double state_parameter(const SanisandConstants& constants, double void_ratio, double p) {
  // e − e_c = e − e_c0 + λc (p/p_at)^ξ, summed in that order.
  return void_ratio - constants.params->e_c0 + critical_void_ratio_drop(constants, p);
}

// --- yield surface, Lode angle, images -------------------------------------------------------

double yield_function(const SanisandConstants& constants, const Sym3& stress, const Sym3& alpha) {
  // s − p α = σ − p (α + I)
  const double p = tensor::mean(stress);
  const Sym3 distance = stress - p * (alpha + Sym3::Identity());
  return std::sqrt(distance.squaredNorm()) - constants.cone * p;
}

Sym3 loading_direction(const SanisandConstants&, const Sym3& stress, const Sym3& alpha) {
  const double p = tensor::mean(stress);
  const Sym3 distance = stress - p * (alpha + Sym3::Identity());
  const double distance_norm = std::sqrt(distance.squaredNorm());
  // r = α exactly is the cone's axis (f < 0), where no return needs n: any unit deviator.
  if (!(distance_norm > 0.0))
    return tensor::from_components(-1.0, -1.0, 2.0, 0.0, 0.0, 0.0) / std::sqrt(6.0);
  return distance * (1.0 / distance_norm);
}

Sym3 yield_gradient(const Sym3& n, double n_alpha_coef) {
  return n - n_alpha_coef / 3.0 * Sym3::Identity();
}

Sym3 elastic_yield_gradient(const ElasticModuli& moduli, const Sym3& n, double n_alpha_coef) {
  return 2.0 * moduli.G * n - moduli.K * n_alpha_coef * Sym3::Identity();
}

double lode_cos3theta(double tr_n3) {
  return std::clamp(kSqrt6 * tr_n3, -1.0, 1.0);
}

double lode_interpolation(double c, double cos3theta) {
  return 2.0 * c / ((1.0 + c) - (1.0 - c) * cos3theta);
}

double bounding_image(const SanisandParams& params, double g, double psi) {
  return kSqrt2over3 * (g * params.M * std::exp(-params.n_b * psi) - params.m);
}

double dilatancy_image(const SanisandParams& params, double g, double psi) {
  return kSqrt2over3 * (g * params.M * std::exp(params.n_d * psi) - params.m);
}

// --- the semifluidized extension -------------------------------------------------------------

double sf_factor(const SanisandConstants& constants, double p, double l) {
  const SanisandParams& params = *constants.params;
  if (!params.sf) return 1.0;
  const double base = 1.0 - macaulay(1.0 - p * constants.inv_p_th);
  // At p ≥ p_th (most of every cyclic path) the base is exactly 1, and pow(1, y) is exactly 1
  // for every y: skipping the libm call there leaves every result bitwise unchanged.
  if (base == 1.0) return 1.0 + params.f_l;
  return std::pow(base, params.x * l) + params.f_l;
}

double cyclic_pressure_factor(const SanisandParams& params, double p_in) {
  if (params.a == 0.0) return 1.0;
  return std::pow(p_in / params.p_inr, params.a);
}

namespace {
/// grow_liquefaction_factor with (1 − l)^(1 − n_l) from `power`.
template <class Power>
double grow_liquefaction_factor_with(double l, double rate, double n_l, double d_lambda,
                                     const Power& power) {
  const double kd = rate * d_lambda;
  if (kd <= 0.0) return l;
  const double one_minus = 1.0 - l;
  if (one_minus <= 0.0) return 1.0;
  if (n_l == 1.0) return 1.0 - one_minus * std::exp(-kd);
  if (n_l == 0.0) return std::min(1.0, l + kd);
  // (1 − l)^(1 − n) changes linearly in λ: (1 − l1)^(1−n) = (1 − l0)^(1−n) + (n − 1) k Δλ.
  const double base = power(one_minus) + (n_l - 1.0) * kd;
  if (base <= 0.0) return 1.0;  // n_l < 1: the exact solution reaches 1 within the step
  return std::clamp(1.0 - std::pow(base, 1.0 / (1.0 - n_l)), 0.0, 1.0);
}
}  // namespace

double grow_liquefaction_factor(double l, double rate, double n_l, double d_lambda) {
  return grow_liquefaction_factor_with(
      l, rate, n_l, d_lambda, [n_l](double one_minus) { return std::pow(one_minus, 1.0 - n_l); });
}

double liquefaction_factor_after_loading(const SanisandConstants& constants, double l, double p,
                                         double p_in, double d_lambda) {
  const SanisandParams& params = *constants.params;
  if (!(params.sf && d_lambda > 0.0 && p < params.p_th)) return l;
  // k = p_cyc c_l <1 − p_r> (p < p_th here)
  const double rate =
      constants.cyclic_pressure_factor(p_in) * params.c_l * (1.0 - p * constants.inv_p_th);
  return grow_liquefaction_factor_with(
      l, rate, params.n_l, d_lambda,
      [&constants](double one_minus) { return constants.liquefaction_power(one_minus); });
}

double liquefaction_factor_after_volume_change(const SanisandParams& params, double l,
                                               double volumetric_strain) {
  if (!(volumetric_strain != 0.0 && params.sf && params.c_r > 0.0)) return l;
  return l * std::exp(-params.c_r * std::abs(volumetric_strain));
}

// --- fabric, flow rule, hardening ------------------------------------------------------------

void dilate_fabric(const SanisandParams& params, Sym3& fabric, const Sym3& n,
                   double plastic_volumetric) {
  if (!(plastic_volumetric < 0.0)) return;
  const double decay = std::exp(params.c_z * plastic_volumetric);
  fabric = decay * fabric - ((1.0 - decay) * params.z_max) * n;
}

double eq_plastic_strain_increment(double d_lambda, const Sym3& R_dev) {
  return std::abs(d_lambda) * kSqrt2over3 * tensor::norm(R_dev);
}

SanisandFlow plastic_flow(const SanisandConstants& constants, const SanisandFlowPoint& point,
                          const Sym3& n, double p, double sqrt_p) {
  const SanisandParams& params = *constants.params;
  SanisandFlow r;
  r.moduli = elastic_moduli(constants, point.void_ratio, sqrt_p);
  r.n2 = n * n;
  r.tr_n3 = r.n2.cwiseProduct(n).sum();
  r.cos3theta = lode_cos3theta(r.tr_n3);
  const double g = lode_interpolation(params.c, r.cos3theta);
  const double psi = state_parameter(constants, point.void_ratio, p);
  r.alpha_n = point.alpha.cwiseProduct(n).sum();
  r.bound_coef = bounding_image(params, g, psi);
  r.dilatancy_coef = dilatancy_image(params, g, psi);
  r.sf_factor = sf_factor(constants, p, point.liquefaction_factor);
  const double A_d = params.A0 * r.sf_factor * (1.0 + macaulay(point.fabric.cwiseProduct(n).sum()));
  r.D = A_d * (r.dilatancy_coef - r.alpha_n);
  // (one division: b0 / sqrt(p) / ((α − α_in) : n) as b0 / (sqrt(p) (α − α_in) : n))
  const double reversal_distance =
      std::max(r.alpha_n - point.alpha_in.cwiseProduct(n).sum(), kReversalDistanceFloor);
  r.h = constants.b0_factor * r.sf_factor * (1.0 - params.c_h * point.void_ratio) /
        (sqrt_p * reversal_distance);
  r.K_p = 2.0 / 3.0 * p * r.h * (r.bound_coef - r.alpha_n);
  const double lode_weight = constants.lode_ratio * g;
  r.B = 1.0 + 1.5 * lode_weight * r.cos3theta;
  r.C = 3.0 * std::sqrt(1.5) * lode_weight;
  r.df_Ce_R = 2.0 * r.G() * (r.B - r.C * r.tr_n3) - r.K() * r.D * (r.alpha_n + constants.cone);
  return r;
}

Sym3 back_stress_rate(const SanisandFlow& flow, const Sym3& n, const Sym3& alpha) {
  return (2.0 / 3.0 * flow.h) * (flow.bound_coef * n - alpha);
}

void harden_back_stress(Sym3& alpha, const SanisandFlow& flow, const Sym3& n, double d_lambda) {
  const double hardening = d_lambda * (2.0 / 3.0 * flow.h);
  alpha += hardening * (flow.bound_coef * n - alpha);
}

Sym3 elastic_flow_direction(const SanisandFlow& flow, const Sym3& R_dev) {
  return 2.0 * flow.G() * R_dev + flow.K() * flow.D * Sym3::Identity();
}

void return_stress(Sym3& stress, const SanisandFlow& flow, const Sym3& R_dev, double d_lambda) {
  stress -= (d_lambda * 2.0 * flow.G()) * R_dev;
  stress.diagonal().array() -= d_lambda * flow.K() * flow.D;
}

double loading_index_for_stress(const SanisandFlow& flow, const Sym3& n, double cone,
                                const Sym3& stress_increment) {
  return tensor::contract(yield_gradient(n, flow.alpha_n + cone), stress_increment) / flow.K_p;
}

SanisandPoint evaluate(const SanisandConstants& constants, const SanisandState& state) {
  SanisandPoint point;
  point.p = tensor::mean(state.stress);
  point.n = loading_direction(constants, state.stress, state.alpha);
  point.flow = plastic_flow(
      constants,
      {state.void_ratio, state.liquefaction_factor, state.alpha, state.alpha_in, state.fabric},
      point.n, point.p, std::sqrt(point.p));
  return point;
}

Mat6 elastoplastic_stiffness(const SanisandConstants& constants, const SanisandState& state) {
  const SanisandPoint point = evaluate(constants, state);
  const SanisandFlow& flow = point.flow;
  const Mat6 elastic = elastic_stiffness(flow.K(), flow.G());
  const double denominator = flow.denominator();
  if (!(denominator > 0.0) || !std::isfinite(denominator)) return elastic;
  const Sym3 R_dev = deviatoric_flow(flow, point.n, flow.n2);
  const Voigt6 ce_r = tensor::to_voigt_stress(elastic_flow_direction(flow, R_dev));
  const Voigt6 df_ce = tensor::to_voigt_stress(
      elastic_yield_gradient(flow.moduli, point.n, flow.alpha_n + constants.cone));
  return elastic - ce_r * df_ce.transpose() / denominator;
}

// --- the law as the integrator sees it -------------------------------------------------------

ElasticModuli SanisandTraits::elastic_moduli(const Params& constants, const State& state) {
  return material::elastic_moduli(constants, state.void_ratio,
                                  std::sqrt(tensor::mean(state.stress)));
}

bool SanisandTraits::elastic_step(const Params& constants, State& state, const Sym3& d_strain,
                                  const LowStressCutoff& cutoff, bool& cut_off) {
  const SanisandParams& params = *constants.params;
  const double p0 = tensor::mean(state.stress);
  const double sqrt_p0 = std::sqrt(p0);
  const double g_coef = shear_modulus_coefficient(constants, state.void_ratio);
  const double k_coef = constants.bulk_to_shear * g_coef;
  const double volumetric = d_strain.trace();
  // sqrt(p_{n+1}) = sqrt(p_n) + (K_0 / 2) Δεv: exact for K ∝ sqrt(p) at fixed e.
  const double sqrt_p_exact = sqrt_p0 + 0.5 * k_coef * volumetric;
  const double sqrt_p1 = cutoff.trial_root(sqrt_p_exact, cut_off);
  // ds = 2G de with G ∝ sqrt(p) varying linearly along the step: the mean of sqrt(p).
  const double mean_sqrt_p = 0.5 * (sqrt_p0 + std::max(sqrt_p_exact, 0.0));
  const double shear_step = 2.0 * g_coef * mean_sqrt_p;
  const double p1 = sqrt_p1 * sqrt_p1;
  // σ1 = s0 + 2G Δe + p1 I, written as one pass over the components.
  const double diagonal_shift = p1 - p0 - shear_step * volumetric / 3.0;
  state.stress += shear_step * d_strain;
  state.stress.diagonal().array() += diagonal_shift;
  state.void_ratio = void_ratio_after(state.void_ratio, volumetric);
  state.liquefaction_factor =
      liquefaction_factor_after_volume_change(params, state.liquefaction_factor, volumetric);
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

double SanisandTraits::yield(const Params& constants, const State& state) {
  return yield_function(constants, state.stress, state.alpha);
}

SanisandFlow SanisandTraits::flow(const Params& constants, const State& state, const Sym3& alpha_in,
                                  const Sym3& n, double p, double sqrt_p) {
  return plastic_flow(
      constants, {state.void_ratio, state.liquefaction_factor, state.alpha, alpha_in, state.fabric},
      n, p, sqrt_p);
}

SanisandFlow SanisandTraits::midpoint_flow(const Params& constants, const State& start,
                                           const State& end, const Sym3& alpha_in, const Sym3& n,
                                           double p, double sqrt_p) {
  const Sym3 alpha = 0.5 * (start.alpha + end.alpha);
  const Sym3 fabric = 0.5 * (start.fabric + end.fabric);
  return plastic_flow(
      constants,
      {0.5 * (start.void_ratio + end.void_ratio),
       0.5 * (start.liquefaction_factor + end.liquefaction_factor), alpha, alpha_in, fabric},
      n, p, sqrt_p);
}

void SanisandTraits::apply_flow(const Params& constants, State& state, const Flow& flow,
                                const Sym3& n, double p, double d_lambda) {
  const Sym3 R_dev = deviatoric_flow(flow, n, flow.n2);
  return_stress(state.stress, flow, R_dev, d_lambda);
  harden_back_stress(state.alpha, flow, n, d_lambda);
  advance_fabric_and_liquefaction(constants, state, state, flow, n, p, d_lambda);
  state.eq_plastic_strain += eq_plastic_strain_increment(d_lambda, R_dev);
}

void SanisandTraits::advance_fabric_and_liquefaction(const Params& constants, const State& from,
                                                     State& to, const Flow& flow, const Sym3& n,
                                                     double p, double d_lambda) {
  // dε_v^p = ΔL D
  if (&to != &from) to.fabric = from.fabric;
  dilate_fabric(*constants.params, to.fabric, n, d_lambda * flow.D);
  to.liquefaction_factor = liquefaction_factor_after_loading(constants, from.liquefaction_factor, p,
                                                             from.p_in, d_lambda);
}

Mat6 SanisandTraits::elastic_tangent(const Params& constants, const State& state) {
  const ElasticModuli moduli = elastic_moduli(constants, state);
  return elastic_stiffness(moduli.K, moduli.G);
}

UpdateResult<SanisandState> update(const SanisandParams& params, const SanisandState& start,
                                   const Sym3& strain_increment,
                                   const IntegrationOptions& options) {
  const SanisandConstants constants(params);
  return integrate<SanisandTraits>(constants, start, strain_increment, options, params.p_at);
}

UpdateInfo update_in_place(const SanisandParams& params, SanisandState& state,
                           const Sym3& strain_increment, const IntegrationOptions& options) {
  const SanisandConstants constants(params);
  return integrate_in_place<SanisandTraits>(constants, state, strain_increment, options,
                                            params.p_at);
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
  const SanisandConstants constants(params);
  return correct_drift<SanisandTraits>(constants, state, options);
}

DriftOutcome drift_correct_if_outside(const SanisandParams& params, SanisandState& state,
                                      const IntegrationOptions& options) {
  const SanisandConstants constants(params);
  // yield_function_ratio's f / p, then correct_drift from the same f and p.
  const double f = SanisandTraits::yield(constants, state);
  const double p = SanisandTraits::pressure(state);
  if (f / p <= options.yield_tolerance) return DriftOutcome::inside;
  const UpdateInfo info =
      detail::correct_drift_in_place<SanisandTraits>(constants, state, f, p, options);
  return info.status == Status::failed ? DriftOutcome::failed : DriftOutcome::corrected;
}

}  // namespace liquefy::material
