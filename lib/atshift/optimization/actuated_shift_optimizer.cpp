#include "atshift/optimization/actuated_shift_optimizer.hpp"

#include <utility>

#include "atshift/numerics/units.hpp"
#include "atshift/ocp/multi_phase_shooting.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/simulation/shift_profile.hpp"

namespace atshift {

ActuatedShiftOptimizer::ActuatedShiftOptimizer(const ActuatedShiftProblem& problem, ActuatedShiftSolveOptions options)
    : problem_(problem), options_(std::move(options)) {}

ActuatedShiftSolution ActuatedShiftOptimizer::minTime(const Eigen::VectorXd* start) const {
  ActuatedShiftSolution solution;
  ocp::MultiPhaseShooting nlp(problem_.minTime(options_.grid));
  Eigen::VectorXd w0;
  if (start != nullptr) {
    w0 = *start;
  } else {
    ShiftSolveOptions torque_options;
    if (options_.max_cpu_time < 1e6) torque_options.time_budget = options_.max_cpu_time;
    const ShiftSolution reference = ShiftOptimizer(problem_.shiftProblem(), torque_options).minTime();
    if (!reference.converged()) {
      solution.solver.status = reference.solver.status;
      solution.message = "the torque-controlled min T that starts it did not converge (" +
                         std::string(ocp::toString(reference.solver.status)) + ")";
      return solution;
    }
    solution.torque_controlled_duration = reference.duration;
    w0 = nlp.pack(problem_.guessFrom(reference.grid, kGuessTorqueDuration, options_.grid));
  }
  ocp::IpoptOptions ipopt;
  ipopt.max_iterations = options_.max_iterations;
  ipopt.print_level = options_.print_level;
  ipopt.max_cpu_time = options_.max_cpu_time;
  solution.solver = ocp::solveWithIpopt(nlp, w0, ipopt);
  solution.phases = nlp.unpack(solution.solver.primal);
  for (int p = 0; p <= nlp.phaseCount(); ++p) solution.phase_start.push_back(nlp.phaseStartTime(solution.solver.primal, p));
  solution.duration = solution.phase_start.back();
  if (!solution.converged()) solution.message = "Ipopt: " + std::string(ocp::toString(solution.solver.status));
  return solution;
}

ControlHistory ActuatedShiftOptimizer::commandHistory(const ActuatedShiftSolution& solution) const {
  ControlHistory history;
  history.elements = problem_.elements();
  history.zero_order_hold = true;
  history.pressure_commands = true;
  int rows = 1;  // and the end's
  for (const ocp::GridTrajectory& phase : solution.phases) rows += static_cast<int>(phase.U.cols());
  history.values.resize(rows, history.columns());
  int row = 0;
  for (std::size_t p = 0; p < solution.phases.size(); ++p) {
    const ocp::GridTrajectory& phase = solution.phases[p];
    const int N = static_cast<int>(phase.U.cols());
    for (int k = 0; k < N; ++k, ++row) {
      history.times.push_back(solution.phase_start[p] + phase.t_final * k / N);
      history.values.row(row) = phase.U.col(k).transpose();  // [u_f; commands in the channels' order]
    }
  }
  // At the shift's end the last interval's commands hold on (a replay then has a sample there).
  history.times.push_back(solution.duration);
  history.values.row(row) = history.values.row(row - 1);
  return history;
}

SimulationSetup ActuatedShiftOptimizer::simulationSetup() const {
  const ShiftProblem& shift = problem_.shiftProblem();
  SimulationSetup setup = shiftSetup(shift.shift(), shift.start());
  const Gearbox& box = shift.powertrain().gearbox();
  const int E = box.numElements();
  setup.pressures = Eigen::VectorXd::Zero(E);
  setup.fill_until.assign(static_cast<std::size_t>(E), 0.0);
  // The first phase's initial pressures, in the channels' order (ActuatedShiftProblem::initialState).
  const Eigen::VectorXd x0 = problem_.initialState();
  const ActuatedPowertrainDynamics& first = problem_.hasFill() ? problem_.fillModel() : problem_.torqueModel();
  for (std::size_t k = 0; k < problem_.elements().size(); ++k)
    setup.pressures[problem_.elements()[k]] = x0[first.layout().pressure(static_cast<int>(k))];
  for (int e : shift.shift().on_coming) setup.fill_until[static_cast<std::size_t>(e)] = problem_.fillTime();
  return setup;
}

SimulationResult ActuatedShiftOptimizer::replaySimulation(const ActuatedShiftSolution& solution, double extra) const {
  const ControlHistory history = commandHistory(solution);
  SimulationOptions options;
  options.integrator = Integrator::Adaptive;
  options.friction = FrictionLaw::Coulomb;
  options.duration = solution.duration * (1.0 + extra);
  int intervals = 0;
  for (const ocp::GridTrajectory& phase : solution.phases) intervals += static_cast<int>(phase.U.cols());
  options.step = solution.duration / (16.0 * intervals);
  options.max_step = solution.duration / intervals;
  options.relative_tolerance = options.absolute_tolerance = 1e-10;
  options.grade_percent = problem_.shiftProblem().gradePercent();
  options.stop_on_interrupt = false;
  options.actuator_width_fraction = problem_.widthFraction();
  return simulate(problem_.shiftProblem().powertrain(), simulationSetup(), history, options);
}

}  // namespace atshift
