// The shift under pressure control (ActuatedShiftProblem, docs/model.md §19): fill, torque and
// inertia phases on the actuated reference powertrain (gearboxes/a40g-hauler-actuated.yaml).
//   - the limit of a fast lag, no fill and a constant mu is the torque-controlled min T of the
//     same shift (4→5 within 1 %; 1→2, on a test file of that limit, within 3 lags), whatever
//     the grid's substeps: the phases' duration bounds follow the shift;
//   - with the file's actuators the 1→2 solves, and its solution keeps the physics of every
//     phase: pressures within their range, the on-coming element below its kiss point while it
//     fills, the off-going element within its capacity until it breaks away and then exactly at
//     it, the target gear able to hold at the end, and holding in a replay continued past it;
//   - the fill and the pressure lag make it longer than the torque-controlled min T by at least
//     the fill time;
//   - halving the smooth positive part's width moves the min T by less than 0.5 %.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <tuple>
#include <string>

#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/multi_phase_shooting.hpp"
#include "atshift/optimization/actuated_shift_optimizer.hpp"
#include "atshift/optimization/actuated_shift_problem.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/optimization/shift_result.hpp"
#include "support/nlp_finite_difference.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

const Powertrain& actuatedHauler() {
  static const Powertrain pt = loadPowertrain(std::string(ATSHIFT_GEARBOX_DIR) + "/a40g-hauler-actuated.yaml");
  return pt;
}

/// The actuated hauler with every actuator changed by `change` (capacities follow C(p_max, 0)).
Powertrain withActuators(const std::function<void(ElementActuator&)>& change) {
  Powertrain pt = actuatedHauler();
  Gearbox box = pt.gearbox();
  for (ShiftElement& e : box.elements) {
    change(*e.actuator);
    e.capacity = e.actuator->staticCapacityAtMaxPressure();
  }
  pt.setGearbox(box);
  return pt;
}

/// tau_p = 1 ms, no fill, mu constant at its static value: the limit of docs/model.md §19.
void fastIdealActuator(ElementActuator& a) {
  a.time_constant = 1e-3;
  a.fill_time = 0.0;
  const double mu = a.friction_mu.front();
  a.friction_slip = {0.0, 2000.0};
  a.friction_mu = {mu, mu};
}

ShiftProblem shiftOf(const Powertrain& pt, const std::string& from, const std::string& to, double speed_kmh) {
  return ShiftProblem(pt, *pt.gearTable().findShift(pt.gearbox(), from, to), speed_kmh);
}

struct ActuatedSolve {
  std::unique_ptr<ActuatedShiftProblem> problem;
  std::unique_ptr<ActuatedShiftOptimizer> optimizer;
  ActuatedShiftSolution solution;
  const ocp::SolverResult& result() const { return solution.solver; }
  double duration() const { return solution.duration; }
};

/// Min T of the actuated problem (ActuatedShiftOptimizer), started from `start` or else from the
/// torque-controlled min T of the same shift.
ActuatedSolve solveMinTime(const ShiftProblem& shift, int substeps, double width_fraction = ClutchActuatorModel::kDefaultWidthFraction,
                           const Eigen::VectorXd* start = nullptr) {
  ActuatedSolve s;
  s.problem = std::make_unique<ActuatedShiftProblem>(shift, width_fraction);
  ActuatedShiftSolveOptions options;
  options.grid.substeps = substeps;
  s.optimizer = std::make_unique<ActuatedShiftOptimizer>(*s.problem, options);
  s.solution = s.optimizer->minTime(start);
  return s;
}

