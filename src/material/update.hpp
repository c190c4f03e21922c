#pragma once
// What every material update returns, whatever the model (see STYLE.md, MFront shape):
// a status the caller must look at, counters, and an optional tangent.

#include <cstdint>
#include <limits>

#include "core/sym3.hpp"

namespace liquefy::material {

enum class Status : std::uint8_t {
  ok,          ///< converged within tolerance
  unreliable,  ///< result usable but a cap was hit (sub-step cap, low-stress cut-off, normal
               ///< fallback)
  failed,      ///< no acceptable result; the returned state is the start state
};

enum class TangentKind : std::uint8_t { none, elastic, elastoplastic };

/// How a call divides its strain increment into sub-increments.
enum class SubsteppingRule : std::uint8_t {
  /// (M26): k equal sub-increments with |Δσ_trial|/k ≤ ε_s max(p, p_floor).
  pressure_rule,
  /// Step doubling (Sloan 1987 / Sloan et al. 2001 style): each sub-increment h is integrated
  /// once whole and once as two halves; the difference estimates the local error, relative to
  /// max(|σ|, p_floor), against `error_tolerance`; the two-half result is kept.
  error_controlled,
};

/// How a plastic sub-increment is returned to the yield surface (the return algorithms of
/// return_mapping.hpp).
enum class PlasticKernel : std::uint8_t {
  /// Cutting plane (Simo & Ortiz 1985): flow direction, hardening and dilatancy taken at the
  /// iterates, starting from the elastic trial. First order.
  cutting_plane,
  /// The first cutting-plane iterate is a predictor; the trial is then returned again with
  /// the elastic moduli, flow direction, hardening and dilatancy frozen at the midpoint of the
  /// start and the predicted end state (ΔL from f = 0 by Newton). One order higher than the
  /// cutting plane in the rotation of the loading direction (simple shear). Where the midpoint
  /// return cannot converge the cutting plane finishes the sub-increment (first order).
  midpoint,
  /// The midpoint kernel with the loading direction's rotation integrated in closed form. On
  /// the narrow cone a trial that moves y = s − pα across n turns n towards the direction of the
  /// move within a fraction of the sub-increment (time constant ρ/|Δy| in units of the
  /// sub-increment, ρ = sqrt(2/3) m p the cone's radius), which the midpoint kernel's explicit n
  /// follows only with sub-increments small against that time constant (the rotation bound).
  /// Here n follows the great circle towards the move, tan(φ/2) = tan(φ_0/2) e^(−μλ), with the
  /// plastic flow's own drive of y (hardening of α and the Lode term, from the start state's
  /// rates) added to the move, and the flow direction is ∫ n dL over the sub-increment. The
  /// predictor uses the same direction with the start state's rates.
  relaxed_midpoint,
};

/// Integration controls shared by all models (docs/material.md, (M26)–(M33)).
struct IntegrationOptions {
  /// ε_s: |Δσ_trial| ≤ ε_s max(p, p_floor) per sub-increment (inf disables all sub-stepping).
  double substep_tolerance = 2e-2;
  double yield_tolerance = 1e-9;   ///< ε_f: |f|/p accepted by the return
  double low_stress_ratio = 1e-4;  ///< ε_m: p_min = ε_m p_at (low_stress_cutoff.hpp)
  int max_substeps = 65536;        ///< cap on pressure-dependent sub-stepping
  /// Pressure floor of the sub-stepping rule as a ratio of p_at: |Δσ_trial| ≤ ε_s max(p, floor)
  /// and the cone radius of the rotation bound at max(p, floor). Under the source's plain rule (0)
  /// k grows like 1/sqrt(p) near the apex; the floor caps that growth.
  double substep_floor_ratio = 0.01;
  /// θ: second bound of the pressure rule in the cone's own scale, |Δ(s − pα)_⊥n|/k ≤ θ r_cone
  /// with r_cone = sqrt(2/3) m max(p, p_floor): the part of the deviatoric trial increment
  /// across the loading direction n, which rotates n within the sub-increment (inf disables).
  /// The relaxed-direction kernel integrates that rotation; the midpoint kernel, whose n is
  /// explicit, needs θ ≈ 0.04.
  double rotation_tolerance = 0.3;
  /// Relaxed-direction kernel under the pressure rule with the rotation bound: sub-increments
  /// whose trial crosses n by at most this many cone radii are returned by the midpoint kernel,
  /// whose explicit n is accurate there and which costs less. 0 = the relaxed direction
  /// everywhere.
  double relaxed_min_rotation = 0.01;
  int max_iterations = 50;  ///< cutting-plane iterations before halving
  TangentKind tangent = TangentKind::none;
  SubsteppingRule substepping = SubsteppingRule::pressure_rule;
  /// Relative local error per sub-increment accepted by SubsteppingRule::error_controlled.
  /// Sub-increments never go below 1/max_substeps of the increment: there the error is accepted
  /// and the status is `unreliable` (substep_cap_hit).
  double error_tolerance = 1e-7;
  PlasticKernel kernel = PlasticKernel::relaxed_midpoint;
};

struct UpdateInfo {
  Status status = Status::ok;
  /// Sub-increments integrated by the kernel. Under error_controlled this counts every
  /// evaluation (whole and halves, rejected ones too), so it measures cost under both rules.
  int substeps = 1;
  int iterations = 0;
  double yield_ratio = 0.0;  ///< final |f|/p (0 for models without a yield surface)
  bool substep_cap_hit = false;
  /// p < substep_floor_ratio p_at at the start: the sub-stepping rule used the floor
  /// (a regime of the rule, not a loss of reliability: the status is unaffected).
  bool substep_floor_applied = false;
  bool low_stress_cutoff = false;
  /// A cutting-plane iteration met K_p + ∂f/∂σ:C^e:R ≤ 0 (beyond the limit of strain
  /// controllability) and returned along C^e:∂f/∂σ instead of the flow rule.
  bool normal_fallback = false;
  bool plastic = false;
};

/// What a drift correction of an averaged state did (material::drift_correct_if_outside).
enum class DriftOutcome : std::uint8_t {
  inside,     ///< within ε_f of the surface or inside it (or no surface): the state unchanged
  corrected,  ///< outside, corrected back to the surface
  failed,     ///< outside, and the correction did not converge: the state unchanged
};

template <class State>
struct UpdateResult {
  State state;
  UpdateInfo info;
  /// Valid when a tangent was requested: maps Voigt engineering strain increments to Voigt
  /// stress increments (order xx, yy, zz, xy, yz, xz), compression positive.
  Mat6 tangent = Mat6::Zero();
};

}  // namespace liquefy::material
