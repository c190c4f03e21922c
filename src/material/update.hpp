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
  /// Spec 01 step 1: k equal sub-increments with |Δσ_trial|/k ≤ ε_s max(p, p_floor).
  pressure_rule,
  /// Step doubling (Sloan 1987 / Sloan et al. 2001 style): each sub-increment h is integrated
  /// once whole and once as two halves; the difference estimates the local error, relative to
  /// max(|σ|, p_floor), against `error_tolerance`; the two-half result is kept.
  error_controlled,
};

/// How a plastic sub-increment is returned to the yield surface.
enum class PlasticKernel : std::uint8_t {
  /// Cutting plane (Simo & Ortiz 1985): flow direction, hardening and dilatancy taken at the
  /// iterates, starting from the elastic trial. First order.
  cutting_plane,
  /// The first cutting-plane iterate is a predictor; the trial is then returned again with
  /// the flow direction, hardening and dilatancy frozen at the midpoint of the start and the
  /// predicted end state (ΔL from f = 0 by Newton). One order higher than the cutting plane
  /// in the rotation of the loading direction (simple shear); 1.3–1.9 times the cost of a
  /// cutting-plane sub-increment. Where the midpoint return cannot converge the cutting plane
  /// finishes the sub-increment (first order). docs/material.md, "Local error of a
  /// sub-increment, and the midpoint kernel".
  midpoint,
  /// The midpoint kernel with the loading direction's fast rotation integrated in closed form.
  /// On the narrow cone a trial that moves y = s − pα across n turns n towards the direction of
  /// the move within a fraction of the sub-increment (time constant ρ/|Δy| in units of the
  /// sub-increment, ρ = sqrt(2/3) m p the cone's radius); the midpoint kernel's explicit n then
  /// needs sub-increments small against that time constant (the rotation bound). Here n follows
  /// the great circle towards the move, tan(φ/2) = tan(φ_0/2) e^(−μλ), with the plastic flow's
  /// own drive of y (hardening of α and the Lode term, from the start state's rates) added to
  /// the move, and the flow direction is ∫ n dL over the sub-increment. The predictor uses the
  /// same direction with the start state's rates (one evaluation of the rates, as the
  /// cutting-plane iterate). docs/material.md, "Relaxed-direction midpoint kernel".
  relaxed_midpoint,
};

/// Integration controls shared by all models (spec 01, "Integration algorithm").
struct IntegrationOptions {
  /// ε_s: |Δσ_trial| ≤ ε_s max(p, p_floor) per sub-increment (inf disables). With the
  /// relaxed-direction midpoint kernel (elastic moduli and rates at the midpoint, the rotation of
  /// n in closed form) the size of the trial costs little accuracy: the cyclic triaxials stay
  /// within the accuracy bar at one sub-increment per 1e-5 increment, and 2e-2 keeps the Sf DSS's
  /// liquefied whole run (1.7e-3 p0) far inside its bar where 3e-2 reaches it (3.9e-2;
  /// docs/material.md, "Relaxed-direction midpoint kernel").
  double substep_tolerance = 2e-2;
  double yield_tolerance = 1e-9;   ///< ε_f: |f|/p accepted by the cutting-plane return
  double low_stress_ratio = 1e-4;  ///< ε_m: p_min = ε_m p_at
  int max_substeps = 65536;        ///< cap on pressure-dependent sub-stepping
  /// Pressure floor of the sub-stepping rule as a ratio of p_at: |Δσ_trial| ≤ ε_s max(p, floor)
  /// and the cone radius of the rotation bound at max(p, floor). Under the spec's plain rule (0)
  /// k grows like 1/sqrt(p) near the apex; the floor caps that growth (docs/material.md,
  /// "Sub-stepping near the apex"). 0.01 (≈ 1 kPa): with 0.02 or 0.03 the post-liquefaction Sf
  /// DSS is 7–11 times further from the accurate reference (the rotation bound binds there).
  double substep_floor_ratio = 0.01;
  /// θ: second bound of the pressure rule in the cone's own scale, |Δ(s − pα)_⊥n|/k ≤ θ r_cone
  /// with r_cone = sqrt(2/3) m max(p, p_floor): the part of the deviatoric trial increment
  /// across the loading direction n, which rotates n within the sub-increment (inf disables).
  /// 0.3 with the relaxed-direction kernel, which integrates that rotation (open-loop path
  /// error on the cyclic DSS 1.0e-4 p0 against the spec rule's 1.9e-4; at 0.35 it is 5e-4).
  /// The midpoint kernel, whose n is explicit, needs 0.04 (docs/material.md).
  double rotation_tolerance = 0.3;
  /// Relaxed-direction kernel under the pressure rule with the rotation bound: sub-increments
  /// whose trial crosses n by at most this many cone radii are returned by the midpoint kernel
  /// (its explicit n is accurate there: its rotation error at 0.01 is ≈ 1/64 of that at 0.04,
  /// its own former bound), which is cheaper on the continuum's small steps (320 Sf zones:
  /// +7 % per step against the midpoint default, +13 % without the hand-over). At 0.04 the
  /// liquefied Sf DSS whole run left its bar (6.0e-2 p0 against 3.9e-2; 1.2e-2 at 0.01).
  /// 0 = the relaxed direction everywhere.
  double relaxed_min_rotation = 0.01;
  int max_iterations = 50;  ///< cutting-plane iterations before halving
  TangentKind tangent = TangentKind::none;
  SubsteppingRule substepping = SubsteppingRule::pressure_rule;
  /// Relative local error per sub-increment accepted by SubsteppingRule::error_controlled
  /// (tolerance chosen against the pressure rule in docs/material.md). Sub-increments never
  /// go below 1/max_substeps of the increment: there the error is accepted and the status is
  /// `unreliable` (substep_cap_hit).
  double error_tolerance = 1e-7;
  PlasticKernel kernel = PlasticKernel::relaxed_midpoint;
  /// Midpoint kernel only, pressure rule only: within one update call, a plastic sub-increment
  /// that follows a plastic one (no load reversal, cut-off or fallback in between) places its
  /// midpoint with the rates of the previous sub-increment's midpoint return (the trial
  /// returned along them, ΔL from the linearisation) instead of a fresh cutting-plane
  /// iterate: no transcendental call in the predictor. Nothing is carried between calls.
  /// docs/material.md, "Lagged-rate predictor".
  bool lagged_predictor = false;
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

template <class State>
struct UpdateResult {
  State state;
  UpdateInfo info;
  /// Valid when a tangent was requested: maps Voigt engineering strain increments to Voigt
  /// stress increments (order xx, yy, zz, xy, yz, xz), compression positive.
  Mat6 tangent = Mat6::Zero();
};

}  // namespace liquefy::material