TEST(ActuatedShift, TheLimitOfAFastLagNoFillAndConstantFrictionIsTheTorqueControlledMinTime) {
  // The 4→5: the hauler's packs with the limit's actuators, 8 RK4 steps per interval (1 ms lags
  // over the inertia phase's 50 intervals).
  {
    const ShiftProblem shift = shiftOf(withActuators(fastIdealActuator), "4", "5", 15.0);
    const ShiftSolution torque_controlled = ShiftOptimizer(shift, ShiftSolveOptions{}).minTime();
    ASSERT_TRUE(ocp::converged(torque_controlled.solver.status));
    const ActuatedSolve actuated = solveMinTime(shift, 8);
    ASSERT_TRUE(ocp::converged(actuated.result().status)) << ocp::toString(actuated.result().status);
    EXPECT_FALSE(actuated.problem->hasFill());
    std::printf("4-5: actuated limit %.5f s (%d iterations), torque-controlled %.5f s\n", actuated.duration(),
                actuated.result().iterations, torque_controlled.duration);
    EXPECT_NEAR(actuated.duration() / torque_controlled.duration, 1.0, 0.01)
        << actuated.duration() << " s against " << torque_controlled.duration << " s";
  }
  // The 1→2 on a file of the limit the bundled ones are not (tests/data/powertrain/
  // fast_actuator_hauler.yaml: 12 surfaces at 0.16 m, 1.5 to 17.5 bar, tau_p = 1 ms, no fill,
  // mu = 0.14), on the default 4 substeps and a small grid (10 + 30 intervals). Those steps resolve
  // 40 ms of torque phase and 0.12 s of inertia phase, below the torque-controlled 0.231 s (before
  // issue 32 the solve ended on that bound, 0.2 s on 50 intervals): the phases' bounds follow the
  // shift (each may last 1.5 times its start, the torque-controlled min T), their substeps raised.
  const Powertrain fast = loadPowertrain(testing::dataPath("powertrain/fast_actuator_hauler.yaml"));
  const ShiftProblem shift = shiftOf(fast, "1", "2", 6.0);
  const ActuatedShiftProblem problem(shift);
  ActuatedShiftSolveOptions options;
  options.grid.torque_intervals = 10;
  options.grid.inertia_intervals = 30;
  const ActuatedShiftOptimizer optimizer(problem, options);
  const ActuatedShiftSolution s = optimizer.minTime();
  std::printf("1-2 (fast file): %.5f s, %d iterations, %d attempt(s), substeps %d and %d; torque-controlled %.5f s\n",
              s.duration, s.total_iterations, s.attempts, s.substeps.front(), s.substeps.back(), s.torque_controlled_duration);
  ASSERT_TRUE(s.converged()) << ocp::toString(s.solver.status) << ": " << s.message;  // AtArtificialBound is not
  EXPECT_FALSE(problem.hasFill());
  EXPECT_GT(s.substeps[static_cast<std::size_t>(problem.inertiaPhase())], options.grid.substeps);
  // The tolerance the limit justifies: a first-order lag delays a step of its command by tau_p (the
  // lost torque·time, ∫ e^(−t/tau_p) dt, is tau_p times the step). The on-coming element's apply,
  // the off-going one's release and the end's hold are each such a step: at most 3·tau_p longer.
  // Not shorter than the torque-controlled min T, to the two grids' difference (0.1 %): the
  // actuated shift is one the torque-controlled problem could make.
  const double tau_p = 1e-3, T0 = s.torque_controlled_duration;
  EXPECT_GE(s.duration, T0 * (1.0 - 1e-3));
  EXPECT_LE(s.duration, T0 + 3.0 * tau_p) << s.duration << " s against " << T0 << " s";
  EXPECT_TRUE(s.endHolds()) << s.replay.end.message;
}

