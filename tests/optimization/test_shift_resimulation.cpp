// Honest discretisation of the shift optimum: its piecewise-constant controls, integrated from
// x_0 by an integrator independent of the NLP's RK4 and of the library's simulator (the
// adaptive Dormand–Prince 5(4) of support/dormand_prince.hpp on the shift dynamics' f), landing
// exactly on every node time and never reset to the grid, reproduce the optimal states at
// EVERY node; and the shift's constraints hold along the whole re-simulation.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <optional>
#include <vector>

#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/powertrain/quasi_steady_point.hpp"
#include "atshift/simulation/shift_profile.hpp"
#include "atshift/simulation/simulator.hpp"
#include "support/dormand_prince.hpp"
#include "support/reference_powertrain.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

TEST(DormandPrince, LandsOnTheRequestedTimesAndMatchesADampedOscillator) {
  // x'' + 2·zeta·omega·x' + omega²·x = 0, x(0) = 1, x'(0) = 0: closed form below. omega and
  // the horizon span ~100 steps of the tolerance asked for.
  const double omega = 300.0, zeta = 0.05, wd = omega * std::sqrt(1 - zeta * zeta);
  const auto exact = [&](double t) {
    const double e = std::exp(-zeta * omega * t);
    return Eigen::Vector2d(e * (std::cos(wd * t) + zeta * omega / wd * std::sin(wd * t)),
                           -e * omega * omega / wd * std::sin(wd * t));
  };
  const auto f = [&](const Eigen::VectorXd& x) {
    return Eigen::VectorXd(Eigen::Vector2d(x[1], -2 * zeta * omega * x[1] - omega * omega * x[0]));
  };
  testing::DormandPrinceOptions options;
  options.relative_tolerance = 1e-10;
  options.absolute_tolerance = Eigen::Vector2d(1e-10, 1e-10 * omega);
  testing::DormandPrinceStats stats;
  Eigen::VectorXd x = Eigen::Vector2d(1.0, 0.0);
  double worst = 0.0;
  const int nodes = 37;
  for (int k = 0; k < nodes; ++k) {
    const double t0 = 0.1 * k / nodes, t1 = 0.1 * (k + 1) / nodes;
    double last_t = t0;
    x = testing::integrateDormandPrince(f, x, t0, t1, options, [&](double t, const Eigen::VectorXd&) { last_t = t; }, &stats);
    EXPECT_EQ(last_t, t1);
    const Eigen::Vector2d e = exact(t1);
    worst = std::max(worst, std::max(std::abs(x[0] - e[0]), std::abs(x[1] - e[1]) / omega));
  }
  EXPECT_LT(worst, 1e-8);
  EXPECT_GT(stats.accepted, 3 * nodes);  // the step control works, it does not take one step per node
}

using ShiftResimulationTest = testing::ReferencePowertrainTest;

// Tolerance of the node comparison, relative to each state's largest |value| over the grid.
// The grid's states carry the NLP's discretisation error (RK4, 4 steps per interval of
// 2.2–4.9 ms), which accumulates along the shift; the re-simulation's own error is checked to
// be below 1e-8 (rtol 1e-10 against 1e-12). Measured worst nodes: 9.7e-8 (1-2 min T),
// 2.3e-7 (1-2 min A), 2.0e-9 (4-5 min T). For scale (measured by perturbing this test): a time
// grid 1e-4 too long moves the worst node to 3–5e-5, one interval given its neighbour's
// controls to 5e-4–9e-3.
constexpr double kNodeTolerance = 1e-6;

