#include "atshift/optimization/grid_replay.hpp"

#include <cmath>
#include <limits>

#include "atshift/simulation/control_history.hpp"
#include "atshift/simulation/shift_profile.hpp"

namespace atshift {

SimulationResult replayGrid(const ShiftProblem& problem, const ocp::GridTrajectory& g, const Eigen::VectorXd* x_start) {
  const PowertrainDynamics& m = problem.model();
  const int N = static_cast<int>(g.U.cols());
  ControlHistory history;
  history.elements = m.slipping();
  history.zero_order_hold = true;
  history.values.resize(N, m.nu());
  for (int k = 0; k < N; ++k) {
    history.times.push_back(g.t_final * k / N);
    history.values.row(k) = g.U.col(k).transpose();
  }
  SimulationSetup setup = shiftSetup(problem.shift(), problem.start());
  if (x_start) {
    const StateLayout& layout = m.state();
    setup.engine_speed = (*x_start)[StateLayout::engineSpeed()];
    setup.body_speeds = m.speedMap() * x_start->segment(1, layout.d);
    setup.torsion = (*x_start)[layout.torsion()];
    setup.wheel_speed = (*x_start)[layout.wheelSpeed()];
  }
  setup.lock_on_sync.clear();  // a replay of the torques as they are, through the whole shift
  SimulationOptions options;
  options.integrator = Integrator::Adaptive;
  options.friction = FrictionLaw::Prescribed;
  options.duration = g.t_final;
  // The controls as they are: the solution keeps w_e <= w_max at its nodes and stage points and
  // may touch it (a bound), and a replay between them may pass it by round-off; a rev limiter
  // would change the fuel there and hide what the controls do.
  options.rev_limiter = false;
  options.step = g.t_final / (N * 16.0);
  options.max_step = g.t_final / N;
  options.relative_tolerance = options.absolute_tolerance = 1e-10;
  options.grade_percent = problem.gradePercent();
  options.stop_on_interrupt = false;
  return simulate(problem.powertrain(), setup, history, options);
}

GridReplay replayAgainstNodes(const ShiftProblem& problem, const ocp::GridTrajectory& g, const Eigen::VectorXd* x_start) {
  const PowertrainDynamics& m = problem.model();
  const Eigen::VectorXd scale = problem.initialState().cwiseAbs().cwiseMax(problem.finalState().cwiseAbs()).cwiseMax(1e-6);
  const int N = static_cast<int>(g.U.cols());
  GridReplay replay;
  replay.negative_dissipation.assign(m.state().s, 0.0);
  if (!(g.t_final > 0.0)) return replay;
  try {
    const SimulationResult result = replayGrid(problem, g, x_start);
    const Eigen::VectorXd negative = negativeDissipation(result);
    for (int k = 0; k < m.state().s; ++k) replay.negative_dissipation[k] = negative[m.slipping()[k]];
    // The node states of the replay (every node is a step end) against the grid's.
    int node = 0;
    for (const SimulationSample& s : result.samples) {
      const double node_time = g.t_final * node / N;
      if (node > N || std::abs(s.t - node_time) > 1e-9 * g.t_final) continue;
      const Eigen::VectorXd x = m.stateFromBodySpeeds(s.engine_speed, s.body_speeds, s.torsion, s.wheel_speed);
      replay.state_error = std::max(replay.state_error, (x - g.X.col(node)).cwiseQuotient(scale).cwiseAbs().maxCoeff());
      ++node;
    }
    if (node != N + 1) replay.message = "the replay met " + std::to_string(node) + " of the nodes";
  } catch (const std::exception& e) {
    replay.message = e.what();
    replay.state_error = std::numeric_limits<double>::quiet_NaN();
  }
  return replay;
}

}  // namespace atshift