// One test for the file's actuators on the 1→2: each of its checks needs the same solve, and under
// the sanitizers (CI) a solve costs about two minutes; ctest runs every test in its own process.
TEST(ActuatedShift, TheOneTwoWithTheFilesActuators) {
  const ActuatedSolve solved = solveMinTime(shiftOf(actuatedHauler(), "1", "2", 6.0), 4);
  const ActuatedSolve* solve = &solved;
  ASSERT_TRUE(ocp::converged(solve->result().status)) << ocp::toString(solve->result().status);
  const ActuatedShiftProblem& p = *solve->problem;
  const std::vector<ocp::GridTrajectory>& phases = solve->solution.phases;
  ASSERT_TRUE(p.hasFill());
  EXPECT_DOUBLE_EQ(phases[p.fillPhase()].t_final, p.fillTime());
  EXPECT_GT(phases[p.torquePhase()].t_final, 0.0);
  const Gearbox& box = actuatedHauler().gearbox();
  // The fill: B5 (off-going) holds, K3 (on-coming) stays at or below its kiss point.
  const ActuatedPowertrainDynamics& fill = p.fillModel();
  const int off = 0, on = 1;  // channel order: off-going, then on-coming
  EXPECT_EQ(box.elements[p.elements()[off]].name, "B5");
  EXPECT_EQ(box.elements[p.elements()[on]].name, "K3");
  const double p_ret_on = fill.actuator(on).returnSpringPressure() / kPascalPerBar;
  EXPECT_LE(phases[p.fillPhase()].X.row(fill.layout().pressure(on)).maxCoeff(), p_ret_on * (1 + 1e-9));
  // Every phase's pressures and commands within [0, p_max]; every holding margin >= 0 at the nodes.
  const std::vector<const ActuatedPowertrainDynamics*> models{&fill, &p.torqueModel(), &p.inertiaModel()};
  for (int phase = 0; phase < 3; ++phase) {
    const ActuatedPowertrainDynamics& m = *models[static_cast<std::size_t>(phase)];
    const ocp::GridTrajectory& g = phases[static_cast<std::size_t>(phase)];
    ActuatedPowertrainDynamicsData data = m.createData();
    for (int k = 0; k < static_cast<int>(g.U.cols()); ++k) {
      m.calc(data, g.X.col(k), g.U.col(k), TableBounds::Extend);
      for (int c = 0; c < m.layout().m; ++c) {
        const double p_max = m.actuator(c).maxPressure() / kPascalPerBar;
        EXPECT_GE(g.X(m.layout().pressure(c), k), -1e-6) << "phase " << phase << " node " << k;
        EXPECT_LE(g.X(m.layout().pressure(c), k), p_max * (1 + 1e-9));
        EXPECT_GE(g.U(m.layout().command(c), k), -1e-6);
        EXPECT_LE(g.U(m.layout().command(c), k), p_max * (1 + 1e-9));
        if (m.channels()[static_cast<std::size_t>(c)].role == ActuatedRole::Holding) {
          EXPECT_GE(data.values[m.layout().channelOutput(c, 0)], -1e-3) << "phase " << phase << " node " << k;
          EXPECT_GE(data.values[m.layout().channelOutput(c, 1)], -1e-3) << "phase " << phase << " node " << k;
        }
      }
    }
  }
  // At the torque phase's end B5 breaks away: its holding torque at its capacity on the side its
  // slip opens to (C + sigma·rho = 0), to a fraction of its capacity.
  {
    const ActuatedPowertrainDynamics& m = p.torqueModel();
    const ocp::GridTrajectory& g = phases[p.torquePhase()];
    ActuatedPowertrainDynamicsData data = m.createData();
    m.calc(data, g.X.col(g.X.cols() - 1), g.U.col(g.U.cols() - 1), TableBounds::Extend);
    const double sigma = p.inertiaModel().channels()[off].slip_sign;
    const double margin = data.values[m.layout().channelOutput(off, sigma > 0 ? 1 : 0)];
    EXPECT_NEAR(margin, 0.0, 1e-6 * box.elements[p.elements()[off]].capacity);
  }
  // The whole shift is longer than its fill, and each later phase is a positive part of it.
  EXPECT_GT(solve->duration(), p.fillTime() + phases[p.torquePhase()].t_final);

  // The fill and the lag make it longer than the torque-controlled min T by at least the fill time.
  // The fill is dead time for the driveline (the engine at the driver's demand, the on-coming
  // element carrying nothing); the lag can only slow the torques down. With the fuel free during
  // the fill the optimiser used it to slow the engine, and the fill cost 114 ms of its 150.
  std::printf("1-2: %.5f s against %.5f s torque-controlled + %.3f s fill\n", solve->duration(), solve->solution.torque_controlled_duration,
              solve->problem->fillTime());
  EXPECT_GE(solve->duration(), solve->solution.torque_controlled_duration + solve->problem->fillTime());

  // The replay: the optimal commands, held over each interval, through the simulator's own
  // pressure lags and stick-slip law (ActuatedShiftOptimizer::replaySimulation), nothing of the
  // phases imposed. B5 breaks away, and K3 locks, where the friction law finds it: at the
  // solution's switch times; the states at every node are the solution's.
  const SimulationResult replay = solve->optimizer->replaySimulation(solve->solution);
  const double breakaway = p.fillTime() + phases[p.torquePhase()].t_final;
  double replay_breakaway = -1.0, replay_lock = -1.0;
  for (const FrictionEvent& event : replay.events) {
    std::printf("replay event: %s %s at %.6f s (hold %.1f N·m, capacity %.1f N·m)\n",
                box.elements[event.element].name.c_str(), toString(event.kind), event.t, event.holding_torque, event.capacity);
    if (event.element == p.elements()[off] && event.kind == FrictionEventKind::Breakaway && replay_breakaway < 0.0)
      replay_breakaway = event.t;
    if (event.element == p.elements()[on] && event.kind == FrictionEventKind::Stick) replay_lock = event.t;
  }
  // B5 breaks away first, and K3 locks at the end. Between them the optimum keeps K3 at a slip of
  // a few mrad/s with its friction torque at what would hold it (the remaining 0.1 s settle the
  // converter to the steady point): where the replay's slip touches zero there, K3 sticks and
  // breaks away again at once, its holding torque at its capacity to 1e-3.
  ASSERT_GE(replay.events.size(), 2u);
  EXPECT_EQ(replay.events.front().element, p.elements()[off]);
  EXPECT_EQ(replay.events.front().kind, FrictionEventKind::Breakaway);
  EXPECT_EQ(replay.events.back().element, p.elements()[on]);
  EXPECT_EQ(replay.events.back().kind, FrictionEventKind::Stick);
  for (std::size_t i = 1; i + 1 < replay.events.size(); ++i) {
    const FrictionEvent& event = replay.events[i];
    EXPECT_EQ(event.element, p.elements()[on]);
    EXPECT_NEAR(std::abs(event.holding_torque), event.capacity, 1e-3 * event.capacity) << "event " << i;
  }
  ASSERT_TRUE(replay.synchronised);
  std::printf("replay: breakaway %.6f s (solution %.6f s), lock %.6f s (solution %.6f s)\n", replay_breakaway, breakaway,
              replay_lock, solve->duration());
  EXPECT_NEAR(replay_breakaway, breakaway, 1e-4 * solve->duration());
  EXPECT_NEAR(replay_lock, solve->duration(), 1e-4 * solve->duration());
  // The node states: each phase's model state and pressures from the replay's sample at the node,
  // against the solution's, relative to each entry's largest magnitude over the phase.
  double worst = 0.0;
  std::string worst_at;
  for (int phase = 0; phase < 3; ++phase) {
    const ActuatedPowertrainDynamics& m = *models[static_cast<std::size_t>(phase)];
    const ocp::GridTrajectory& g = phases[static_cast<std::size_t>(phase)];
    const Eigen::VectorXd scale = g.X.cwiseAbs().rowwise().maxCoeff().cwiseMax(1e-6);
    const int N = static_cast<int>(g.U.cols());
    int found = 0;
    for (int k = 0; k <= N; ++k) {
      const double t = solve->solution.phase_start[static_cast<std::size_t>(phase)] + g.t_final * k / N;
      for (const SimulationSample& sample : replay.samples) {
        if (std::abs(sample.t - t) > 1e-9 * solve->duration()) continue;
        Eigen::VectorXd x(m.nx());
        x.head(m.base().nx()) =
            m.base().stateFromBodySpeeds(sample.engine_speed, sample.body_speeds, sample.torsion, sample.wheel_speed);
        for (int c = 0; c < m.layout().m; ++c) x[m.layout().pressure(c)] = sample.pressures[p.elements()[c]];
        const double error = (x - g.X.col(k)).cwiseQuotient(scale).cwiseAbs().maxCoeff();
        if (error > worst) {
          worst = error;
          worst_at = "phase " + std::to_string(phase) + " node " + std::to_string(k);
        }
        ++found;
        break;
      }
    }
    EXPECT_EQ(found, N + 1) << "phase " << phase << ": the replay has a sample at every node";
  }
  std::printf("replay: largest node-state error %.2e of its scale (%s)\n", worst, worst_at.c_str());
  EXPECT_LT(worst, 1e-4) << worst_at;
  // K3 carries nothing while it fills, and at every sample each element's torque is within its
  // capacity and opposes its slip: friction never motors, and the energy account closes.
  for (const SimulationSample& sample : replay.samples) {
    if (sample.t < p.fillTime()) {
      EXPECT_EQ(sample.element_torques[p.elements()[on]], 0.0) << sample.t;
    }
    for (int e : p.elements()) {
      EXPECT_LE(std::abs(sample.element_torques[e]), sample.element_capacities[e] * (1 + 1e-8) + 1e-8 * box.elements[e].capacity)
          << box.elements[e].name << " at " << sample.t;
      EXPECT_GE(sample.element_power[e], -1e-9 * box.elements[e].capacity) << box.elements[e].name << " at " << sample.t;
    }
  }
  EXPECT_LT(replay.energyResidualRelative(), 1e-6);
  for (int e : p.elements()) EXPECT_GE(replay.element_negative_dissipation[e], -1e-9 * replay.element_dissipation.cwiseAbs().maxCoeff());

  // The end holds, as physics (ActuatedEndCheck), each figure on the solution's end state (the
  // NLP's target-gear model) and on the replay (the simulator's friction law), which agree:
  //  (a) B5 is open: its friction torque at t_f at most its released torque, 1e-3 of 12 000 N·m;
  //  (b) K3 holds its reaction: its static capacity C(p, 0) above the holding torque. Min T
  //      leaves that margin active (K3 at the pressure that just holds it, 1.4e-3 of its torque
  //      measured), so the margin stated is the row's own tolerance, 1e-3;
  //  (c) replayed for 5 lags (0.2 s) in the second gear under the settle commands (K3 to line
  //      pressure, B5 vented, the end's fuel): no stick-slip event, K3 locked, B5 dragging at most
  //      its released torque, and K3 at its full capacity (within e^-5) at the window's end.
  // With the release row dropped (mutation act-end-release-unbounded) the 1→2 ended with B5 at
  // 1.22 bar dragging 197 N·m at 39 rad/s (7.7 kW).
  {
    const ActuatedEndCheck& end = solve->solution.replay.end;
    EXPECT_TRUE(end.holds) << end.message;
    EXPECT_TRUE(solve->solution.endHolds());
    EXPECT_DOUBLE_EQ(end.settle_window, 5.0 * 0.04);
    EXPECT_EQ(end.window_events, 0);
    ASSERT_EQ(end.elements.size(), 2u);
    const ActuatedEndCheck::Element& b5 = end.elements[off];
    const ActuatedEndCheck::Element& k3 = end.elements[on];
    EXPECT_EQ(b5.name, "B5");
    EXPECT_FALSE(b5.on_coming);
    const double released = ActuatedShiftProblem::kReleasedTorque * box.elements[p.elements()[off]].capacity;
    EXPECT_DOUBLE_EQ(b5.released_torque, released);
    EXPECT_LE(b5.torque, released * (1 + 1e-3));
    EXPECT_NEAR(b5.replay_torque, b5.torque, 1e-3 * released);
    EXPECT_LE(b5.window_peak_torque, released * (1 + 1e-3));
    EXPECT_LE(b5.window_dissipation, released * b5.window_peak_slip * end.settle_window);
    EXPECT_EQ(k3.name, "K3");
    EXPECT_TRUE(k3.on_coming);
    EXPECT_GE(k3.margin(), -1e-3) << k3.torque << " N·m against " << k3.capacity << " N·m";
    EXPECT_NEAR(k3.replay_torque, k3.torque, 1e-3 * k3.torque);
    EXPECT_NEAR(k3.replay_capacity, k3.capacity, 1e-3 * k3.capacity);
    EXPECT_EQ(k3.window_peak_slip, 0.0);
    EXPECT_EQ(k3.window_dissipation, 0.0);
    EXPECT_GE(k3.window_end_capacity, (1.0 - std::exp(-5.0)) * box.elements[p.elements()[on]].capacity);
    std::printf("end: B5 %.3f bar, %.2f N·m (released %.1f), window peak %.2f N·m, %.2f J; K3 %.1f of %.1f N·m (margin %.2e), "
                "window end capacity %.0f N·m\n",
                b5.pressure, b5.torque, released, b5.window_peak_torque, b5.window_dissipation, k3.torque, k3.capacity, k3.margin(),
                k3.window_end_capacity);

    // A non-holding end is reported as such: the same solution with B5 left at 1.22 bar at t_f (the
    // mutated 1→2's end) fails (a) on the solution's end state, by name and size.
    ActuatedShiftSolution dragging = solve->solution;
    ocp::GridTrajectory& last = dragging.phases[p.inertiaPhase()];
    last.X(p.inertiaModel().layout().pressure(off), last.X.cols() - 1) = 1.22;
    dragging.replay.end = solve->optimizer->endCheck(dragging, replay, 0.05 * dragging.duration);
    EXPECT_FALSE(dragging.endHolds());
    EXPECT_NE(dragging.replay.end.message.find("off-going B5 drags"), std::string::npos) << dragging.replay.end.message;
    EXPECT_GT(dragging.replay.end.elements[off].torque, 10.0 * released);

    // The result (pressureResult) as a reader sees it: the phases one after another on the
    // shift's clock, the breakaway and the lock where the replay's events put them, the energies by
    // element, and the non-holding end as a status of its own.
    const std::shared_ptr<const ActuatedShiftProblem> shared(solve->problem.get(), [](const ActuatedShiftProblem*) {});
    ActuatedShiftSolveOptions options;
    options.grid.substeps = 4;
    const ShiftResult r = pressureResult(shared, solve->solution, options);
    EXPECT_EQ(r.control, ShiftControl::Pressure);
    EXPECT_TRUE(r.optimal());
    EXPECT_EQ(r.statusName(), "optimal");
    ASSERT_EQ(r.timing.phases.size(), 3u);
    double clock = 0.0;
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_EQ(r.timing.phases[k].name, std::vector<std::string>({"fill", "torque", "inertia"})[k]);
      EXPECT_NEAR(r.timing.phases[k].start, clock, 1e-12) << k;
      clock += r.timing.phases[k].duration;
    }
    EXPECT_NEAR(clock, r.timing.duration, 1e-12);
    EXPECT_DOUBLE_EQ(r.timing.fill, p.fillTime());
    EXPECT_NEAR(r.timing.breakaway, replay_breakaway, 1e-4 * r.timing.duration);
    EXPECT_NEAR(r.replay.lock, replay_lock, 1e-4 * r.timing.duration);
    ASSERT_EQ(r.metrics.dissipated_energy.size(), 2u);
    EXPECT_EQ(r.metrics.dissipated_energy[off].name, "B5");
    EXPECT_EQ(r.metrics.dissipated_energy[on].name, "K3");
    for (int c : {off, on})
      EXPECT_NEAR(r.metrics.dissipated_energy[c].value, replay.element_dissipation[p.elements()[c]],
                  1e-2 * replay.element_dissipation[p.elements()[c]]) << "the replay's, over the shift alone";
    EXPECT_LT(r.replay.worst_negative_fraction, 1e-9) << "friction never motors in the replay";
    // The end speed: the replay's wheel at the shift's end.
    ASSERT_TRUE(r.end.speed_kmh.has_value());
    const SimulationSample* at_end = nullptr;
    for (const SimulationSample& sample : replay.samples)
      if (std::abs(sample.t - r.timing.duration) < 1e-9 * r.timing.duration) at_end = &sample;
    ASSERT_NE(at_end, nullptr);
    EXPECT_NEAR(*r.end.speed_kmh, actuatedHauler().vehicle.speedKmhFromWheelSpeed(at_end->wheel_speed), 1e-4 * *r.end.speed_kmh);
    EXPECT_FALSE(r.end.engine_end.has_value()) << "road load: no engine end";
    ASSERT_TRUE(r.replay.end_check.has_value());
    EXPECT_TRUE(r.replay.end_check->holds);
    const ShiftResult not_holding = pressureResult(shared, dragging, options);
    EXPECT_EQ(not_holding.status, ShiftStatus::EndDoesNotHold);
    EXPECT_TRUE(not_holding.converged());
    EXPECT_EQ(not_holding.statusName(), "end does not hold");
  }

  // Halving the smooth positive part's width moves the min T by less than 0.5 %. From the
  // default width's optimum: the same grid, a nearby problem.
  const ActuatedSolve half = solveMinTime(shiftOf(actuatedHauler(), "1", "2", 6.0), 4,
                                          0.5 * ClutchActuatorModel::kDefaultWidthFraction, &solve->result().primal);
  ASSERT_TRUE(ocp::converged(half.result().status)) << ocp::toString(half.result().status);
  std::printf("1-2 min T %.5f s (%d iterations), half width %.5f s (%d iterations from it)\n", solve->duration(),
              solve->result().iterations, half.duration(), half.result().iterations);
  EXPECT_NEAR(half.duration() / solve->duration(), 1.0, 0.005) << half.duration() << " s against " << solve->duration() << " s";
}

