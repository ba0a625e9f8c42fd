#pragma once
// A solved shift (shift_optimizer.hpp): its grid, the metrics computed on the RK4 steps the NLP
// took (duration, synchronisation, jerk integral, energy dissipated per slipping element, peak
// reactions, loads), the trajectory sampled at every step, the replay's friction check, and what
// the solves behind it cost.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/optimization/shift_loads.hpp"
#include "atshift/optimization/shift_problem.hpp"

namespace atshift {

/// The optimal trajectory sampled at every RK4 step (and the nodes), with the model's outputs.
struct SampledTrajectory {
  std::vector<double> t;
  Eigen::MatrixXd x, u, y;  ///< columns are samples
};

struct ShiftSolution {
  ShiftObjective objective = ShiftObjective::MinTime;
  ocp::SolverResult solver;
  ocp::GridTrajectory grid;          ///< the inertia phase
  ocp::GridTrajectory settle_grid;   ///< the settle phase in the target gear (ShiftEnd::Sync, in_two_stages), or empty
  int settle_substeps = 0;
  /// The inertia phase's duration t_f: with steady ends in one phase (the paper's x(t_f) = x_T),
  /// the time at which the whole powertrain has reached the target gear's steady point; with a
  /// settle phase (the sync end, in_two_stages) the synchronisation time. shiftDuration() is
  /// what min T minimises.
  double duration = 0.0;
  /// Synchronisation: from this time on every on-coming element's slip stays within
  /// kSyncSlipFraction of its slip at the start (linear between RK4 samples). The rest of the
  /// duration is the engine and converter settling to the steady point. Why a band of 1 % (a
  /// few rpm, the order of a controller's synchronisation threshold) rather than zero: once the
  /// slip has reached zero, a piecewise-constant torque cannot follow the holding torque, so
  /// the slip returns to zero at every node and dips by a fraction of a per cent between them.
  double sync_time = 0.0;
  /// When the target steady point is reached: t_f with steady ends in one phase, T_0 + T_1 with a
  /// settle phase.
  double settling_time = 0.0;
  static constexpr double kSyncSlipFraction = 1e-2;
  double jerk_integral = 0.0;         ///< ∫(da/dt)² dt over the whole solution (both phases where there is a settle phase)
  double settle_jerk_integral = 0.0;  ///< its settle phase's part, or zero
  /// The shift's own jerk: the inertia phase's, up to synchronisation with ShiftEnd::Sync; all of
  /// it for the steady end reached in two stages (in_two_stages), whose shift ends at the steady point.
  double shiftJerkIntegral() const { return in_two_stages ? jerk_integral : jerk_integral - settle_jerk_integral; }
  std::vector<double> dissipated_energy;  ///< per slipping element [J]
  /// The controls replayed as prescribed torques by the simulator's adaptive Dormand–Prince
  /// integrator (steps ending at every node, tolerance 1e-10), independent of the NLP's RK4:
  /// per slipping element, ∫min(0, −tau·slip) dt [J] (<= 0; zero when friction never motors)
  /// and the largest node-state error of the replay relative to the states' scales.
  std::vector<double> replay_negative_dissipation;
  double replay_state_error = 0.0;
  std::string replay_message;  ///< why there is no replay (it left a table), or empty
  /// max over elements of −replay_negative_dissipation / dissipated_energy.
  double worstNegativeDissipationFraction() const;
  /// The duration, the jerk integral and every sample of the trajectory are finite (not finite
  /// is a bug, which sweeps and maps report); an interrupted solve has no outputs to judge.
  bool outputsFinite() const;
  std::vector<double> peak_reaction;      ///< per locked element of the inertia phase (the held ones) [N·m]
  /// Per locked element of the target gear in the settle phase (ShiftProblem::targetModel()'s
  /// locked() order, the on-coming ones included) [N·m]; empty without a settle phase.
  std::vector<double> settle_peak_reaction;
  /// What the trajectory puts on the shaft, the elements and the gearsets (shift_loads.hpp), from
  /// `trajectory`'s samples.
  ShiftLoads loads;
  SampledTrajectory trajectory;
  int substeps = 0;  ///< M used
  /// Solves tried before this one converged (or the last one failed); for an end of the front
  /// (ShiftOptimizer::endOfFront), every solve of its search.
  int attempts = 1;
  /// Ipopt's iterations, wall time and CPU time over every solve this result took (the ladder's
  /// failed attempts and the homotopy included); solver.iterations, solver.wall_time and
  /// solver.cpu_time are the last solve's. The time budget counts total_cpu_time.
  int total_iterations = 0;
  double total_solve_time = 0.0;
  double total_cpu_time = 0.0;
  /// Adds what `other`'s solves cost (its attempts, iterations and times) to this result's.
  void addCostOf(const ShiftSolution& other) {
    attempts += other.attempts;
    total_iterations += other.total_iterations;
    total_solve_time += other.total_solve_time;
    total_cpu_time += other.total_cpu_time;
  }
  std::string message;  ///< why the status is what it is, where the solver's word is not enough
  /// The steady end reached in two stages (ShiftOptimizer::minTime's last form): every on-coming
  /// element locks at synchronisation (grid, duration T_0 = sync_time), and the target gear,
  /// locked, then reaches its steady point (settle_grid); min T minimised the whole time to it,
  /// settling_time = T_0 + T_1. A locked element holds with a reaction of either sign within its
  /// capacity, where the one-phase form keeps an on-coming torque's friction direction to the end.
  bool in_two_stages = false;
  /// A skip shift made in stages through an intermediate gear (staged_shift_solver.hpp): the gear
  /// (-1: not in stages) and each stage's grid. The grid and the samples are the whole shift's;
  /// duration and settling_time are T_0 + T_1.
  struct Stages {
    int through_gear = -1;
    /// Each stage's own grid, in its own coordinates (StagedShiftProblem::stage(k)'s shift).
    std::array<ocp::GridTrajectory, 2> grids;
    bool active() const { return through_gear >= 0; }
    /// When the first stage's on-coming elements lock: T_0.
    double switchTime() const { return grids[0].t_final; }
  };
  Stages stages;
  /// What min T minimises: the time to the steady point with the steady end (settling_time, which
  /// is `duration` in the one-phase form), the synchronisation time with the sync end (`duration`).
  double shiftDuration() const { return in_two_stages ? settling_time : duration; }
  /// min T found no shift, and the same shift with the slip directions free found one whose
  /// slips change sign (ShiftOptimizer::minTime): the optimum needs what this form of the
  /// problem cannot represent. The solver status stays that of the failed solve.
  bool not_representable = false;
  /// An end of the front (ShiftOptimizer::endOfFront) within the tolerance of a jerk floor above
  /// the tolerance: no duration brings the shift's jerk below it (docs/model.md §16).
  bool at_jerk_floor = false;
  bool converged() const { return ocp::converged(solver.status); }
  /// "not_representable", or the solver's status (ocp::toString).
  std::string statusName() const { return not_representable ? "not_representable" : ocp::toString(solver.status); }
};

/// max over elements of −negative[k] / energy[k] (0 where friction never motors): the replay's
/// worst motoring as a fraction of the element's dissipation.
double worstNegativeDissipationFraction(const std::vector<double>& negative, const std::vector<double>& energy);

/// A solution's end state in the target gear's coordinates: the settle phase's last node (the
/// sync end), or the inertia phase's mapped by ShiftProblem::targetState; empty without a grid.
std::optional<Eigen::VectorXd> endStateInTargetGear(const ShiftProblem& problem, const ShiftSolution& s);

struct TradeOffFront {
  ShiftSolution min_time;
  std::vector<ShiftSolution> points;  ///< increasing duration; points.front() is min T, points.back() the end
  std::string end_definition;         ///< how the end was defined (endOfFront), e.g. "min-jerk below tolerance ..."
  int compromise = 0;                 ///< index into points
  bool complete = false;              ///< every point converged
};


}  // namespace atshift
