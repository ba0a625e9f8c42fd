#include "atshift/optimization/actuated_shift_optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "atshift/numerics/units.hpp"
#include "atshift/ocp/multi_phase_shooting.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/optimization/trade_off_knee.hpp"
#include "atshift/simulation/shift_profile.hpp"

namespace atshift {

ActuatedShiftOptimizer::ActuatedShiftOptimizer(const ActuatedShiftProblem& problem, ActuatedShiftSolveOptions options)
    : problem_(problem), options_(std::move(options)) {}

ActuatedShiftSolution ActuatedShiftOptimizer::solve(ocp::MultiPhaseShooting& nlp, const ActuatedShiftProblem::Reach& reach,
                                                    const Eigen::VectorXd& w0, ActuatedShiftSolution solution,
                                                    const std::string& mu_strategy) const {
  // The torque-controlled optimizer's settings: diverging attempts abandoned, the Hessian's
  // regularisation capped (shift_solve_options.hpp on why).
  ocp::IpoptOptions ipopt = ShiftSolveOptions{}.ipopt;
  ipopt.max_iterations = options_.max_iterations;
  ipopt.print_level = options_.print_level;
  ipopt.max_cpu_time = options_.max_cpu_time;
  ipopt.stop_requested = options_.stop_requested;
  ipopt.options_file = options_.ipopt_options_file;
  ipopt.mu_strategy = mu_strategy;
  solution.solver = ocp::solveWithIpopt(nlp, w0, ipopt);
  solution.total_iterations += solution.solver.iterations;
  solution.total_solve_time += solution.solver.wall_time;
  solution.phases = nlp.unpack(solution.solver.primal);
  solution.phase_start.clear();
  for (int p = 0; p <= nlp.phaseCount(); ++p) solution.phase_start.push_back(nlp.phaseStartTime(solution.solver.primal, p));
  solution.duration = solution.phase_start.back();
  solution.reach = reach;
  solution.substeps.clear();
  for (int p = 0; p < nlp.phaseCount(); ++p) solution.substeps.push_back(nlp.phase(p).substeps());
  {
    ocp::MultiPhaseShooting jerk(problem_.jerkPhases(options_.grid, reach));  // nlp's layout and steps
    solution.jerk_integral = jerk.integralObjective(solution.solver.primal);
  }
  // A free phase whose duration ends on its bound is on an artificial limit (a phase ends at its
  // event, not at a duration): the torque phase's floor, the inertia phase's time-scale floor,
  // or the longest duration the grid's steps resolve. Reported as such, not as an optimum.
  if (solution.converged())
    for (int p = 0; p < nlp.phaseCount(); ++p) {
      const ocp::OcpProblem& phase = nlp.phase(p).problem();
      const double T = solution.phases[static_cast<std::size_t>(p)].t_final;
      if (!phase.freeFinalTime()) continue;
      const bool low = T <= phase.t_final_lower * (1.0 + 1e-6), high = T >= phase.t_final_upper * (1.0 - 1e-6);
      if (!low && !high) continue;
      solution.solver.status = ocp::SolveStatus::AtArtificialBound;
      solution.message = "the " + std::string(problem_.phaseName(p)) + " phase ends on its " +
                         (low ? "lower" : "upper") + " duration bound (" + std::to_string(low ? phase.t_final_lower : phase.t_final_upper) +
                         " s), a limit of the transcription, not of the shift";
      break;
    }
  if (!solution.converged() && solution.message.empty())
    solution.message = "Ipopt: " + std::string(ocp::toString(solution.solver.status));
  if (solution.converged()) {
    solution.replay = checkReplay(solution);
    if (!solution.replay.end.holds) solution.message = "the end does not hold: " + solution.replay.end.message;
  }
  return solution;
}

namespace {
/// The free phase of `problem` whose converged duration sits on its upper bound, or −1.
int phaseOnUpperBound(const ocp::MultiPhaseProblem& problem, const ActuatedShiftSolution& s) {
  if (s.solver.status != ocp::SolveStatus::AtArtificialBound) return -1;
  for (std::size_t p = 0; p < problem.phases.size(); ++p) {
    const ocp::OcpProblem& phase = problem.phases[p].problem;
    if (phase.freeFinalTime() && s.phases[p].t_final >= phase.t_final_upper * (1.0 - 1e-6)) return static_cast<int>(p);
  }
  return -1;
}
}  // namespace

ActuatedShiftSolution ActuatedShiftOptimizer::minTimeAttempts(const ActuatedShiftProblem::Reach& reach, const Eigen::VectorXd& w0,
                                                              ActuatedShiftSolution solution) const {
  ocp::MultiPhaseShooting nlp(problem_.minTime(options_.grid, reach));
  const int attempts = solution.attempts;
  ActuatedShiftSolution monotone = solve(nlp, reach, w0, solution, "monotone");
  // Another barrier update can mend a failure of the iteration itself, not an exhausted time
  // budget (max_cpu_time would then be spent twice), a stop, an invalid problem or a solve that
  // converged (onto an artificial bound, too).
  const ocp::SolveStatus status = monotone.solver.status;
  const bool retry = status == ocp::SolveStatus::NumericalFailure || status == ocp::SolveStatus::LocalInfeasibility ||
                     status == ocp::SolveStatus::MaximumIterations;
  const bool stopped = options_.stop_requested && options_.stop_requested();
  if (!retry || stopped) return monotone;
  solution.attempts = attempts + 1;
  solution.total_iterations = monotone.total_iterations;
  solution.total_solve_time = monotone.total_solve_time;
  return solve(nlp, reach, w0, std::move(solution), "adaptive");
}

ActuatedShiftSolution ActuatedShiftOptimizer::minTime(const Eigen::VectorXd* start) const {
  ActuatedShiftSolution solution;
  const ocp::MultiPhaseLayout nlp = problem_.minTime(options_.grid).layout();  // the layout of w (the reach changes only the steps)
  Eigen::VectorXd w0;
  if (start != nullptr) {
    w0 = *start;
  } else {
    ShiftSolveOptions torque_options;
    if (options_.max_cpu_time < 1e6) torque_options.time_budget = options_.max_cpu_time;
    torque_options.ipopt.stop_requested = options_.stop_requested;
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
  // The phases' bounds follow the shift, not the grid: each free phase may last kStartReach times
  // its start's duration, and up to kWideningReach times the shift the start comes from.
  const std::vector<ocp::GridTrajectory> from = nlp.unpack(w0);
  const double torque_start = from[static_cast<std::size_t>(problem_.torquePhase())].t_final;
  const double inertia_start = from[static_cast<std::size_t>(problem_.inertiaPhase())].t_final;
  const double widest = kWideningReach * (solution.torque_controlled_duration > 0.0 ? solution.torque_controlled_duration
                                                                                     : torque_start + inertia_start);
  ActuatedShiftProblem::Reach reach{kStartReach * torque_start, kStartReach * inertia_start};
  ActuatedShiftSolution s = minTimeAttempts(reach, w0, solution);
  // On an upper bound below the widest: the bound doubled (to at most the widest), min T again
  // from its solution; only a solution on the widest bound, or one the steps cannot buy
  // (kMaxSubsteps), stays at an artificial bound.
  for (int round = 0; round < 4; ++round) {
    const int p = phaseOnUpperBound(problem_.minTime(options_.grid, reach), s);
    if (p < 0 || (options_.stop_requested && options_.stop_requested())) break;
    const double bound = s.phases[static_cast<std::size_t>(p)].t_final;
    ActuatedShiftProblem::Reach wider = reach;
    (p == problem_.torquePhase() ? wider.torque : wider.inertia) = std::min(widest, 2.0 * bound);
    const double longest = problem_.minTime(options_.grid, wider).phases[static_cast<std::size_t>(p)].problem.t_final_upper;
    if (longest <= bound * (1.0 + 1e-6)) break;  // the widest, or no more steps to be had (kMaxSubsteps)
    reach = wider;
    ActuatedShiftSolution widened = s;
    widened.attempts = s.attempts + 1;
    widened.message.clear();
    widened.replay = ActuatedReplayCheck{};
    widened = minTimeAttempts(reach, s.solver.primal, std::move(widened));
    if (!widened.converged() && widened.solver.status != ocp::SolveStatus::AtArtificialBound) {
      // The solution on the narrower bound stands, and says what widening it gave.
      s.attempts = widened.attempts;
      s.total_iterations = widened.total_iterations;
      s.total_solve_time = widened.total_solve_time;
      s.message += "; with the " + std::string(problem_.phaseName(p)) + " phase's bound widened to " + std::to_string(longest) +
                   " s, min T did not converge (" + ocp::toString(widened.solver.status) + ")";
      break;
    }
    s = std::move(widened);
  }
  return s;
}

ActuatedShiftSolution ActuatedShiftOptimizer::minJerk(double duration, const ActuatedShiftSolution& warm) const {
  ActuatedShiftSolution solution;
  solution.objective = ShiftObjective::MinJerk;
  solution.torque_controlled_duration = warm.torque_controlled_duration;
  std::vector<ocp::GridTrajectory> start = warm.phases;
  ocp::GridTrajectory& inertia = start[static_cast<std::size_t>(problem_.inertiaPhase())];
  inertia.t_final = std::max(inertia.t_final + duration - warm.duration, 0.1 * inertia.t_final);
  const double rest = duration - inertia.t_final - problem_.fillTime();  // the torque phase's share when the inertia phase cannot give it
  if (rest > 0.0) start[static_cast<std::size_t>(problem_.torquePhase())].t_final = rest;
  // The warm solution's reach, widened to the stretched phases (min A's phases end at their events
  // within the fixed whole).
  ActuatedShiftProblem::Reach reach = warm.reach;
  reach.torque = std::max(reach.torque, start[static_cast<std::size_t>(problem_.torquePhase())].t_final);
  reach.inertia = std::max(reach.inertia, kStartReach * inertia.t_final);
  ocp::MultiPhaseShooting nlp(problem_.minJerk(duration, options_.grid, reach));
  return solve(nlp, reach, nlp.pack(start), std::move(solution));
}

namespace {

std::string frontLine(const ActuatedShiftProblem& problem, const std::string& what, const ActuatedShiftSolution& s) {
  char line[220];
  std::snprintf(line, sizeof line, "%-8s T = %.5f s  breakaway %.5f s  sync %.5f s  A = %-10.4g %s, %d iterations, %.2f s",
                what.c_str(), s.duration,
                s.phase_start.empty() ? 0.0 : s.phase_start[static_cast<std::size_t>(problem.inertiaPhase())],
                s.replay.sync_time, s.jerk_integral, ocp::toString(s.solver.status), s.solver.iterations, s.solver.wall_time);
  return line;
}

}  // namespace

ActuatedShiftSolution ActuatedShiftOptimizer::endOfFront(const ActuatedShiftSolution& min_time, double jerk_tolerance,
                                                         std::string* definition,
                                                         const std::function<void(const std::string&)>& progress) const {
  const double target = jerk_tolerance * min_time.jerk_integral;
  const auto tell = [&](const std::string& what, const ActuatedShiftSolution& s) {
    if (progress) progress(frontLine(problem_, what, s));
  };
  const auto stopped = [&] { return options_.stop_requested && options_.stop_requested(); };
  const auto attempt = [&](double T, const ActuatedShiftSolution& from, ActuatedShiftSolution* out) {
    try {
      *out = minJerk(T, from);
    } catch (const std::invalid_argument&) {  // beyond what the grid resolves
      return false;
    }
    tell("end?", *out);
    return true;
  };
  ActuatedShiftSolution low = min_time, high, trial;
  bool bracketed = false;
  double step = 0.05 * min_time.duration;
  for (int i = 0; i < 10 && !bracketed && !stopped(); ++i) {
    if (!attempt(low.duration + step, low, &trial)) break;
    if (!trial.converged()) {
      step *= 0.5;  // a failed widening step is halved, not doubled
      continue;
    }
    if (trial.jerk_integral <= target) {
      high = trial;
      bracketed = true;
    } else {
      low = trial;
      step *= 2.0;
    }
  }
  if (!bracketed) {
    // No end: the longest point above the tolerance stands for it, with its own status, and the
    // front says it is incomplete.
    if (definition)
      *definition = stopped() ? "stopped before the end of the front was found"
                              : "no min A within the durations tried reached a jerk integral of " +
                                    std::to_string(jerk_tolerance) + " of min T's; the longest converged is at " +
                                    std::to_string(low.duration) + " s";
    ActuatedShiftSolution none = low;
    none.message = definition ? *definition : "no end of the front";
    none.end_of_front_found = false;
    return none;
  }
  for (int i = 0; i < 4 && !stopped(); ++i) {
    if (!attempt(0.5 * (low.duration + high.duration), low, &trial) || !trial.converged()) break;
    (trial.jerk_integral <= target ? high : low) = trial;
  }
  if (definition) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "the shortest min A found with a jerk integral at most %g of min T's (%.4g), to within %.2g s",
                  jerk_tolerance, target, high.duration - low.duration);
    *definition = text;
  }
  return high;
}