TEST(ActuatedShift, MinJerksNlpHasExactDerivativesAcrossItsPhasesAndTheTotalDurationRow) {
  // Min A's NLP on a coarse grid (2 + 3 + 10 intervals) at min T's start for the 4→5: the jerk
  // integrand of every phase, the junctions and the total duration, by central differences.
  const ShiftProblem shift = shiftOf(actuatedHauler(), "4", "5", 15.0);
  const ShiftSolution reference = ShiftOptimizer(shift, ShiftSolveOptions{}).minTime();
  ASSERT_TRUE(reference.converged());
  const ActuatedShiftProblem problem(shift);
  ActuatedShiftProblem::Grid grid;
  grid.fill_intervals = 2;
  grid.torque_intervals = 3;
  grid.inertia_intervals = 10;  // (with 5 the guess's RK4 steps leave the converter's range)
  std::vector<ocp::GridTrajectory> guess = problem.guessFrom(reference.grid, 0.05, grid);
  // Away from zero fuel, where the engine's fuel map has its kink (min T cuts the fuel to 0).
  for (ocp::GridTrajectory& g : guess) g.U.row(ActuatedLayout::fuel()) = g.U.row(ActuatedLayout::fuel()).cwiseMax(10.0);
  double total = 0.0;
  for (const ocp::GridTrajectory& g : guess) total += g.t_final;
  ocp::MultiPhaseShooting nlp(problem.minJerk(total, grid));
  const Eigen::VectorXd w = nlp.pack(guess);
  const Eigen::VectorXd scales = testing::gridScales(nlp, guess);
  testing::DifferenceChecker jacobian("actuated min A: gradient and Jacobian");
  testing::checkGradientAndJacobian(jacobian, nlp, w, scales);
  EXPECT_TRUE(jacobian.notVacuous());
  Eigen::VectorXd lambda(nlp.numConstraints());
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = std::sin(1.7 * i + 0.3);
  testing::DifferenceChecker hessian("actuated min A: Hessian of the Lagrangian");
  testing::checkHessian(hessian, nlp, w, 0.7, lambda, scales);
  EXPECT_TRUE(hessian.notVacuous());
  EXPECT_GT(nlp.objective(w), 0.0);
  EXPECT_THROW(problem.minJerk(problem.fillTime(), grid), std::invalid_argument);
}

