#pragma once
// SANISAND-Sf (spec 01): the Dafalias & Manzari (2004) bounding-surface sand model with
// fabric-dilatancy, the overshooting correction of Dafalias & Taiebat (2016), and the
// semifluidized extension of Barrero, Taiebat & Dafalias (2020) driven by the strain
// liquefaction factor l. Compression positive, SI units (Pa).
//
// With `sf == false` the model is exactly the reference model (h0 = h0', A0 = A0', l unused).
// The formulas are the small functions below; the integration lives in integrator.hpp.

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "material/integrator.hpp"
#include "material/update.hpp"

namespace liquefy::material {

/// Immutable model constants; field names are the spec's symbols. Build them through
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

/// Every quantity of the spec's equations evaluated at one state (one evaluation per
/// cutting-plane iteration).
struct SanisandPoint {
  double p = 0.0;
  double G = 0.0, K = 0.0;
  Sym3 n = Sym3::Zero();      ///< loading direction (r − α)/|r − α|
  double n_alpha_coef = 0.0;  ///< α : n + sqrt(2/3) m  (= n : r on f = 0)
  double tr_n3 = 0.0, cos3theta = 1.0, g = 1.0;
  double psi = 0.0;
  Sym3 alpha_b = Sym3::Zero(), alpha_d = Sym3::Zero();
  double B = 1.0, C = 0.0, D = 0.0, A_d = 0.0;
  double h = 0.0, K_p = 0.0;
  double sf_factor = 1.0;         ///< φ(p_r, l) multiplying h0' and A0' (1 with Sf off)
  Sym3 R_dev = Sym3::Zero();      ///< R' = B n − C (n² − I/3)
  Sym3 Ce_R = Sym3::Zero();       ///< C^e : R = 2G R' + K D I
  Sym3 df_dsigma = Sym3::Zero();  ///< n − (1/3)(α:n + sqrt(2/3) m) I
  double df_Ce_R = 0.0;           ///< ∂f/∂σ : C^e : R
};

// --- formulas (spec 01), each a small function -------------------------------------------

/// G / sqrt(p) = G0 sqrt(p_at) (2.97 − e)² / (1 + e)   (elasticity)
double shear_modulus_coefficient(const SanisandParams& params, double void_ratio);
/// K / G = 2(1 + ν) / (3(1 − 2ν))
double bulk_to_shear_ratio(const SanisandParams& params);
/// e_c = e_c0 − λc (p / p_at)^ξ
double critical_void_ratio(const SanisandParams& params, double p);
/// ψ = e − e_c
double state_parameter(const SanisandParams& params, double void_ratio, double p);
/// g(θ, c) = 2c / ((1 + c) − (1 − c) cos 3θ)
double lode_interpolation(double c, double cos3theta);
/// φ(p_r, l) = (1 − <1 − p_r>)^(x l) + f_l   (factor on h0' and A0' with Sf on)
double sf_factor(const SanisandParams& params, double p, double l);
/// p_cyc = (p_in / p_inr)^a
double cyclic_pressure_factor(const SanisandParams& params, double p_in);
/// f = |s − p α| − sqrt(2/3) m p
double yield_function(const SanisandParams& params, const Sym3& stress, const Sym3& alpha);
/// Evaluates every term of the flow rule and hardening at `state` (spec 01 equations).
SanisandPoint evaluate(const SanisandParams& params, const SanisandState& state);
/// Plastic multiplier of a stress increment, L = ∂f/∂σ : dσ / K_p (stress-controlled form).
double loading_index_for_stress(const SanisandPoint& point, const Sym3& stress_increment);

/// Constants derived from the parameters, computed once per update call so the sub-increment
/// loop does not redo sqrt(p_at), K/G, (1 − c)/c, ... in every iteration.
struct SanisandConstants {
  SanisandConstants(const SanisandParams& params);  // NOLINT: implicit on purpose (traits API)
  const SanisandParams* params;
  double shear_factor;   ///< G0 sqrt(p_at): G = shear_factor (2.97 − e)²/(1 + e) sqrt(p)
  double bulk_to_shear;  ///< K / G
  double inv_p_at;       ///< 1 / p_at
  double b0_factor;      ///< G0 h0' sqrt(p_at): b0 = b0_factor φ (1 − c_h e) / sqrt(p)
  double lode_ratio;     ///< (1 − c) / c
  double cone;           ///< sqrt(2/3) m
  double inv_p_th;       ///< 1 / p_th
  /// p_cyc = (p_in / p_inr)^a for the p_in it was computed at (bit pattern): p_in changes only
  /// at a load reversal, while both passes of every liquefying sub-increment need p_cyc. The
  /// cache lives as long as one update call (the constants are built per call).
  double cyclic_pressure_factor(double p_in) const;

