#pragma once
// The replay of an optimum's controls (docs/model.md §18), independent of the NLP's RK4: the
// controls of a grid trajectory held over each interval (zero-order hold) as prescribed torques
// of the shift's slipping elements, integrated by the simulator's adaptive Dormand–Prince
// (tolerance 1e-10, steps ending at every node), the held elements locked, no lock at
// synchronisation and no rev limiter (the controls as they are).
//
// What it tells: per slipping element ∫ min(0, −tau·slip) dt [J], which is zero when friction
// never motors (a torque against its slip anywhere between the nodes makes it negative), and the
// largest node-state error of the replay against the grid's nodes, relative to per-state scales.
//
// The replay starts from a state in the problem's shift coordinates: the start point of the
// shift, or a stage's start inside a shift made in stages (staged_shift_solver.hpp), where the
// second stage begins at the first one's synchronisation.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/optimization/shift_problem.hpp"
#include "atshift/simulation/simulator.hpp"

namespace atshift {

/// What a replay found: per slipping element of the problem's model (slipping() order) the
/// energy it put in as a motor [J] (<= 0), the largest node-state error relative to the scales,
/// and why there is no replay (a table left, a node missed), or "".
struct GridReplay {
  std::vector<double> negative_dissipation;
  double state_error = 0.0;
  std::string message;
};

/// The simulator's run: `grid`'s controls from `x_start` (the problem's shift coordinates; null:
/// the problem's start point as the steady computation gave it). Throws what simulate() throws.
SimulationResult replayGrid(const ShiftProblem& problem, const ocp::GridTrajectory& grid,
                            const Eigen::VectorXd* x_start = nullptr);

/// replayGrid compared with the grid's nodes, each state relative to its larger size at the
/// problem's two ends (at least 1e-6); a throw of the simulator is the message, with a NaN state
/// error. An empty grid (t_final <= 0) replays nothing.
GridReplay replayAgainstNodes(const ShiftProblem& problem, const ocp::GridTrajectory& grid,
                              const Eigen::VectorXd* x_start = nullptr);

}  // namespace atshift