ActuatedTradeOffFront ActuatedShiftOptimizer::tradeOff(int points, double jerk_tolerance,
                                                        const std::function<void(const std::string&)>& progress) const {
  ActuatedTradeOffFront front;
  const auto tell = [&](const std::string& what, const ActuatedShiftSolution& s) {
    if (progress) progress(frontLine(problem_, what, s));
  };
  front.points.push_back(minTime());
  tell("min T", front.points.back());
  if (!front.points.back().converged() || points < 2) return front;
  const ActuatedShiftSolution end = endOfFront(front.points.front(), jerk_tolerance, &front.end_definition, progress);
  if (!end.end_of_front_found || !end.converged()) return front;  // incomplete: min T alone, end_definition says why
  tell("end", end);
  const double T0 = front.points.front().duration, T1 = end.duration;
  for (int i = 1; i + 1 < points; ++i) {
    if (options_.stop_requested && options_.stop_requested()) break;
    // From the last converged point: a failed one is no start for the next.
    const ActuatedShiftSolution* previous = &front.points.front();
    for (const ActuatedShiftSolution& p : front.points)
      if (p.converged()) previous = &p;
    front.points.push_back(minJerk(T0 + (T1 - T0) * i / (points - 1), *previous));
    tell("point " + std::to_string(i), front.points.back());
  }
  front.points.push_back(end);
  front.complete = static_cast<int>(front.points.size()) == points &&
                   std::all_of(front.points.begin(), front.points.end(), [](const ActuatedShiftSolution& s) { return s.converged(); });
  std::vector<double> durations, jerks;
  for (const ActuatedShiftSolution& p : front.points) {
    durations.push_back(p.duration);
    jerks.push_back(p.jerk_integral);
  }
  front.compromise = frontKnee(durations, jerks);
  return front;
}