 private:
  mutable std::uint64_t cached_p_in_bits_ = ~std::uint64_t{0};  // a NaN no state carries
  mutable double cached_p_cyc_ = 1.0;
};

/// What one midpoint return leaves for the next sub-increment's predictor
/// (IntegrationOptions::lagged_predictor): the change of every returned field per unit ΔL, the
/// linearisation's denominator, and the reversal it belongs to. Lives in one update call only
/// and is written before it is read (no initialisers: an update with the option off pays nothing).
struct SanisandLag {
  Sym3 stress_rate;          ///< −dσ/dΔL = 2G R' + K D I (K at the mean of sqrt(p))
  Sym3 alpha_rate;           ///< dα/dΔL = (2/3) h (α_θ^b − α)
  Sym3 fabric_rate;          ///< Δz / ΔL of the return
  double liquefaction_rate;  ///< Δl / ΔL of the return
  double denominator;        ///< ∂f/∂σ : C^e : R + K_p at the midpoint
  Sym3 alpha_in;             ///< the reversal the rates belong to
  double p_in;
};

/// The integration traits of SANISAND (see integrator.hpp).
struct SanisandTraits {
  using Params = SanisandConstants;
  using State = SanisandState;
  using Lag = SanisandLag;
  /// Flow direction of a sub-increment under PlasticKernel::relaxed_midpoint.
  struct RelaxedFlow {
    Sym3 direction;
    bool valid = false;
    double d_lambda = 0.0;  ///< the predictor's ΔL (0 without one): where Newton starts
  };
  static double pressure(const State& state) { return tensor::mean(state.stress); }
  static TrialMeasures trial_measures(const Params&, const State&, const Sym3& d_strain,
                                      double p_rule, bool with_rotation);
  static bool elastic_predictor(const Params&, State&, const Sym3& d_strain, double p_min,
                                StepFlags& flags);
  static void begin_plastic(const Params&, const State& start, State& trial);
  static double yield(const Params& constants, const State& state);
  /// One cutting-plane iteration from `state`; `f` must be yield(constants, state), as
  /// integrate_substep passes it (the correction takes |s − p α| = f + sqrt(2/3) m p from it).
  static bool plastic_correction(const Params&, State&, double f, double p_min, StepFlags& flags);
  /// Second pass of PlasticKernel::midpoint: `end` enters as the first cutting-plane iterate
  /// from `trial` (elastic predictor of `d_strain` with the reversal rules applied) and is
  /// replaced by the return with the elastic moduli and the flow quantities frozen at the
  /// midpoint of `start` and `end`, ΔL from f = 0 (Newton). False (and `end` unchanged) when
  /// that return does not converge.
  /// On success and with `lag` given, the return's rates are stored there for the next
  /// sub-increment's lagged_prediction. Newton starts from `d_lambda_start` (the lagged
  /// predictor's ΔL, or 0).
  static bool midpoint_correction(const Params&, const State& start, const State& trial,
                                  const Sym3& d_strain, State& end, double p_min,
                                  double yield_tolerance, StepFlags& flags, Lag* lag = nullptr,
                                  double d_lambda_start = 0.0, const RelaxedFlow* flow = nullptr);
  /// Predictor of PlasticKernel::relaxed_midpoint: `flow` := the flow direction of the
  /// sub-increment with n relaxing along the great circle (with the plastic flow's own drive of
  /// y = s − pα, ΔL [(K D + (2/3) p h) α + 2 G C (n² − I/3)], from the rates of `start`, whose n
  /// is exact on the cone), and `end` := `trial` returned along it with those rates, ΔL from
  /// the linearisation at the start (f = yield(trial)). False (`end` unchanged) when the start
  /// is inside the cone (then `flow` is the relaxation from where the trial meets the cone,
  /// when there is one) or the rates are ill-posed.
  static bool relaxed_prediction(const Params&, const State& start, const State& trial, double f,
                                 State& end, RelaxedFlow& flow);
  /// Predictor of the midpoint kernel from the previous return's rates: `end` := `trial`
  /// returned along `lag` with ΔL = f / denominator (f = yield(trial)), that ΔL in `d_lambda`.
  /// False (and `end` unchanged) when the rates belong to another reversal (α_in, p_in of
  /// `trial` differ), with Sf on, or when the prediction leaves p ≤ 0.
  static bool lagged_prediction(const Params&, const Lag& lag, const State& trial, double f,
                                State& end, double& d_lambda);
  static Mat6 elastic_tangent(const Params&, const State&);
  static Mat6 elastoplastic_tangent(const Params&, const State&);
  /// Step-doubling error measure in stress units: |Δσ| or p |Δα| (a back-stress error is a
  /// stress-ratio error, so p converts it), whichever is larger.
  static double state_difference(const State& a, const State& b) {
    const double stress = std::sqrt((a.stress - b.stress).squaredNorm());
    const double back_stress = pressure(a) * std::sqrt((a.alpha - b.alpha).squaredNorm());
    return std::max(stress, back_stress);
  }
};

/// Strain-driven update (spec 01 integration algorithm). Never throws, never returns NaN.
UpdateResult<SanisandState> update(const SanisandParams& params, const SanisandState& start,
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

}  // namespace liquefy::material