// The states at the N + 1 nodes integrated from x0 under the grid's piecewise-constant
// controls, landing on every node time t_f·k/N; observe(t, x, k) after every accepted step of
// interval k (and once at t_k before it).
template <class Observer>
Eigen::MatrixXd resimulate(const PowertrainDynamics& m, const Eigen::VectorXd& x0, const ocp::GridTrajectory& g,
                           double rtol, const Observer& observe, testing::DormandPrinceStats* stats) {
  const int N = static_cast<int>(g.U.cols()), nx = m.nx();
  PowertrainDynamicsData data = m.createData();
  testing::DormandPrinceOptions options;
  options.relative_tolerance = rtol;
  options.absolute_tolerance = rtol * g.X.cwiseAbs().rowwise().maxCoeff();
  Eigen::MatrixXd nodes(nx, N + 1);
  nodes.col(0) = x0;
  for (int k = 0; k < N; ++k) {
    const Eigen::VectorXd u = g.U.col(k);
    const double t0 = g.t_final * k / N, t1 = g.t_final * (k + 1) / N;
    const auto f = [&](const Eigen::VectorXd& at) {
      m.calc(data, at, u, TableBounds::Check);  // leaving a table is an error, as in simulation
      return Eigen::VectorXd(data.values.head(nx));
    };
    observe(t0, nodes.col(k), k);
    double landed = t0;
    nodes.col(k + 1) = testing::integrateDormandPrince(
        f, nodes.col(k), t0, t1, options,
        [&](double t, const Eigen::VectorXd& at) {
          landed = t;
          observe(t, at, k);
        },
        stats);
    EXPECT_EQ(landed, t1) << "interval " << k;
  }
  return nodes;
}

void expectHonestDiscretisation(const Powertrain& pt, const ShiftProblem& problem, const ShiftSolution& s,
                                const std::string& label) {
  SCOPED_TRACE(label);
  const ocp::GridTrajectory& g = s.grid;
  const PowertrainDynamics& m = problem.model();
  const int N = static_cast<int>(g.U.cols());
  ASSERT_EQ(g.X.cols(), N + 1);
  const Eigen::VectorXd scale = g.X.cwiseAbs().rowwise().maxCoeff();
  const Gearbox& box = pt.gearbox();
  const OutputLayout& y = m.outputs();
  PowertrainDynamicsData data = m.createData();
  // The slip directions hold at every RK4 step point; between those points a slip can cross
  // zero by a little: allowed 1e-4 of the largest body speed (measured: 1.6e-5 in 1-2 min T;
  // with the directions at the nodes only it was 0.137 rad/s, 9e-4).
  const double slip_tolerance = 1e-4 * (m.speedMap() * g.X.col(0).segment(1, m.state().d)).cwiseAbs().maxCoeff();
  double worst_slip = 0.0;
  int samples = 0;
  // Every constraint of the shift at a re-simulated point of interval k, from the dynamics'
  // outputs and the component models.
  const auto checkConstraints = [&](double t, const Eigen::VectorXd& x, int k) {
    const Eigen::VectorXd u = g.U.col(k);
    m.calc(data, x, u, TableBounds::Check);
    const Eigen::VectorXd out = data.values.tail(y.size());
    ++samples;
    EXPECT_GE(x[0], pt.engine.speedMin() * (1 - 1e-6)) << "t = " << t;
    EXPECT_LE(x[0], pt.engine.speedMax() * (1 + 1e-6)) << "t = " << t;
    EXPECT_GE(out[y.speedRatio()], pt.torque_converter.phiMin() - 1e-6) << "t = " << t;
    EXPECT_LE(out[y.speedRatio()], pt.torque_converter.phiMax() + 1e-6) << "t = " << t;
    for (int l = 0; l < y.L; ++l) {
      const ShiftElement& e = box.elements[m.locked()[l]];
      EXPECT_LE(std::abs(out[y.reactionTorque(l)]), e.capacity * (1 + 1e-3)) << e.name << " at " << t;
    }
    for (int j = 0; j < m.state().s; ++j) {
      const ShiftElement& e = box.elements[m.slipping()[j]];
      // Simple bounds, which Ipopt relaxes by 1e-8 (bound_relax_factor).
      EXPECT_LE(std::abs(u[m.state().elementTorque(j)]), e.capacity * (1 + 1e-6)) << e.name;
      const double directed = problem.slipSigns()[j] * out[y.slip(j)];
      worst_slip = std::min(worst_slip, directed);
      EXPECT_GE(directed, -slip_tolerance) << e.name << " at " << t;
    }
    // The full-load limit depends on the fuel, so it holds at both ends of every interval; in
    // between, the engine speed moves under a constant fuel and the margin may dip: allowed 1e-4
    // of the curve (measured: 4e-5 where a downshift flares the engine at full load).
    const double curve = pt.engine.maxNetTorque(x[0], TableBounds::Extend).value;
    EXPECT_GE(pt.engine.fullLoadMargin(x[0], u[0], TableBounds::Extend).value, -std::max(1e-3, 1e-4 * curve)) << "t = " << t;
  };

  // From x_0 (which the grid's first node must be), never reset to the grid.
  EXPECT_LE(((g.X.col(0) - problem.initialState()).cwiseAbs().cwiseQuotient(scale)).maxCoeff(), 1e-9);
  testing::DormandPrinceStats stats;
  const Eigen::MatrixXd nodes = resimulate(m, problem.initialState(), g, 1e-10, checkConstraints, &stats);
  // The re-simulation's own error: against one with a hundredfold tighter tolerance.
  const Eigen::MatrixXd tight = resimulate(m, problem.initialState(), g, 1e-12, [](double, const Eigen::VectorXd&, int) {}, nullptr);
  double worst = 0.0, own = 0.0;
  int worst_node = 0, compared = 0;
  for (int k = 1; k <= N; ++k) {
    const double error = ((nodes.col(k) - g.X.col(k)).cwiseAbs().cwiseQuotient(scale)).maxCoeff();
    EXPECT_LE(error, kNodeTolerance) << "node " << k << " of " << N;
    if (error > worst) {
      worst = error;
      worst_node = k;
    }
    own = std::max(own, ((nodes.col(k) - tight.col(k)).cwiseAbs().cwiseQuotient(scale)).maxCoeff());
    ++compared;
  }
  EXPECT_EQ(compared, N);  // every node after x_0, which is compared above
  EXPECT_LE(own, 1e-8) << "the re-simulation's own error";
  std::printf("re-simulation of %s: %d of %d nodes compared, worst relative state error %.2e at node %d (own error "
              "%.1e); %ld steps, %d constraint samples, worst wrong-direction slip %.3g rad/s\n",
              label.c_str(), compared + 1, N + 1, worst, worst_node, own, stats.accepted, samples, -worst_slip);
}