TEST(ActuatedShift, TheFrontOfTheFourFiveTradesDurationForJerkAndEachPointReplays) {
  // Min T, the end of the front (the shortest min A found with a jerk integral below 1e-4 of min
  // T's) and min A halfway: the jerk integral falls as the shift lengthens, every point lasts
  // what it was asked to, and each one's commands replay to its own breakaway, lock and node
  // states, friction never motoring. (The end is a zero-jerk shift: the engine and the two
  // elements hold the output torque at road load through the whole shift.)
  const ShiftProblem shift = shiftOf(actuatedHauler(), "4", "5", 15.0);
  const ActuatedShiftProblem problem(shift);
  const ActuatedShiftOptimizer optimizer(problem, ActuatedShiftSolveOptions{});
  const double tolerance = 1e-4;
  const ActuatedTradeOffFront front =
      optimizer.tradeOff(3, tolerance, [](const std::string& line) { std::printf("  %s\n", line.c_str()); });
  std::printf("end: %s\n", front.end_definition.c_str());
  ASSERT_EQ(front.points.size(), 3u);
  ASSERT_TRUE(front.complete);
  const double T0 = front.points[0].duration, T1 = front.points[2].duration;
  EXPECT_LE(front.points[2].jerk_integral, tolerance * front.points[0].jerk_integral);
  EXPECT_GT(T1, T0);
  for (std::size_t i = 0; i < 3; ++i) {
    const ActuatedShiftSolution& s = front.points[i];
    SCOPED_TRACE("point " + std::to_string(i));
    if (i > 0) {
      EXPECT_EQ(s.objective, ShiftObjective::MinJerk);
      EXPECT_NEAR(s.duration, T0 + (T1 - T0) * static_cast<double>(i) / 2.0, 1e-8);
      EXPECT_LT(s.jerk_integral, front.points[i - 1].jerk_integral);
      EXPECT_NEAR(s.solver.objective, s.jerk_integral, 1e-9 * s.jerk_integral);  // min A's objective is its jerk integral
    }
    EXPECT_TRUE(s.replay.message.empty()) << s.replay.message;
    // The off-going B3 holds until the torque phase ends. Min A may keep it at its capacity for
    // a while before (its margin is imposed at the nodes): the replay then lets it go a little
    // earlier, but its slip stays below 1e-3 of its largest until the solution's breakaway.
    const double breakaway = s.phase_start[static_cast<std::size_t>(problem.inertiaPhase())];
    EXPECT_LE(s.replay.breakaway_time, breakaway + 1e-4 * s.duration);
    const SimulationResult replay = optimizer.replaySimulation(s);
    const int off = problem.elements().front();
    double before = 0.0, largest = 0.0;
    for (const SimulationSample& sample : replay.samples) {
      largest = std::max(largest, std::abs(sample.element_slips[off]));
      if (sample.t <= breakaway) before = std::max(before, std::abs(sample.element_slips[off]));
    }
    EXPECT_LT(before, 1e-3 * largest) << "B3 slips " << before << " rad/s before the solution's breakaway";
    EXPECT_NEAR(s.replay.lock_time, s.duration, 1e-3 * s.duration);
    EXPECT_LT(s.replay.node_state_error, 1e-4);
    EXPECT_LT(s.replay.energy_residual, 1e-6);
    for (double negative : s.replay.negative_dissipation) EXPECT_GE(negative, -1e-6);
    // The NLP's jerk integral on its RK4 steps against the replay's trapezoid on its own samples
    // (to 1e-4 of min T's where a point's own is nearly zero).
    EXPECT_NEAR(s.replay.jerk_integral, s.jerk_integral, 0.02 * s.jerk_integral + 1e-4 * front.points[0].jerk_integral);
  }
  // The knee: the middle point, whose jerk is already 1e-3 of min T's for 3 % of its duration more.
  EXPECT_EQ(front.compromise, 1);
}

