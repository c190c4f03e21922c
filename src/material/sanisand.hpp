#pragma once
// SANISAND-Sf (docs/material.md, (M1)–(M25)): the Dafalias & Manzari (2004) bounding-surface sand
// model with fabric-dilatancy, the overshooting correction of Dafalias & Taiebat (2016), and the
// semifluidized extension of Barrero, Taiebat & Dafalias (2020) driven by the strain
// liquefaction factor l. Compression positive, SI units (Pa).
//
// With `sf == false` the model is exactly the reference model (h0 = h0', A0 = A0', l unused).
// This file is the law: each equation of the model is one small function below, and
// SanisandTraits is how the integrator sees them. The return algorithms, the sub-stepping, the
// low-stress cut-off and the drift correction are the integrator's (integrator.hpp,
// return_mapping.hpp, low_stress_cutoff.hpp), chosen by IntegrationOptions.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "material/low_stress_cutoff.hpp"
#include "material/update.hpp"

namespace liquefy::material {

/// Immutable model constants; field names are the symbols of docs/material.md. Build them through
/// sanisand_preset()/sanisand_from_table() (material/sanisand_table.hpp), which validate.
struct SanisandParams {
  // elasticity
  double G0 = 125.0;  ///< dimensionless shear modulus constant
  double nu = 0.05;   ///< Poisson's ratio
  // critical state
  double M = 1.25;          ///< critical stress ratio in compression
  double c = 0.712;         ///< M_e / M_c
  double lambda_c = 0.019;  ///< critical state line constant
  double e_c0 = 0.934;      ///< critical void ratio at p = 0
  double xi = 0.7;          ///< critical state line exponent
  // yield
  double m = 0.01;  ///< yield cone opening
  // plastic modulus
  double h0 = 7.05;    ///< h0' (before the Sf factor)
  double c_h = 0.968;  ///< void-ratio dependence of h
  double n_b = 1.1;    ///< bounding surface constant
  // dilatancy
  double A0 = 0.704;  ///< A0' (before the Sf factor)
  double n_d = 3.5;   ///< dilatancy surface constant
  // fabric
  double z_max = 4.0;
  double c_z = 600.0;
  // normalisation
  double p_at = 100e3;  ///< atmospheric pressure [Pa]
  // overshooting correction (Dafalias & Taiebat 2016)
  bool overshooting = false;
  double eq_plastic_strain_ref = 1e-4;  ///< ē_eq^p
  double n_bar = 1.0;                   ///< n̄
  // semifluidized extension (Barrero et al. 2020)
  bool sf = false;
  double x = 4.0;
  double c_l = 50.0;
  double p_inr = 45e3;  ///< [Pa]
  double a = 0.0;
  double c_r = 0.0;
  double p_th = 10e3;  ///< [Pa]
  double f_l = 0.01;
  double n_l = 8.0;
  // relative density bounds of the sand (for initial states from D_r)
  double e_min = 0.597;
  double e_max = 0.977;