TEST_F(ShiftResimulationTest, ReSimulationReproducesTheOptimalStatesAtEveryNode) {
  const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0);
  ShiftOptimizer optimizer(problem, {});
  const ShiftSolution min_time = optimizer.minTime();
  ASSERT_TRUE(min_time.converged());
  expectHonestDiscretisation(*powertrain, problem, min_time, "1-2 min T");
  const ShiftSolution smooth = optimizer.minJerk(0.243, &min_time);
  ASSERT_TRUE(smooth.converged());
  expectHonestDiscretisation(*powertrain, problem, smooth, "1-2 min A at 0.243 s");
  const ShiftProblem p45(*powertrain, shift("4", "5"), 15.0);
  const ShiftSolution s45 = ShiftOptimizer(p45, {}).minTime();
  ASSERT_TRUE(s45.converged());
  expectHonestDiscretisation(*powertrain, p45, s45, "4-5 min T");
}

// The four classic types (docs/model.md §6 of the spec, §12, §14–§15 here) on the reference
// powertrain, each min T: optimal; honest under re-simulation (above); its replay through the
// library's simulator (prescribed torques, adaptive Dormand–Prince) never lets friction motor
// and closes the energy account; a pedal shift ends at the target gear's quasi-steady point at
// its own end speed (found by the independent bisection of quasi_steady_point.cpp); and the
// physics of each type holds: a power-on downshift raises the engine speed and uses the full-load
// torque, a power-off upshift lowers the engine speed and a power-off downshift raises it, at the
// demanded fuel.
struct TypeCase {
  std::string from, to;
  double speed_kmh;
  std::optional<double> pedal;
  std::string type;
  bool car = false;  ///< the passenger car (gearboxes/passenger-car-8hp70.yaml) instead of the reference hauler
};

const Powertrain& passengerCar() {
  static const Powertrain car = loadPowertrain(testing::gearboxPath("passenger-car-8hp70.yaml"));
  return car;
}