TEST(ActuatedShift, MinTimeSolvesADownshiftAndRetriesWithTheAdaptiveBarrierWhenTheMonotoneOneFails) {
  // Min T's two attempts (ActuatedShiftOptimizer::minTime): the 2→1 at 6 km/h (a power-on
  // downshift, K3 off-going and B5 on-coming) is solved by the monotone barrier update at once;
  // from the 3→4 at 10 km/h's start that update ends in a numerical failure and the adaptive one
  // solves it. Each optimum's commands replay (the simulator's lags and Coulomb law, nothing of the
  // phases imposed) to its own breakaway, lock and node states, friction never motoring.
  struct Case {
    const char *from, *to;
    double speed_kmh;
    int attempts;
  };
  for (const Case& c : {Case{"2", "1", 6.0, 1}, Case{"3", "4", 10.0, 2}}) {
    const ShiftProblem shift = shiftOf(actuatedHauler(), c.from, c.to, c.speed_kmh);
    const ActuatedShiftProblem problem(shift);
    const ActuatedShiftSolution s = ActuatedShiftOptimizer(problem, ActuatedShiftSolveOptions{}).minTime();
    const std::string label = shift.label();
    std::printf("%s: %.5f s, %d attempt(s), %d iterations in all, breakaway %.6f s (replay %.6f s), lock %.6f s, node error %.1e\n",
                label.c_str(), s.duration, s.attempts, s.total_iterations, s.phase_start[static_cast<std::size_t>(problem.inertiaPhase())],
                s.replay.breakaway_time, s.replay.lock_time, s.replay.node_state_error);
    ASSERT_TRUE(s.converged()) << label << ": " << s.message;
    EXPECT_EQ(s.attempts, c.attempts) << label;
    if (c.attempts == 1) EXPECT_EQ(s.total_iterations, s.solver.iterations) << label;
    else EXPECT_GT(s.total_iterations, s.solver.iterations) << label;
    EXPECT_GE(s.duration, s.torque_controlled_duration + problem.fillTime()) << label;
    EXPECT_NEAR(s.replay.breakaway_time, s.phase_start[static_cast<std::size_t>(problem.inertiaPhase())], 1e-4 * s.duration) << label;
    EXPECT_NEAR(s.replay.lock_time, s.duration, 1e-4 * s.duration) << label;
    EXPECT_LT(s.replay.node_state_error, 1e-4) << label;
    EXPECT_LT(s.replay.energy_residual, 1e-6) << label;
    double dissipated = 0.0;
    for (double e : s.replay.dissipated_energy) dissipated = std::max(dissipated, e);
    EXPECT_GT(dissipated, 0.0) << label;
    for (double negative : s.replay.negative_dissipation) EXPECT_GE(negative, -1e-9 * dissipated) << label;
  }
}

}  // namespace
}  // namespace atshift