  bool operator==(const SanisandParams&) const = default;
};

/// Internal state. `alpha_in_previous` is the α_in that was active before the last reversal
/// (the α_in* of the overshooting correction, which restores it after a small excursion).
struct SanisandState {
  Sym3 stress = Sym3::Zero();  ///< effective stress, compression positive [Pa]
  double void_ratio = 0.7;
  Sym3 alpha = Sym3::Zero();              ///< back-stress ratio α (deviatoric)
  Sym3 alpha_in = Sym3::Zero();           ///< α_in at the last load reversal
  Sym3 alpha_in_previous = Sym3::Zero();  ///< α_in before the last reversal
  Sym3 fabric = Sym3::Zero();             ///< fabric-dilatancy tensor z (deviatoric)
  double p_in = 0.0;                      ///< p at the last load reversal [Pa]
  double eq_plastic_strain = 0.0;         ///< e_eq^p since the last reversal
  double liquefaction_factor = 0.0;       ///< l ∈ [0, 1]
  bool operator==(const SanisandState&) const = default;
};
static_assert(sizeof(SanisandState) == 5 * sizeof(Sym3) + 4 * sizeof(double),
              "a state is a plain value of fixed-size members (no heap, byte-serializable)");

/// Constants derived from the parameters, computed once per update call so the sub-increment
/// loop does not redo sqrt(p_at), K/G, (1 − c)/c, ... in every iteration. Every law function below
/// takes them; a `SanisandParams` converts implicitly where a caller has no constants at hand.
struct SanisandConstants {
  SanisandConstants(const SanisandParams& params);  // NOLINT: implicit on purpose
  const SanisandParams* params;
  double shear_factor;   ///< G0 sqrt(p_at): G = shear_factor (2.97 − e)²/(1 + e) sqrt(p)
  double bulk_to_shear;  ///< K / G
  double inv_p_at;       ///< 1 / p_at
  double b0_factor;      ///< G0 h0' sqrt(p_at): b0 = b0_factor φ (1 − c_h e) / sqrt(p)
  double lode_ratio;     ///< (1 − c) / c
  double cone;           ///< sqrt(2/3) m: f = |s − p α| − cone · p
  double inv_p_th;       ///< 1 / p_th
  /// p_cyc = (p_in / p_inr)^a for the p_in it was computed at (bit pattern): p_in changes only
  /// at a load reversal, while every liquefying sub-increment needs p_cyc. The cache lives as
  /// long as the constants (one update call).
  double cyclic_pressure_factor(double p_in) const;
  /// (1 − l)^(1 − n_l) of the growth of l for the 1 − l it was computed at (bit pattern): the
  /// relaxed predictor and the midpoint return of a sub-increment both grow l from the trial's.
  double liquefaction_power(double one_minus_l) const;