// A power-off shift ends with the engine free (quasi_steady_end.hpp): after an upshift above its
// quasi-steady speed, after a (single-swap) downshift below it, from where, in the target gear at
// the demanded fuel, it settles on its own. Integrated on
// from x(t_f) by the independent Dormand–Prince: the engine's excess over the quasi-steady speed
// of the vehicle's speed dies out within 2 s; and the driveline leaves the shift moving
// rigidly: the twist rate and the twist's acceleration are zero at t_f (the final conditions'
// f_flex and turbine rows), so the twist moves as h³, its change over h eight times that over
// h/2. The same end with the twist off by 2 % moves as h² (four times), so the check can see it.
// (The engine's settling then changes the converter torque, which swings the drive shaft at its
// own period: the physics of an open converter, docs/model.md §15.)
struct Continuation {
  double excess_start = 0.0, excess_end = 0.0;
  double twist_order_ratio = 0.0;  ///< |x_flex(h) − x_flex(0)| / |x_flex(h/2) − x_flex(0)|
};

Continuation continueInTargetGear(const Powertrain& pt, const ShiftProblem& problem, const Eigen::VectorXd& x0) {
  const PowertrainDynamics& gear = problem.targetModel();
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, problem.demandedFuel());
  PowertrainDynamicsData data = gear.createData();
  const int e = StateLayout::engineSpeed(), w = gear.state().wheelSpeed(), z = gear.state().torsion(), nx = gear.nx();
  const auto excess = [&](const Eigen::VectorXd& x) {
    const double v = pt.vehicle.speedKmhFromWheelSpeed(x[w]);
    return x[e] - quasiSteadyOperatingPoint(pt, problem.shift().to, v, problem.demandedFuel(), problem.gradePercent()).engine_speed;
  };
  const auto f = [&](const Eigen::VectorXd& x) {
    gear.calc(data, x, u, TableBounds::Extend);
    return Eigen::VectorXd(data.values.head(nx));
  };
  gear.calcDiff(data, x0, u, TableBounds::Extend);
  const Eigen::VectorXcd modes = Eigen::EigenSolver<Eigen::MatrixXd>(data.jacobian.topLeftCorner(nx, nx)).eigenvalues();
  double fastest = 0.0;
  for (Eigen::Index i = 0; i < modes.size(); ++i) fastest = std::max(fastest, std::abs(modes[i]));
  testing::DormandPrinceOptions options;
  options.relative_tolerance = 1e-13;
  options.absolute_tolerance = 1e-15 * x0.cwiseAbs().cwiseMax(1e-3);
  Continuation c;
  c.excess_start = excess(x0);
  const double h = 0.02 / fastest;  // a fiftieth of the fastest mode's time constant
  const auto none = [](double, const Eigen::VectorXd&) {};
  const double d1 = testing::integrateDormandPrince(f, x0, 0.0, h, options, none)[z] - x0[z];
  const double d2 = testing::integrateDormandPrince(f, x0, 0.0, h / 2, options, none)[z] - x0[z];
  c.twist_order_ratio = std::abs(d1) / std::abs(d2);
  options.relative_tolerance = 1e-9;
  options.absolute_tolerance = 1e-9 * x0.cwiseAbs().cwiseMax(1e-3);
  c.excess_end = excess(testing::integrateDormandPrince(f, x0, 0.0, 2.0, options, none));
  return c;
}