ControlHistory actuatedCommandHistory(const ActuatedShiftProblem& problem, const ActuatedShiftSolution& solution) {
  if (solution.phases.empty()) throw std::invalid_argument("actuatedCommandHistory: the solution has no phases");
  ControlHistory history;
  history.elements = problem.elements();
  history.zero_order_hold = true;
  history.pressure_commands = true;
  int rows = 1;  // and the end's
  for (const ocp::GridTrajectory& phase : solution.phases) rows += static_cast<int>(phase.U.cols());
  history.values.resize(rows, history.columns());
  const double fuel_max = problem.shiftProblem().powertrain().engine.fuelMax();
  int row = 0;
  for (std::size_t p = 0; p < solution.phases.size(); ++p) {
    const ocp::GridTrajectory& phase = solution.phases[p];
    const ActuatedPowertrainDynamics& m = problem.phaseModel(static_cast<int>(p));
    const int N = static_cast<int>(phase.U.cols());
    for (int k = 0; k < N; ++k, ++row) {
      history.times.push_back(solution.phase_start[p] + phase.t_final * k / N);
      // [u_f; commands in the channels' order], within their ranges: the solver holds its bounds
      // to its tolerance only, and a control history must be within them (formats.md §4).
      history.values(row, 0) = std::clamp(phase.U(ActuatedLayout::fuel(), k), 0.0, fuel_max);
      for (int c = 0; c < m.layout().m; ++c)
        history.values(row, 1 + c) = std::clamp(phase.U(m.layout().command(c), k), 0.0, m.actuator(c).maxPressure() / kPascalPerBar);
    }
  }
  // At the shift's end the target gear's own commands, as a controller gives them once the shift is
  // over (a replay then has a sample there, and its settle window tests the end).
  history.times.push_back(solution.duration);
  history.values.row(row) = problem.settleCommands().transpose();
  history.values(row, 0) = std::clamp(history.values(row, 0), 0.0, fuel_max);
  return history;
}