 private:
  mutable std::uint64_t cached_p_in_bits_ = ~std::uint64_t{0};  // a NaN no state carries
  mutable double cached_p_cyc_ = 1.0;
  mutable std::uint64_t cached_one_minus_l_bits_ = ~std::uint64_t{0};
  mutable double cached_liquefaction_power_ = 1.0;
};

// --- the law: each equation of the model once ------------------------------------------------
// The number after each formula is its equation in docs/material.md.

struct ElasticModuli {
  double G, K;
};

/// (2.97 − e)² / (1 + e): the void-ratio part of G / (G0 sqrt(p_at) sqrt(p))   (M2)
double void_ratio_stiffness(double void_ratio);
/// G / sqrt(p) = G0 sqrt(p_at) (2.97 − e)² / (1 + e)   (M2)
double shear_modulus_coefficient(const SanisandConstants& constants, double void_ratio);
/// K / G = 2(1 + ν) / (3(1 − 2ν))   (M3)
double bulk_to_shear_ratio(const SanisandParams& params);
/// G = G0 p_at (2.97 − e)²/(1 + e) (p / p_at)^(1/2),  K = (K/G) G   (M2), (M3)
ElasticModuli elastic_moduli(const SanisandConstants& constants, double void_ratio, double sqrt_p);
/// Secant bulk modulus Δp / Δεv of K = K_0 sqrt(p) between two pressures at a fixed e:
/// K_0 (sqrt(p_a) + sqrt(p_b)) / 2   (M5)
double secant_bulk_modulus(const SanisandConstants& constants, double void_ratio, double sqrt_p_a,
                           double sqrt_p_b);
/// e_{n+1} = (1 + e_n) exp(−Δεv) − 1   (M7)
double void_ratio_after(double void_ratio, double volumetric_strain);
/// λc (p / p_at)^ξ: how far the critical state line lies below e_c0 at p   (M6)
double critical_void_ratio_drop(const SanisandConstants& constants, double p);
/// e_c = e_c0 − λc (p / p_at)^ξ   (M6)
double critical_void_ratio(const SanisandConstants& constants, double p);
/// ψ = e − e_c   (M6)
double state_parameter(const SanisandConstants& constants, double void_ratio, double p);
/// f = |s − p α| − sqrt(2/3) m p   (M8)
double yield_function(const SanisandConstants& constants, const Sym3& stress, const Sym3& alpha);
/// n = (r − α) / |r − α| = (s − p α) / |s − p α|   (M9)
Sym3 loading_direction(const SanisandConstants& constants, const Sym3& stress, const Sym3& alpha);
/// ∂f/∂σ = n − (1/3)(α : n + sqrt(2/3) m) I, with `n_alpha_coef` = α : n + sqrt(2/3) m
/// (M10)
Sym3 yield_gradient(const Sym3& n, double n_alpha_coef);
/// C^e : ∂f/∂σ = 2G n − K (α : n + sqrt(2/3) m) I   (M10)
Sym3 elastic_yield_gradient(const ElasticModuli& moduli, const Sym3& n, double n_alpha_coef);
/// cos 3θ = sqrt(6) tr(n³), clipped to [−1, 1]   (M11)
double lode_cos3theta(double tr_n3);
/// g(θ, c) = 2c / ((1 + c) − (1 − c) cos 3θ)   (M11)
double lode_interpolation(double c, double cos3theta);
/// α_θ^b : n = sqrt(2/3) [g M exp(−n_b ψ) − m]   (M12)
double bounding_image(const SanisandParams& params, double g, double psi);
/// α_θ^d : n = sqrt(2/3) [g M exp(n_d ψ) − m]   (M12)
double dilatancy_image(const SanisandParams& params, double g, double psi);
/// φ(p_r, l) = (1 − <1 − p_r>)^(x l) + f_l with Sf on (1 with it off), p_r = p / p_th
/// (M24)
double sf_factor(const SanisandConstants& constants, double p, double l);
/// p_cyc = (p_in / p_inr)^a   (M25)
double cyclic_pressure_factor(const SanisandParams& params, double p_in);
/// l after a plastic multiplier step Δλ of dl = k (1 − l)^n_l dλ (the <L> term of the evolution
/// of l with k = p_cyc c_l <1 − p_r> frozen), integrated exactly: l never passes 1.
/// (M25), (M29)
double grow_liquefaction_factor(double l, double rate, double n_l, double d_lambda);
/// l after a plastic multiplier step ΔL at p (from p_in at the last reversal): the loading term
/// of dl = <L> p_cyc c_l <1 − p_r> (1 − l)^n_l − c_r l |dεv|, zero with Sf off, at p ≥ p_th or
/// for ΔL ≤ 0   (M25), (M29)
double liquefaction_factor_after_loading(const SanisandConstants& constants, double l, double p,
                                         double p_in, double d_lambda);
/// l after a volume change Δεv: the healing term −c_r l |dεv| integrated exactly (l decays,
/// never below 0)   (M25)
double liquefaction_factor_after_volume_change(const SanisandParams& params, double l,
                                               double volumetric_strain);
/// z after a plastic volumetric strain Δε_v^p = ΔL D along n: dz = −c_z <−dε_v^p> (z_max n + z)
/// integrated exactly for a frozen n, so |z| never passes z_max   (M19), (M29)
void dilate_fabric(const SanisandParams& params, Sym3& fabric, const Sym3& n,
                   double plastic_volumetric);
/// Δe_eq^p = sqrt(2/3 de^p : de^p) with de^p = ΔL R'   (M23)
double eq_plastic_strain_increment(double d_lambda, const Sym3& R_dev);

/// Every rate of the flow rule and the hardening at a point of the return for a loading
/// direction n (the images along n never become tensors: (α_θ^b − α) : n = bound_coef − α : n,
/// as n : n = 1 and tr n = 0).
struct SanisandFlow {
  ElasticModuli moduli;   ///< G, K at p
  Sym3 n2;                ///< n n
  double tr_n3;           ///< tr(n³)
  double cos3theta;       ///< cos 3θ
  double alpha_n;         ///< α : n
  double bound_coef;      ///< α_θ^b : n
  double dilatancy_coef;  ///< α_θ^d : n
  double sf_factor;       ///< φ on h0' and A0'
  double D;               ///< dilatancy
  double h;               ///< hardening coefficient
  double B, C;            ///< Lode terms of R'
  double K_p;             ///< plastic modulus
  double df_Ce_R;         ///< ∂f/∂σ : C^e : R
  double G() const { return moduli.G; }
  double K() const { return moduli.K; }
  /// K_p + ∂f/∂σ : C^e : R, the denominator of the loading index.
  double denominator() const { return df_Ce_R + K_p; }
};

/// The state a flow is evaluated at: the fields of a SanisandState the rates read, with the
/// reversal (α_in) given apart, as a kernel evaluates at points that are no state (a midpoint)
/// or with a reversal that belongs to another state (the trial's).
struct SanisandFlowPoint {
  double void_ratio;
  double liquefaction_factor;
  const Sym3& alpha;
  const Sym3& alpha_in;
  const Sym3& fabric;
};

/// The flow rule and the hardening at `point` for the loading direction `n` at pressure p:
///   R = R' + (1/3) D I,  R' = B n − C (n² − I/3),  B = 1 + (3/2) ((1 − c)/c) g cos 3θ,
///   C = 3 sqrt(3/2) ((1 − c)/c) g   (M13), (M14)
///   D = A_d (α_θ^d − α) : n,  A_d = A0' φ (1 + <z : n>)   (M15)
///   h = b0 / ((α − α_in) : n),  b0 = G0 h0' φ (1 − c_h e) (p / p_at)^(−1/2)   (M17)
///   K_p = (2/3) p h (α_θ^b − α) : n   (M18)
///   ∂f/∂σ : C^e : R = 2G (B − C tr n³) − K D (α : n + sqrt(2/3) m)   (M20)
/// with (α − α_in) : n floored so that h stays finite right after a reversal.
SanisandFlow plastic_flow(const SanisandConstants& constants, const SanisandFlowPoint& point,
                          const Sym3& n, double p, double sqrt_p);
/// R' = B n − C (n² − I/3)   (M14). `n2` is n n, or an expression of it.
template <class Square>
Sym3 deviatoric_flow(const SanisandFlow& flow, const Sym3& n, const Square& n2) {
  return flow.B * n - flow.C * n2 + (flow.C / 3.0) * Sym3::Identity();
}
/// dα/dL = (2/3) h (α_θ^b − α)   (M16)
Sym3 back_stress_rate(const SanisandFlow& flow, const Sym3& n, const Sym3& alpha);
/// α += ΔL (2/3) h (α_θ^b − α)   (M16)
void harden_back_stress(Sym3& alpha, const SanisandFlow& flow, const Sym3& n, double d_lambda);
/// C^e : R = 2G R' + K D I   (M13)
Sym3 elastic_flow_direction(const SanisandFlow& flow, const Sym3& R_dev);
/// σ −= ΔL C^e : R, as 2G ΔL R' on the deviator and K D ΔL on the diagonal   (M13), (M28)
void return_stress(Sym3& stress, const SanisandFlow& flow, const Sym3& R_dev, double d_lambda);
/// Plastic multiplier of a stress increment, L = ∂f/∂σ : dσ / K_p (stress-controlled form)
/// (M20)
double loading_index_for_stress(const SanisandFlow& flow, const Sym3& n, double cone,
                                const Sym3& stress_increment);

/// The flow at a state, with its own n and reversal (tangent, tests, probes).
struct SanisandPoint {
  double p;
  Sym3 n;
  SanisandFlow flow;
};
SanisandPoint evaluate(const SanisandConstants& constants, const SanisandState& state);
/// C^ep = C^e − (C^e : R) ⊗ (∂f/∂σ : C^e) / (K_p + ∂f/∂σ : C^e : R) at `state` (C^e where the
/// denominator is not positive)   (M21)
Mat6 elastoplastic_stiffness(const SanisandConstants& constants, const SanisandState& state);

/// The integration traits of SANISAND: how the integrator (integrator.hpp, return_mapping.hpp)
/// sees the law. Every member is one of the law's equations above or the state's bookkeeping;
/// the return algorithms live in the integrator.
struct SanisandTraits {
  using Params = SanisandConstants;
  using State = SanisandState;
  using Flow = SanisandFlow;
  static double pressure(const State& state) { return tensor::mean(state.stress); }
  static double cone(const Params& constants) { return constants.cone; }
  static ElasticModuli elastic_moduli(const Params& constants, const State& state);
  /// Exact integration of the hypoelastic law over `d_strain` (M27) (α, z, l frozen but for the
  /// healing of l): sqrt(p) linear in Δεv, ds = 2G de with the mean of sqrt(p) along the step,
  /// e from Δεv; the trial's sqrt(p) goes through the low-stress cut-off. False when the result
  /// is not a state (e ≤ 0, non-finite).
  static bool elastic_step(const Params& constants, State& state, const Sym3& d_strain,
                           const LowStressCutoff& cutoff, bool& cut_off);
  /// Load reversal rule (M22): from the start state and the trial
  /// direction, a new loading process re-seats α_in (weighted by f_α), p_in and e_eq^p in `trial`.
  static void begin_plastic(const Params& constants, const State& start, State& trial);
  static double yield(const Params& constants, const State& state);
  /// The flow at `state` for direction n with the reversal `alpha_in`.
  static Flow flow(const Params& constants, const State& state, const Sym3& alpha_in, const Sym3& n,
                   double p, double sqrt_p);
  /// The flow at the midpoint of `start` and `end` (e, l, α, z averaged) with reversal `alpha_in`.
  static Flow midpoint_flow(const Params& constants, const State& start, const State& end,
                            const Sym3& alpha_in, const Sym3& n, double p, double sqrt_p);
  /// The plastic update along R of a cutting-plane iterate: σ −= ΔL C^e:R, α += ΔL (2/3) h
  /// (α_θ^b − α), z, e_eq^p and l by their laws, with the flow taken at `state` (pressure p).
  static void apply_flow(const Params& constants, State& state, const Flow& flow, const Sym3& n,
                         double p, double d_lambda);
  /// z and l of `to` after ΔL along n from those of `from` (flow at pressure p).
  static void advance_fabric_and_liquefaction(const Params& constants, const State& from, State& to,
                                              const Flow& flow, const Sym3& n, double p,
                                              double d_lambda);
  static Mat6 elastic_tangent(const Params& constants, const State& state);
  static Mat6 elastoplastic_tangent(const Params& constants, const State& state) {
    return elastoplastic_stiffness(constants, state);
  }
  /// Step-doubling error measure in stress units: |Δσ| or p |Δα| (a back-stress error is a
  /// stress-ratio error, so p converts it), whichever is larger.
  static double state_difference(const State& a, const State& b) {
    const double stress = std::sqrt((a.stress - b.stress).squaredNorm());
    const double back_stress = pressure(a) * std::sqrt((a.alpha - b.alpha).squaredNorm());
    return std::max(stress, back_stress);
  }
};

/// Strain-driven update (docs/material.md, (M26)–(M32)). Never throws, never returns NaN.
UpdateResult<SanisandState> update(const SanisandParams& params, const SanisandState& start,
                                   const Sym3& strain_increment, const IntegrationOptions& options);
/// update() in place without a tangent (the solvers' hot path, material::update_state): `state`
/// becomes the end state, or stays as it was when the update failed; the same state and info.
UpdateInfo update_in_place(const SanisandParams& params, SanisandState& state,
                           const Sym3& strain_increment, const IntegrationOptions& options);

/// The stage switch: a state at `stress` and `void_ratio` with α = r (so f = −sqrt(2/3) m p),
/// z = 0, α_in = α, p_in = p, l = 0. Throws an input error when p ≤ 0 or e ≤ 0.
SanisandState sanisand_initial_state(const SanisandParams& params, const Sym3& stress,
                                     double void_ratio);
/// e from a relative density D_r ∈ [0, 1] with the params' e_min/e_max.
double void_ratio_from_relative_density(const SanisandParams& params, double relative_density);

/// Sloan et al. (2001) drift correction back to f ≈ 0 (for averaged states of the continuum):
/// consistent correction of (σ, α), falling back to a normal correction of σ when |f| did not
/// decrease. Status failed (start state returned) when it cannot reach |f| ≤ ε_f p.
UpdateResult<SanisandState> drift_correct(const SanisandParams& params, const SanisandState& state,
                                          const IntegrationOptions& options);
/// yield_function_ratio, and drift_correct in place where it exceeds options.yield_tolerance
/// (material::drift_correct_if_outside): f evaluated once, no result copied.
DriftOutcome drift_correct_if_outside(const SanisandParams& params, SanisandState& state,
                                      const IntegrationOptions& options);

}  // namespace liquefy::material