Continuation expectEngineSettlesAndTheDrivelineMovesRigidly(const Powertrain& pt, const ShiftProblem& problem,
                                                            const Eigen::VectorXd& x_end) {
  const Eigen::VectorXd x0 = problem.targetState(x_end);
  const Continuation c = continueInTargetGear(pt, problem, x0);
  if (problem.shift().upshift()) {
    EXPECT_GT(c.excess_start, 0.0) << "the engine ends above its quasi-steady speed (fuel cut, the turbine came down from above)";
  } else {
    EXPECT_LT(c.excess_start, 0.0) << "the engine ends below its quasi-steady speed (unfuelled, the turbine was pulled up ahead of it)";
  }
  EXPECT_LT(std::abs(c.excess_end), 0.05 * std::abs(c.excess_start)) << "and settles to it within 2 s";
  EXPECT_GT(c.twist_order_ratio, 7.0) << "the twist moves as h^3 after the shift";
  EXPECT_LT(c.twist_order_ratio, 9.0) << "the twist moves as h^3 after the shift";
  Eigen::VectorXd twisted = x0;
  twisted[problem.targetModel().state().torsion()] *= 1.02;
  const double off = continueInTargetGear(pt, problem, twisted).twist_order_ratio;
  EXPECT_LT(off, 4.5) << "a twist 2 % off moves as h^2 (the check can see it)";
  std::printf("%s: the engine ends %.3g rad/s off (above: +) its quasi-steady speed, %.3g off it 2 s later; twist order ratio "
              "%.3f (2 %% off: %.3f)\n",
              problem.label().c_str(), c.excess_start, c.excess_end, c.twist_order_ratio, off);
  return c;
}

class EveryShiftType : public ShiftResimulationTest, public ::testing::WithParamInterface<TypeCase> {};

TEST_P(EveryShiftType, MinTimeIsOptimalHonestFrictionTrueAndPhysical) {
  const TypeCase& c = GetParam();
  const Powertrain& pt = c.car ? passengerCar() : *powertrain;
  const Shift* direct = pt.gearTable().findShift(pt.gearbox(), c.from, c.to);
  ASSERT_NE(direct, nullptr);
  const ShiftProblem problem(pt, *direct, c.speed_kmh, 0.0, c.pedal);
  EXPECT_EQ(std::string(toString(problem.type())), c.type);
  ShiftSolveOptions options;
  options.time_budget = 120.0;  // a failing case fails, rather than running the whole ladder for minutes
  ShiftOptimizer optimizer(problem, options);
  const ShiftSolution s = optimizer.minTime();
  // Optimal, or Ipopt's acceptable level where the attempt that converged factored its KKT
  // systems without pivoting (ShiftOptimizer::minTime).
  ASSERT_TRUE(s.converged()) << ocp::toString(s.solver.status) << ": " << s.message;
  if (s.attempts == 1) {
    EXPECT_EQ(s.solver.status, ocp::SolveStatus::Optimal);
  }
  const std::string label = c.from + "-" + c.to + " " + c.type;
  expectHonestDiscretisation(pt, problem, s, label);

  // The replay: friction never produces energy, and the energy account closes.
  EXPECT_TRUE(s.replay_message.empty()) << s.replay_message;
  double dissipated = 0.0;
  for (double e : s.dissipated_energy) dissipated += e;
  EXPECT_GT(dissipated, 0.0);
  // At most 1e-9 of the dissipation, or what the replay resolves: its energy quadratures are
  // controlled to 1e-7 J absolute per step (SimulationOptions::quadrature_absolute_tolerance), so
  // a few 1e-7 J is its noise (the car's 3-4 at 40 km/h, pedal 0, under its tooth-force limits:
  // 5.0e-7 J against 496 J dissipated).
  const double resolved = 10.0 * SimulationOptions{}.quadrature_absolute_tolerance;
  for (std::size_t k = 0; k < s.dissipated_energy.size(); ++k) {
    EXPECT_GE(s.dissipated_energy[k], 0.0) << "element " << k;
    EXPECT_LE(-s.replay_negative_dissipation[k], std::max(1e-9 * dissipated, resolved)) << "element " << k;
  }
  const PowertrainDynamics& m = problem.model();
  const ocp::GridTrajectory& g = s.grid;
  const int N = static_cast<int>(g.U.cols());
  const SimulationResult replay = optimizer.replaySimulation(s);
  EXPECT_LE(replay.energyResidualRelative(), 1e-6);
  EXPECT_GT(replay.samples.back().energy.elements, 0.0);

  // The end: the target gear's kinematics, and with a pedal its quasi-steady point at the end speed.
  const Eigen::VectorXd x_end = g.X.col(N);
  const double w_e0 = problem.initialState()[StateLayout::engineSpeed()], w_e1 = x_end[StateLayout::engineSpeed()];
  if (c.pedal && problem.engineEnd() == EngineEnd::AtPoint) {
    const double v_end = pt.vehicle.speedKmhFromWheelSpeed(x_end[m.state().wheelSpeed()]);
    const OperatingPoint op = quasiSteadyOperatingPoint(pt, problem.shift().to, v_end, problem.demandedFuel());
    const Eigen::VectorXd expected = m.stateFromBodySpeeds(op.engine_speed, op.body_speeds, op.torsion, op.wheel_speed);
    const Eigen::VectorXd scale = problem.stateScale();
    EXPECT_LT((x_end - expected).cwiseQuotient(scale).cwiseAbs().maxCoeff(), 1e-6)
        << "end " << x_end.transpose() << ", quasi-steady point at " << v_end << " km/h " << expected.transpose();
    EXPECT_TRUE(problem.endFuelProblem(x_end).empty()) << problem.endFuelProblem(x_end);
  }
  // The engine speed the end settles to: its own, or with a free engine its quasi-steady speed.
  double w_e_settled = x_end[StateLayout::engineSpeed()];
  if (c.pedal && problem.engineEnd() == EngineEnd::Free) {
    w_e_settled -= expectEngineSettlesAndTheDrivelineMovesRigidly(pt, problem, x_end).excess_start;
    EXPECT_EQ(g.U.row(0).minCoeff(), problem.demandedFuel()) << "a power-off shift is made at the demanded fuel";
    EXPECT_EQ(g.U.row(0).maxCoeff(), problem.demandedFuel()) << "a power-off shift is made at the demanded fuel";
  }
  const OutputLayout& y = m.outputs();
  if (!problem.shift().upshift() && c.type.rfind("power-on", 0) == 0) {
    EXPECT_GT(w_e1, w_e0 * 1.05) << "a power-on downshift raises the engine speed";
    double margin = -1e300;  // T_i − T_fr − T_e,max(w_e): the full-load curve active somewhere
    for (Eigen::Index i = 0; i < s.trajectory.y.cols(); ++i) margin = std::max(margin, s.trajectory.y(y.fullLoadMargin(), i));
    EXPECT_GT(margin, -1e-3 * pt.engine.maxNetTorque(w_e1, TableBounds::Extend).value)
        << "the engine's full-load torque limits how fast";
  }
  // Every upshift lowers the engine speed (a power-off one with the engine dragged down, and
  // with a free engine on down to where it settles), every downshift raises it (a power-off one
  // with the engine drawn up through the converter, and on up to where it settles).
  if (problem.shift().upshift()) {
    EXPECT_LT(w_e1, w_e0) << "an upshift lowers the engine speed";
    EXPECT_LT(w_e_settled, w_e0 * 0.95) << "an upshift lowers the engine speed";
  } else {
    EXPECT_GT(w_e1, w_e0) << "a downshift raises the engine speed";
    EXPECT_GT(w_e_settled, w_e0 * 1.05) << "a downshift raises the engine speed";
  }
}

