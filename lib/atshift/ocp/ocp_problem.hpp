#pragma once
// OcpProblem: a continuous-time optimal-control problem on [0, t_f],
//
//   minimise    c_T·t_f + ∫_0^t_f Σ_k c_k·h_k(x, u)² dt
//   or          c_T·t_f subject to ∫_0^t_f Σ_k c_k·h_k(x, u)² dt <= Q_max   (integral_upper finite)
//   subject to  dx/dt = f(x, u)                         (the first nx entries of h)
//               x_lo ≤ x(t) ≤ x_hi,  u_lo ≤ u(t) ≤ u_hi  (per node / per interval once transcribed)
//               g_lo ≤ h_j(x, u) ≤ g_hi                 path constraints on entries of h
//               x(0), x(t_f) fixed entry by entry (or free)
//               e_lo ≤ e(x(t_f)) ≤ e_hi                 final conditions on the end state alone
//               node constraints: lo ≤ h_j(x, u) ≤ hi at interior nodes only
//               t_lo ≤ t_f ≤ t_hi                       (equal bounds: fixed duration)
// The model is a StageFunction. A transcription turns this into an NLP.

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "atshift/ocp/stage_function.hpp"

namespace atshift::ocp {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// A bound on entry `index` of h.
struct OutputBound {
  int index = 0;
  double lower = -kInfinity, upper = kInfinity;
  /// h_index depends on x alone (its Jacobian has no u columns): the transcription then imposes
  /// it once per node instead of at both ends of every interval, and also between the nodes on
  /// its integrator's own trajectory (multiple shooting: every RK4 stage point). A
  /// transcription may check it.
  bool state_only = false;
  /// For a state_only bound: also between the nodes (the RK4 stage points). False imposes it at
  /// the nodes alone, for a bound that an optimum may hold active over whole intervals (an
  /// element's holding margin while its pressure tracks its load): one control per interval
  /// cannot keep it active at every stage point, and the stage points' rows would all be active
  /// together, a degenerate constraint Jacobian.
  bool between_nodes = true;
  /// The row handed to the NLP is scale·h_index in [scale·lower, scale·upper] (> 0): a bound whose
  /// slack is large in h's units (a load limit of 5e5 N·m against loads of 2e4) is given in O(1)
  /// units, so that its barrier terms do not dominate Ipopt's average complementarity, from
  /// which its adaptive barrier parameter is chosen: unscaled, an inactive limit far above the
  /// loads costs the solve iterations (benchmarks/RESULTS.md, "Scaled load rows").
  double scale = 1.0;
};

/// A squared output in the objective's integrand: weight·h_index².
struct SquaredOutput {
  int index = 0;
  double weight = 1.0;
};

struct OcpProblem {
  std::shared_ptr<const StageFunction> stage;

  Eigen::VectorXd x_lower, x_upper;   ///< nx, at every node
  Eigen::VectorXd u_lower, u_upper;   ///< nu, on every interval

  std::vector<OutputBound> path_constraints;   ///< at both ends of every interval (state_only: along it)
  std::vector<OutputBound> interior_node_constraints;  ///< at nodes 1..N-1 (with the interval's control)

  /// nx; NaN entries are free. Nothing is imposed on the controls at the ends: a steady end state
  /// is held by its own controls before t = 0 and after t_f, and the controls may jump there.
  Eigen::VectorXd x_initial, x_final;
  /// Conditions on the final state alone, beside the fixed entries of x_final: final_lower ≤
  /// e(x(t_f)) ≤ final_upper. e is a StageFunction of the nx states and no control (nu() == 0)
  /// whose nh values are all conditions (none of them are dynamics). Null: none.
  std::shared_ptr<const StageFunction> final_conditions;
  Eigen::VectorXd final_lower, final_upper;  ///< nh of final_conditions

  double time_weight = 0.0;              ///< c_T
  std::vector<SquaredOutput> integrand;  ///< Σ c_k h_k²
  /// Q_max. Infinite (the default): the integral of the integrand is the objective's second term.
  /// Finite (> 0): it leaves the objective and is bounded instead, the ε-constraint form of a
  /// trade-off (min t_f with the integral at most Q_max: the shortest shift whose jerk integral
  /// is below a level, in one solve rather than a bisection over fixed durations). The
  /// transcription imposes it normalised, ∫…/Q_max <= 1, so that its violation is relative to
  /// the bound.
  double integral_upper = kInfinity;
  bool integralConstrained() const { return integral_upper < kInfinity; }
  double t_final_lower = 0.0, t_final_upper = kInfinity;

  /// Typical magnitudes for scaling (nx, nu); ones when empty.
  Eigen::VectorXd x_scale, u_scale;
  double t_scale = 1.0;
  double objective_scale = 1.0;  ///< the solver minimises objective_scale × the objective

  int nx() const { return stage->nx(); }
  int nu() const { return stage->nu(); }
  bool freeFinalTime() const { return t_final_upper > t_final_lower; }
};

}  // namespace atshift::ocp