ControlHistory ActuatedShiftOptimizer::commandHistory(const ActuatedShiftSolution& solution) const {
  return actuatedCommandHistory(problem_, solution);
}

SimulationSetup ActuatedShiftOptimizer::simulationSetup() const {
  const ShiftProblem& shift = problem_.shiftProblem();
  return pressureControlSetup(shift.powertrain().gearbox(), shift.shift(), shift.start());
}

SimulationResult ActuatedShiftOptimizer::replaySimulation(const ActuatedShiftSolution& solution, double extra) const {
  const ControlHistory history = commandHistory(solution);
  SimulationOptions options;
  options.integrator = Integrator::Adaptive;
  options.friction = FrictionLaw::Coulomb;
  options.duration = solution.duration * (1.0 + extra);
  // The controls as they are: the solution keeps w_e <= w_max at its nodes and stage points and
  // may touch it (a bound), and a replay between them may pass it by round-off; a rev limiter
  // would change the fuel there and hide what the controls do.
  options.rev_limiter = false;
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

ActuatedReplayCheck ActuatedShiftOptimizer::checkReplay(const ActuatedShiftSolution& solution) const {
  ActuatedReplayCheck check;
  SimulationResult replay;
  const double window = std::max(0.05 * solution.duration, problem_.settleWindow());
  try {
    replay = replaySimulation(solution, window / solution.duration);
  } catch (const std::exception& e) {
    check.message = e.what();
    check.end.message = "no replay: " + check.message;
    return check;
  }
  const Shift& shift = problem_.shiftProblem().shift();
  const auto among = [](const std::vector<int>& list, int e) { return std::find(list.begin(), list.end(), e) != list.end(); };
  check.events = static_cast<int>(replay.events.size());
  for (const FrictionEvent& event : replay.events) {
    if (std::isnan(check.breakaway_time) && event.kind == FrictionEventKind::Breakaway && among(shift.off_going, event.element))
      check.breakaway_time = event.t;
    if (event.kind == FrictionEventKind::Stick && among(shift.on_coming, event.element)) check.lock_time = event.t;
  }
  check.energy_residual = replay.energyResidualRelative();
  // The node states: each phase's model state and pressures read off the replay's sample at the
  // node (every node is a jump of the zero-order hold, so a step ends there).
  const std::vector<int>& elements = problem_.elements();
  double worst = 0.0;
  int matched = 0, nodes = 0;
  std::size_t next = 0;
  for (int p = 0; p < problem_.phaseCount(); ++p) {
    const ActuatedPowertrainDynamics& m = problem_.phaseModel(p);
    const ocp::GridTrajectory& g = solution.phases[static_cast<std::size_t>(p)];
    const Eigen::VectorXd scale = g.X.cwiseAbs().rowwise().maxCoeff().cwiseMax(1e-6);
    const int N = static_cast<int>(g.U.cols());
    Eigen::VectorXd x(m.nx());
    for (int k = 0; k <= N; ++k, ++nodes) {
      const double t = solution.phase_start[static_cast<std::size_t>(p)] + g.t_final * k / N;
      while (next < replay.samples.size() && replay.samples[next].t < t - 1e-9 * solution.duration) ++next;
      // The last sample at the node's time: after an event there, the state it leaves in.
      std::size_t at = next;
      while (at + 1 < replay.samples.size() && replay.samples[at + 1].t <= t + 1e-9 * solution.duration) ++at;
      if (at >= replay.samples.size() || std::abs(replay.samples[at].t - t) > 1e-9 * solution.duration) continue;
      const SimulationSample& sample = replay.samples[at];
      x.head(m.base().nx()) = m.base().stateFromBodySpeeds(sample.engine_speed, sample.body_speeds, sample.torsion, sample.wheel_speed);
      for (int c = 0; c < m.layout().m; ++c) x[m.layout().pressure(c)] = sample.pressures[elements[static_cast<std::size_t>(c)]];
      worst = std::max(worst, (x - g.X.col(k)).cwiseQuotient(scale).cwiseAbs().maxCoeff());
      ++matched;
    }
  }
  check.node_state_error = worst;
  if (matched != nodes) check.message = "the replay met " + std::to_string(matched) + " of the " + std::to_string(nodes) + " nodes";
  // Over [0, duration]: the dissipations, the jerk integral and the synchronisation.
  check.dissipated_energy.assign(elements.size(), 0.0);
  check.negative_dissipation.assign(elements.size(), 0.0);
  check.jerk_integral = 0.0;
  const std::vector<SimulationSample>& samples = replay.samples;
  for (std::size_t i = 1; i < samples.size() && samples[i].t <= solution.duration * (1.0 + 1e-12); ++i) {
    const double dt = samples[i].t - samples[i - 1].t;
    for (std::size_t c = 0; c < elements.size(); ++c) {
      const double p0 = samples[i - 1].element_power[elements[c]], p1 = samples[i].element_power[elements[c]];
      check.dissipated_energy[c] += 0.5 * dt * (p0 + p1);
      check.negative_dissipation[c] += 0.5 * dt * (std::min(0.0, p0) + std::min(0.0, p1));
    }
    check.jerk_integral += 0.5 * dt * (samples[i - 1].jerk * samples[i - 1].jerk + samples[i].jerk * samples[i].jerk);
  }
  check.sync_time = 0.0;
  for (int e : shift.on_coming) {
    const double band = ShiftSolution::kSyncSlipFraction * std::abs(samples.front().element_slips[e]);
    for (std::size_t i = samples.size(); i-- > 0;) {
      if (std::abs(samples[i].element_slips[e]) <= band) continue;
      double t = samples[i].t;  // the last sample outside the band; it enters between it and the next
      if (i + 1 < samples.size()) {
        const double s0 = std::abs(samples[i].element_slips[e]), s1 = std::abs(samples[i + 1].element_slips[e]);
        t += (samples[i + 1].t - samples[i].t) * (s0 - band) / (s0 - s1);
      }
      check.sync_time = std::max(check.sync_time, t);
      break;
    }
  }
  check.end = endCheck(solution, replay, window);
  return check;
}

ActuatedEndCheck ActuatedShiftOptimizer::endCheck(const ActuatedShiftSolution& solution, const SimulationResult& replay,
                                                  double window) const {
  ActuatedEndCheck end;
  end.settle_window = window;
  const Gearbox& box = problem_.shiftProblem().powertrain().gearbox();
  const std::vector<int>& elements = problem_.elements();
  const int n_off = static_cast<int>(problem_.shiftProblem().shift().off_going.size());
  // The solution's end in the target gear's model: off-going slipping (outputs [tau, C(p, v)]),
  // on-coming holding (outputs [C − rho, C + rho]).
  const ActuatedPowertrainDynamics& target = problem_.targetModel();
  const ocp::GridTrajectory& inertia = solution.phases[static_cast<std::size_t>(problem_.inertiaPhase())];
  const Eigen::VectorXd x = problem_.targetState(inertia.X.col(inertia.X.cols() - 1));
  ActuatedPowertrainDynamicsData data = target.createData();
  target.calc(data, x, Eigen::VectorXd::Zero(target.nu()), TableBounds::Extend);
  const double t_f = solution.duration, lock_tolerance = 1e-4 * t_f;
  // The replay's sample at t_f (the last one there), and the window after it.
  std::size_t at = 0;
  while (at + 1 < replay.samples.size() && replay.samples[at + 1].t <= t_f * (1.0 + 1e-12)) ++at;
  const SimulationSample& last = replay.samples.back();
  for (const FrictionEvent& event : replay.events) {
    const bool lock = event.kind == FrictionEventKind::Stick &&
                      std::find(elements.begin() + n_off, elements.end(), event.element) != elements.end();
    if (event.t > t_f * (1.0 + 1e-12) && !(lock && event.t <= t_f + lock_tolerance)) ++end.window_events;
  }
  std::string problems;
  const auto fail = [&](const std::string& what) { problems += (problems.empty() ? "" : "; ") + what; };
  char text[240];
  for (int k = 0; k < static_cast<int>(elements.size()); ++k) {
    const int e = elements[static_cast<std::size_t>(k)];
    ActuatedEndCheck::Element el;
    el.name = box.elements[e].name;
    el.on_coming = k >= n_off;
    el.pressure = x[target.layout().pressure(k)];
    const double a = data.values[target.layout().channelOutput(k, 0)], b = data.values[target.layout().channelOutput(k, 1)];
    if (el.on_coming) {
      el.torque = 0.5 * std::abs(b - a);
      el.capacity = 0.5 * (a + b);
    } else {
      el.torque = std::abs(a);
      el.capacity = target.actuator(k).staticCapacity(el.pressure * kPascalPerBar).value;
      el.released_torque = ActuatedShiftProblem::kReleasedTorque * box.elements[e].capacity;
    }
    el.replay_torque = std::abs(replay.samples[at].element_torques[e]);
    el.replay_capacity = replay.samples[at].element_capacities[e];
    el.window_peak_torque = el.window_peak_slip = el.window_dissipation = 0.0;
    for (std::size_t i = at + 1; i < replay.samples.size(); ++i) {
      const SimulationSample& s0 = replay.samples[i - 1];
      const SimulationSample& s1 = replay.samples[i];
      el.window_peak_torque = std::max(el.window_peak_torque, std::abs(s1.element_torques[e]));
      if (s1.t > t_f + lock_tolerance) el.window_peak_slip = std::max(el.window_peak_slip, std::abs(s1.element_slips[e]));
      el.window_dissipation += 0.5 * (s1.t - s0.t) * (s0.element_power[e] + s1.element_power[e]);
    }
    el.window_end_capacity = last.element_capacities[e];
    const double slack = ActuatedEndCheck::kTolerance;
    if (!el.on_coming) {
      for (const auto& [what, torque] : {std::pair<const char*, double>{"at the end", el.torque}, {"in the replay's settle window",
                                                                                              el.window_peak_torque}})
        if (torque > el.released_torque * (1.0 + slack)) {
          std::snprintf(text, sizeof text, "off-going %s drags %.4g N·m %s (%.3g bar), more than its released torque %.4g N·m",
                        el.name.c_str(), torque, what, el.pressure, el.released_torque);
          fail(text);
        }
    } else {
      if (el.capacity < el.torque * (1.0 - slack)) {
        std::snprintf(text, sizeof text, "on-coming %s cannot hold its %.4g N·m at the end, its static capacity %.4g N·m",
                      el.name.c_str(), el.torque, el.capacity);
        fail(text);
      }
      // Locked: no slip beyond the integrator's tolerance of its speeds.
      if (el.window_peak_slip > 1e-6 * std::max(1.0, std::abs(replay.samples.front().element_slips[e]))) {
        std::snprintf(text, sizeof text, "on-coming %s slips %.3g rad/s in the replay's settle window", el.name.c_str(),
                      el.window_peak_slip);
        fail(text);
      }
    }
    end.elements.push_back(el);
  }
  if (end.window_events > 0) fail(std::to_string(end.window_events) + " stick-slip events in the replay's settle window");
  end.holds = problems.empty();
  end.message = problems;
  return end;
}

}  // namespace atshift