TEST_F(ShiftResimulationTest, ADoubleSwapDownshiftWhoseFirstAttemptDivergesSolvesAtTheSecondWithoutPivoting) {
  // The hauler's 3-2 at 7.375 km/h, road load: with MUMPS's threshold pivoting its first attempt's
  // multipliers diverge (it is abandoned); the second, from the same start without pivoting,
  // converges. (Before, the first attempt ran its 400 iterations at up to a minute each, and the
  // shift failed on every budget tried.) Its physics are checked in EveryShiftType.
  const ShiftProblem problem(*powertrain, shift("3", "2"), 7.375);
  ShiftSolveOptions options;
  options.time_budget = 120.0;
  const ShiftSolution s = ShiftOptimizer(problem, options).minTime();
  ASSERT_TRUE(s.converged()) << ocp::toString(s.solver.status) << ": " << s.message;
  EXPECT_EQ(s.attempts, 2);
  EXPECT_GT(s.duration, 0.1);
  EXPECT_LT(s.duration, 0.3);
}

TEST_F(ShiftResimulationTest, APowerOffDoubleSwapDownshiftSolvesAtItsFirstAttemptWithTheRegularisationCapped) {
  // The hauler's 3-2 at 12.0875 km/h, pedal 0 (B3 B5 -> K3 B4, the engine free): with Ipopt's
  // Hessian regularisation uncapped, its first attempt ran 104 iterations in 1.7 s and then one
  // of 166 s at a regularisation of 1e11, MUMPS's workspace reallocated four times, and the
  // shift failed on its budget. Capped at 1e10 (ShiftSolveOptions), the attempt goes through
  // Ipopt's restoration phase instead and converges.
  const ShiftProblem problem(*powertrain, shift("3", "2"), 12.0875, 0.0, 0.0);
  ASSERT_EQ(problem.type(), ShiftType::PowerOffDownshift);
  ShiftSolveOptions options;
  options.time_budget = 120.0;
  const ShiftSolution s = ShiftOptimizer(problem, options).minTime();
  ASSERT_EQ(s.solver.status, ocp::SolveStatus::Optimal) << s.message;
  EXPECT_EQ(s.attempts, 1);
  EXPECT_GT(s.duration, 0.1);
  EXPECT_LT(s.duration, 0.5);
  EXPECT_TRUE(s.replay_message.empty()) << s.replay_message;
  // A double swap: the excess may end of either sign (docs/model.md §15); it settles either way.
  const Continuation c = continueInTargetGear(*powertrain, problem, problem.targetState(s.grid.X.col(s.grid.X.cols() - 1)));
  EXPECT_GT(std::abs(c.excess_start), 1.0);
  EXPECT_LT(std::abs(c.excess_end), 0.05 * std::abs(c.excess_start)) << "the engine settles within 2 s";
  std::printf("3-2 at 12.0875 km/h, pedal 0: the engine ends %.3g rad/s off its quasi-steady speed, %.3g 2 s later\n",
              c.excess_start, c.excess_end);
}

