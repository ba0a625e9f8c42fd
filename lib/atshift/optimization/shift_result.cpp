#include "atshift/optimization/shift_result.hpp"

#include <utility>

#include "atshift/powertrain/quasi_steady_point.hpp"

namespace atshift {
namespace {

/// `values` by the names of the elements `indices` lists.
std::vector<NamedValue> byElement(const Gearbox& box, const std::vector<int>& indices, const std::vector<double>& values) {
  std::vector<NamedValue> named;
  for (std::size_t k = 0; k < indices.size() && k < values.size(); ++k) named.push_back({box.elements[indices[k]].name, values[k]});
  return named;
}

/// Where the shift leaves the vehicle and, in a pedal shift, the engine (ShiftResult::End), from
/// the end state `x` in the target gear's coordinates (none without a grid).
ShiftResult::End endOf(const ShiftProblem& problem, const std::optional<Eigen::VectorXd>& x) {
  ShiftResult::End end;
  const auto& vehicle = problem.powertrain().vehicle;
  if (x) end.speed_kmh = vehicle.speedKmhFromWheelSpeed((*x)[problem.targetModel().state().wheelSpeed()]);
  if (!problem.pedal()) return end;
  end.engine_end = problem.engineEnd();
  // A free engine (a power-off shift) settles through the converter after the shift: how far
  // above its quasi-steady speed at the end speed it ends (below it, negative, after a
  // single-swap downshift).
  if (problem.engineEnd() != EngineEnd::Free || !end.speed_kmh) return end;
  try {
    const OperatingPoint op = quasiSteadyOperatingPoint(problem.powertrain(), problem.shift().to, *end.speed_kmh,
                                                        problem.demandedFuel(), problem.gradePercent());
    end.engine_excess = (*x)[StateLayout::engineSpeed()] - op.engine_speed;
  } catch (const std::exception&) {
    // no quasi-steady point at the end speed: the excess stays unknown
  }
  return end;
}

/// The last solve's figures and what every solve of the result cost together.
ShiftResult::Statistics statisticsOf(const ocp::SolverResult& solver, int attempts, int total_iterations, double total_wall_time,
                                     double total_cpu_time) {
  ShiftResult::Statistics st;
  st.attempts = attempts;
  st.total_iterations = total_iterations;
  st.total_wall_time = total_wall_time;
  st.total_cpu_time = total_cpu_time;
  st.solver_status = solver.status;
  st.objective_value = solver.objective;
  st.constraint_violation = solver.constraint_violation;
  st.iterations = solver.iterations;
  st.wall_time = solver.wall_time;
  st.cpu_time = solver.cpu_time;
  st.callback_time = solver.callback_time;
  return st;
}

}  // namespace

const char* toString(ShiftStatus status) {
  switch (status) {
    case ShiftStatus::Optimal: return "optimal";
    case ShiftStatus::EndDoesNotHold: return "end_does_not_hold";
    case ShiftStatus::NotRepresentable: return "not_representable";
    case ShiftStatus::NotConverged: return "not_converged";
  }
  return "?";
}

std::string ShiftResult::statusName() const {
  if (control == ShiftControl::Pressure) return !converged() ? "not converged" : optimal() ? "optimal" : "end does not hold";
  return status == ShiftStatus::NotRepresentable ? "not_representable" : ocp::toString(statistics.solver_status);
}

ShiftResult torqueResult(std::shared_ptr<const ShiftProblem> problem, ShiftSolution s, const ShiftSolveOptions& options) {
  const ShiftProblem& p = *problem;
  const PowertrainDynamics& m = p.model();
  const Gearbox& box = p.powertrain().gearbox();
  ShiftResult r;
  r.control = ShiftControl::Torque;
  r.objective = s.objective;
  r.status = s.not_representable ? ShiftStatus::NotRepresentable
             : s.converged()     ? ShiftStatus::Optimal
                                 : ShiftStatus::NotConverged;
  r.end_kind = options.end;
  r.message = s.message;

  ShiftResult::Timing& t = r.timing;
  t.duration = s.shiftDuration();
  t.sync = s.sync_time;
  if (!(p.pedal() && p.engineEnd() == EngineEnd::Free)) t.steady = s.settling_time;
  t.phases.push_back({"inertia", 0.0, s.grid.t_final, static_cast<int>(s.grid.U.cols()), s.substeps});
  const bool settles = s.settle_grid.U.cols() > 0;  // the sync end, or a steady end in two stages
  if (settles)
    t.phases.push_back({"settle", s.grid.t_final, s.settle_grid.t_final, static_cast<int>(s.settle_grid.U.cols()), s.settle_substeps});
  t.in_two_stages = s.in_two_stages;
  if (s.stages.active()) {
    t.through_gear = box.gears[s.stages.through_gear].name;
    t.stage_switch = s.stages.switchTime();
  }

  ShiftResult::Metrics& mt = r.metrics;
  mt.jerk_integral = s.jerk_integral;
  mt.settle_jerk_integral = s.settle_jerk_integral;
  mt.dissipated_energy = byElement(box, m.slipping(), s.dissipated_energy);
  mt.peak_reaction = byElement(box, m.locked(), s.peak_reaction);
  if (settles) mt.settle_peak_reaction = byElement(box, p.targetModel().locked(), s.settle_peak_reaction);
  mt.loads = s.loads;

  r.replay.message = s.replay_message;
  r.replay.negative_dissipation = byElement(box, m.slipping(), s.replay_negative_dissipation);
  r.replay.worst_negative_fraction = s.worstNegativeDissipationFraction();
  r.replay.node_state_error = s.replay_state_error;

  r.end = endOf(p, endStateInTargetGear(p, s));

  r.statistics = statisticsOf(s.solver, s.attempts, s.total_iterations, s.total_solve_time, s.total_cpu_time);
  r.statistics.intervals = options.intervals;
  r.statistics.substeps = s.substeps;
  r.statistics.substeps_chosen = options.substeps == 0;

  r.problem = std::move(problem);
  r.torque = std::move(s);
  return r;
}

ShiftResult pressureResult(std::shared_ptr<const ActuatedShiftProblem> problem, ActuatedShiftSolution s,
                           const ActuatedShiftSolveOptions& options) {
  const ActuatedShiftProblem& p = *problem;
  const Gearbox& box = p.shiftProblem().powertrain().gearbox();
  const ActuatedReplayCheck& replay = s.replay;
  ShiftResult r;
  r.control = ShiftControl::Pressure;
  r.objective = s.objective;
  r.status = !s.converged() ? ShiftStatus::NotConverged : s.endHolds() ? ShiftStatus::Optimal : ShiftStatus::EndDoesNotHold;
  r.end_kind = ShiftEnd::Steady;
  r.message = s.message;

  ShiftResult::Timing& t = r.timing;
  t.duration = s.duration;
  t.sync = replay.sync_time;
  t.steady = s.duration;
  for (int k = 0; k < static_cast<int>(s.phases.size()); ++k) {
    const auto i = static_cast<std::size_t>(k);
    t.phases.push_back({p.phaseName(k), s.phase_start[i], s.phases[i].t_final, static_cast<int>(s.phases[i].U.cols()),
                        k < static_cast<int>(s.substeps.size()) ? s.substeps[i] : options.grid.substeps});
  }
  t.fill = p.fillTime();
  t.breakaway = s.phase_start.empty() ? 0.0 : s.phase_start[static_cast<std::size_t>(p.inertiaPhase())];
  t.torque_controlled_min_time = s.torque_controlled_duration;

  r.metrics.jerk_integral = s.jerk_integral;
  r.metrics.dissipated_energy = byElement(box, p.elements(), replay.dissipated_energy);

  r.replay.message = replay.message;
  r.replay.negative_dissipation = byElement(box, p.elements(), replay.negative_dissipation);
  r.replay.worst_negative_fraction = worstNegativeDissipationFraction(replay.negative_dissipation, replay.dissipated_energy);
  r.replay.node_state_error = replay.node_state_error;
  r.replay.jerk_integral = replay.jerk_integral;
  r.replay.breakaway = replay.breakaway_time;
  r.replay.lock = replay.lock_time;
  r.replay.events = replay.events;
  r.replay.energy_residual = replay.energy_residual;
  r.replay.end_check = replay.end;

  // The end: the inertia phase's last node, its base state (the pressures aside) mapped to the target gear.
  if (!s.phases.empty()) {
    const ocp::GridTrajectory& inertia = s.phases[static_cast<std::size_t>(p.inertiaPhase())];
    const Eigen::VectorXd x = inertia.X.col(inertia.X.cols() - 1).head(p.inertiaModel().base().nx());
    r.end = endOf(p.shiftProblem(), p.shiftProblem().targetState(x));
  }

  r.statistics = statisticsOf(s.solver, s.attempts, s.total_iterations, s.total_solve_time, ShiftResult::kNaN);
  r.statistics.intervals = options.grid.inertia_intervals;
  r.statistics.substeps = options.grid.substeps;
  r.statistics.pressure_grid = options.grid;
  r.statistics.reach = s.reach;

  r.problem = std::shared_ptr<const ShiftProblem>(problem, &problem->shiftProblem());  // aliasing: kept alive by the actuated problem
  r.pressure_problem = std::move(problem);
  r.pressure = std::move(s);
  return r;
}

}  // namespace atshift
