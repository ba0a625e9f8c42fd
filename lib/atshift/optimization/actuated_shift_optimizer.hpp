#pragma once
// ActuatedShiftOptimizer: solves the shift under pressure control (actuated_shift_problem.hpp,
// docs/model.md §22) and replays its commands in the simulator.
//
// Min T starts from the torque-controlled min T of the same shift (ShiftOptimizer::minTime): its
// inertia phase at the pressures that give its torques, after the fill and a torque phase of
// kGuessTorqueDuration whose pressures answer constant commands through their lags
// (ActuatedShiftProblem::guessFrom). Without that start the 1→2 did not converge in 1000
// iterations; from it, 272.
//
// The replay (replaySimulation): the optimum's fuel and pressure commands, held over each
// interval, drive the simulator under pressure control (simulator.hpp, "Pressure control") with
// its Coulomb stick-slip law, from the shift's start: the off-going elements stuck at p_max, the
// on-coming ones vented and filling until the fill phase ends. Nothing of the phases is imposed:
// the off-going elements break away, and the on-coming ones lock, where the friction law finds it.
// The replay's breakaway and lock times against the solution's switch times, and its states at the
// nodes against the solution's, check the solution (tests/optimization/test_actuated_shift.cpp).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/ocp/solver_result.hpp"
#include "atshift/optimization/actuated_shift_problem.hpp"
#include "atshift/simulation/control_history.hpp"
#include "atshift/simulation/simulator.hpp"

namespace atshift {

struct ActuatedShiftSolveOptions {
  ActuatedShiftProblem::Grid grid;
  int max_iterations = 1000;
  int print_level = 0;         ///< Ipopt's log level
  double max_cpu_time = 1e6;   ///< per Ipopt solve, the solving thread's CPU seconds
};

struct ActuatedShiftSolution {
  ocp::SolverResult solver;
  std::string message;                      ///< why it did not converge, or empty
  std::vector<ocp::GridTrajectory> phases;  ///< per phase of the problem, each on its own clock [0, T_p]
  /// Per phase, its start on the shift's clock, then the shift's end: phaseCount() + 1 entries [s].
  std::vector<double> phase_start;
  double duration = 0.0;                    ///< the whole shift, fill included [s]
  double torque_controlled_duration = 0.0;  ///< the torque-controlled min T it started from [s]
  bool converged() const { return ocp::converged(solver.status); }
};

class ActuatedShiftOptimizer {
 public:
  /// The torque phase's duration in min T's start [s].
  static constexpr double kGuessTorqueDuration = 0.05;

  ActuatedShiftOptimizer(const ActuatedShiftProblem& problem, ActuatedShiftSolveOptions options);

  const ActuatedShiftProblem& problem() const { return problem_; }
  const ActuatedShiftSolveOptions& options() const { return options_; }

  /// Min T: the whole shift, fill, torque and inertia phase. `start` (a w of minTime's NLP on
  /// options().grid) replaces the start from the torque-controlled min T.
  ActuatedShiftSolution minTime(const Eigen::VectorXd* start = nullptr) const;

  /// The solution's fuel and pressure commands [bar] as a zero-order-hold history: one row per
  /// interval of every phase, on the shift's clock, and one at the shift's end that holds the last
  /// interval's on; its elements are problem().elements().
  ControlHistory commandHistory(const ActuatedShiftSolution& solution) const;
  /// The simulator's setup of the shift under pressure control: the shift's start with its held
  /// elements locked, the off-going elements at p_max (stuck), the on-coming ones vented and
  /// filling for the problem's fill time (lock_on_sync).
  SimulationSetup simulationSetup() const;
  /// The adaptive replay of commandHistory (tolerances 1e-10) over the shift and `extra` of its
  /// duration after it, under the Coulomb law with the problem's actuator width.
  SimulationResult replaySimulation(const ActuatedShiftSolution& solution, double extra = 0.05) const;

 private:
  const ActuatedShiftProblem& problem_;
  ActuatedShiftSolveOptions options_;
};

}  // namespace atshift