TEST_F(ShiftResimulationTest, AFullLoadDownshiftsTimeScaleSeesTheConverterUnloadedAndItsFirstAttemptSolves) {
  // The car's 3-2 at 85.775 km/h, pedal 1: at the start the engine is at full load and has no
  // torque to spare, so its rate there alone gave a time scale of 2.4 s, 20 times the shift; the
  // first attempt then ran at 32 RK4 steps per interval and failed, and so did the budget. With
  // the turbine at its target the converter takes less: the mean rate gives a scale of the
  // shift's own order, and min T converges at the first attempt.
  const Powertrain& pt = passengerCar();
  const ShiftProblem problem(pt, *pt.gearTable().findShift(pt.gearbox(), "3", "2"), 85.775, 0.0, 1.0);
  ShiftSolveOptions options;
  options.time_budget = 120.0;
  const ShiftSolution s = ShiftOptimizer(problem, options).minTime();
  ASSERT_EQ(s.solver.status, ocp::SolveStatus::Optimal) << s.message;
  EXPECT_EQ(s.attempts, 1);
  EXPECT_LT(problem.timeScale(), 3.0 * s.duration);
  EXPECT_GT(problem.timeScale(), s.duration / ShiftProblem::kDurationRange);
}

TEST_F(ShiftResimulationTest, APedalShiftEndingAtSyncSettlesToTheQuasiSteadyPointOfItsEndSpeed) {
  // --end sync with a pedal: the settle phase (gear h locked) ends at a quasi-steady point at a
  // free speed, the conditions of quasi_steady_end.hpp on the gear's own state.
  const ShiftProblem problem(*powertrain, shift("5", "4"), 15.0, 0.0, 1.0);
  ShiftSolveOptions options;
  options.end = ShiftEnd::Sync;
  const ShiftSolution s = ShiftOptimizer(problem, options).minTime();
  ASSERT_EQ(s.solver.status, ocp::SolveStatus::Optimal) << s.message;
  const ocp::GridTrajectory& settle = s.settle_grid;
  ASSERT_GT(settle.U.cols(), 0);
  const PowertrainDynamics& gear = problem.targetModel();
  const Eigen::VectorXd x_end = settle.X.col(settle.X.cols() - 1);
  const double v_end = powertrain->vehicle.speedKmhFromWheelSpeed(x_end[gear.state().wheelSpeed()]);
  const OperatingPoint op = quasiSteadyOperatingPoint(*powertrain, problem.shift().to, v_end, problem.demandedFuel());
  const Eigen::VectorXd expected = gear.stateFromBodySpeeds(op.engine_speed, op.body_speeds, op.torsion, op.wheel_speed);
  const Eigen::VectorXd scale = expected.cwiseAbs().cwiseMax(1e-3);
  EXPECT_LT((x_end - expected).cwiseQuotient(scale).cwiseAbs().maxCoeff(), 1e-6)
      << "settle end " << x_end.transpose() << ", quasi-steady point at " << v_end << " km/h " << expected.transpose();
  EXPECT_GT(std::abs(v_end - 15.0), 1e-3) << "the end speed is free";
}

TEST_F(ShiftResimulationTest, APowerOffUpshiftEndingAtSyncSynchronisesAsTheSteadyEndDoesAndThenRunsOnUnfuelled) {
  // --end sync, pedal 0: the settle phase has no end condition (the engine settles only as
  // t → ∞) and a fixed horizon; the fuel stays at the demand, 0, in both phases. The shift is the
  // same as with the steady end: its synchronisation time equals that end's duration.
  const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0, 0.0, 0.0);
  ASSERT_EQ(problem.engineEnd(), EngineEnd::Free);
  const ShiftSolution steady = ShiftOptimizer(problem, {}).minTime();
  ASSERT_EQ(steady.solver.status, ocp::SolveStatus::Optimal) << steady.message;
  ShiftSolveOptions options;
  options.end = ShiftEnd::Sync;
  const ShiftSolution s = ShiftOptimizer(problem, options).minTime();
  ASSERT_EQ(s.solver.status, ocp::SolveStatus::Optimal) << s.message;
  ASSERT_GT(s.settle_grid.U.cols(), 0);
  EXPECT_NEAR(s.grid.t_final, steady.duration, 1e-3 * steady.duration);
  EXPECT_NEAR(s.settle_grid.t_final, problem.settleHorizon(), 1e-12) << "a fixed horizon";
  EXPECT_EQ(s.grid.U.row(0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(s.settle_grid.U.row(0).cwiseAbs().maxCoeff(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(
    Reference, EveryShiftType,
    ::testing::Values(TypeCase{"1", "2", 6.0, 1.0, "power-on upshift"}, TypeCase{"2", "1", 6.0, 1.0, "power-on downshift"},
                      TypeCase{"4", "5", 15.0, 0.0, "power-off upshift"}, TypeCase{"2", "1", 6.0, 0.0, "power-off downshift"},
                      TypeCase{"2", "3", 8.0, 0.0, "power-off upshift"},
                      TypeCase{"1", "2", 6.0, 0.0, "power-off upshift"}, TypeCase{"3", "4", 40.0, 0.0, "power-off upshift", true},
                      TypeCase{"5", "4", 15.0, 1.0, "power-on downshift"}, TypeCase{"5", "4", 15.0, 0.0, "power-off downshift"},
                      TypeCase{"2", "1", 6.0, std::nullopt, "power-on downshift"},
                      TypeCase{"1", "2", 20.0, 1.0, "power-on upshift", true},
                      TypeCase{"2", "1", 20.0, 1.0, "power-on downshift", true},
                      TypeCase{"5", "4", 60.0, 0.0, "power-off downshift", true},
                      TypeCase{"4", "3", 40.0, 0.5, "power-on downshift", true},
                      // The double swap B3 B5 -> K3 B4, whose first attempt diverges (see below).
                      TypeCase{"3", "2", 7.375, std::nullopt, "power-on downshift"}),
    [](const ::testing::TestParamInfo<TypeCase>& info) {
      std::string name = std::string(info.param.car ? "car" : "hauler") + info.param.from + "to" + info.param.to + "at" + std::to_string(static_cast<int>(info.param.speed_kmh)) +
                         (info.param.pedal ? "pedal" + std::to_string(static_cast<int>(10 * *info.param.pedal)) : "roadload");
      return name;
    });

}  // namespace
}  // namespace atshift
