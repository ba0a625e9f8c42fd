// The shift problems on the reference powertrain: min T against MODEL.md's reference points,
// every upshift, the trade-off front's shape, honest discretisation (re-simulation with the
// adaptive integrator), and an infeasible scenario.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "atshift/powertrain/powertrain_loader.hpp"
#include "atshift/powertrain/shift_simulator.hpp"
#include "atshift/shift/shift_optimizer.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

class ShiftOptimizationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    powertrain = new Powertrain(loadPowertrain(testing::referencePowertrain()));
    table = new GearTable(buildGearTable(powertrain->gearbox, assembleGearbox(powertrain->gearbox)));
  }
  static void TearDownTestSuite() {
    delete table;
    delete powertrain;
  }
  static const Upshift& shift(const std::string& from, const std::string& to) {
    return *table->findUpshift(powertrain->gearbox, from, to);
  }
  static Powertrain* powertrain;
  static GearTable* table;
};
Powertrain* ShiftOptimizationTest::powertrain = nullptr;
GearTable* ShiftOptimizationTest::table = nullptr;

TEST_F(ShiftOptimizationTest, MinTimeMatchesTheReferencePoints) {
  // MODEL.md §3, an independent implementation of the same problem (N = 50, 4 RK4 substeps,
  // no stationarity rows on the end intervals): 1-2 at 6 km/h 0.2310 s, 4-5 at 15 km/h 0.1101 s.
  const ShiftProblem p12(*powertrain, shift("1", "2"), 6.0);
  const ShiftSolution s12 = ShiftOptimizer(p12, {}).minTime();
  ASSERT_EQ(s12.solver.status, ocp::SolveStatus::Optimal);
  EXPECT_NEAR(s12.duration, 0.2310, 0.01 * 0.2310);
  const ShiftProblem p45(*powertrain, shift("4", "5"), 15.0);
  const ShiftSolution s45 = ShiftOptimizer(p45, {}).minTime();
  ASSERT_EQ(s45.solver.status, ocp::SolveStatus::Optimal);
  EXPECT_NEAR(s45.duration, 0.1101, 0.01 * 0.1101);
}

TEST_F(ShiftOptimizationTest, MinJerkMatchesTheReferenceFront) {
  // MODEL.md §3: 1-2 at 6 km/h, min A at 0.2315 / 0.232 / 0.233 / 0.234 / 0.236 s =
  // 2.38 / 1.27 / 0.35 / 0.026 / 5e-5. The front falls by five decades over 2 % of duration, so
  // the check is on the logarithm: within 10 % (0.04 decades) at each point.
  const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0);
  ShiftOptimizer optimizer(problem, {});
  const std::vector<std::pair<double, double>> reference{
      {0.2315, 2.38}, {0.232, 1.27}, {0.233, 0.35}, {0.234, 0.026}, {0.236, 5e-5}};
  const ShiftSolution* previous = nullptr;
  ShiftSolution last;
  for (const auto& [duration, jerk] : reference) {
    SCOPED_TRACE("T = " + std::to_string(duration));
    ShiftSolution s = optimizer.minJerk(duration, previous);
    ASSERT_TRUE(s.converged()) << ocp::toString(s.solver.status);
    EXPECT_NEAR(std::log10(s.jerk_integral), std::log10(jerk), 0.04) << "jerk integral " << s.jerk_integral;
    last = std::move(s);
    previous = &last;
  }
}

TEST_F(ShiftOptimizationTest, EveryUpshiftOfTheReferenceBoxSolvesMinTime) {
  // Including 2-3 and 7-8, which swap two elements each.
  const std::vector<std::pair<std::string, double>> speeds{{"1", 6}, {"2", 6}, {"3", 8}, {"4", 15},
                                                           {"5", 15}, {"6", 20}, {"7", 25}, {"8", 30}};
  for (const Upshift& up : table->upshifts) {
    const std::string from = powertrain->gearbox.gears[up.from].name;
    double speed = 0.0;
    for (const auto& [gear, v] : speeds)
      if (gear == from) speed = v;
    SCOPED_TRACE(from + " at " + std::to_string(speed) + " km/h");
    const ShiftProblem problem(*powertrain, up, speed);
    const ShiftSolution s = ShiftOptimizer(problem, {}).minTime();
    EXPECT_EQ(s.solver.status, ocp::SolveStatus::Optimal) << ocp::toString(s.solver.status);
    EXPECT_GT(s.duration, 0.01);
    EXPECT_LE(s.solver.constraint_violation, 1e-6);
  }
}

TEST_F(ShiftOptimizationTest, TradeOffFrontHasThePapersShape) {
  for (const auto& [from, to, speed] :
       std::vector<std::tuple<std::string, std::string, double>>{{"1", "2", 6.0}, {"4", "5", 15.0}}) {
    SCOPED_TRACE(from + "-" + to);
    const ShiftProblem problem(*powertrain, shift(from, to), speed);
    ShiftOptimizer optimizer(problem, {});
    const TradeOffFront front = optimizer.tradeOff(8);
    ASSERT_TRUE(front.complete);
    ASSERT_EQ(front.points.size(), 8u);
    for (std::size_t i = 1; i < front.points.size(); ++i) {
      EXPECT_GT(front.points[i].duration, front.points[i - 1].duration);
      EXPECT_LT(front.points[i].jerk_integral, front.points[i - 1].jerk_integral) << "point " << i;
    }
    const double t_min = front.points.front().duration, t_compromise = front.points[front.compromise].duration,
                 t_end = front.points.back().duration;
    EXPECT_LT(t_min, t_compromise);
    EXPECT_LT(t_compromise, t_end);
    // Small increases of duration cut the jerk a lot (paper §4.1).
    EXPECT_LT(t_compromise / t_min - 1.0, 0.05);
    EXPECT_LT(front.points[front.compromise].jerk_integral, 0.5 * front.points.front().jerk_integral);
    EXPECT_FALSE(front.end_definition.empty());
  }
}

// Re-simulates the optimal controls (held constant on each interval) with the adaptive
// integrator and compares the states at the nodes, and checks every constraint on the way.
void expectHonestDiscretisation(const Powertrain& pt, const ShiftProblem& problem, const ShiftSolution& s) {
  const ocp::GridTrajectory& g = s.grid;
  const PowertrainPhaseModel& m = problem.model();
  const int N = static_cast<int>(g.U.cols());
  ControlHistory history;
  history.elements = m.slipping();
  history.zero_order_hold = true;
  history.values = g.U.transpose();
  for (int k = 0; k < N; ++k) history.times.push_back(g.t_final * k / N);
  SimulationSetup setup;
  setup.locked = m.locked();
  setup.slipping = m.slipping();
  const Eigen::VectorXd& x0 = g.X.col(0);
  setup.engine_speed = x0[0];
  setup.body_speeds = m.speedMap() * x0.segment(1, m.state().d);
  setup.torsion = x0[m.state().torsion()];
  setup.wheel_speed = x0[m.state().wheelSpeed()];
  SimulationOptions options;
  options.friction = FrictionLaw::Prescribed;  // the optimiser's torques as they are (no stick-slip)
  options.integrator = Integrator::Adaptive;
  options.relative_tolerance = options.absolute_tolerance = 1e-10;
  options.duration = g.t_final;
  options.max_step = g.t_final / N / 4;
  const SimulationResult sim = simulate(pt, setup, history, options);
  // Compare at the nodes: the sample nearest each node time.
  const Eigen::VectorXd scale = g.X.cwiseAbs().rowwise().maxCoeff();
  double worst = 0.0;
  std::size_t j = 0;
  for (int k = 0; k <= N; ++k) {
    const double t = g.t_final * k / N;
    while (j + 1 < sim.samples.size() && std::abs(sim.samples[j + 1].t - t) <= std::abs(sim.samples[j].t - t)) ++j;
    if (std::abs(sim.samples[j].t - t) > 1e-9) continue;
    const SimulationSample& sample = sim.samples[j];
    const Eigen::VectorXd x = m.stateFromBodySpeeds(sample.engine_speed, sample.body_speeds, sample.torsion, sample.wheel_speed);
    worst = std::max(worst, ((x - g.X.col(k)).cwiseAbs().cwiseQuotient(scale)).maxCoeff());
  }
  EXPECT_LE(worst, 1e-5) << "relative state error at the nodes";
  // Constraints along the whole re-simulation.
  const Gearbox& box = pt.gearbox;
  // Path constraints hold at the nodes (both ends of every interval); between nodes the shaft
  // mode can carry a slip across zero by a little: allowed 1e-3 of the largest body speed.
  const double slip_tolerance = 1e-3 * sim.samples.front().body_speeds.cwiseAbs().maxCoeff();
  double worst_slip = 0.0;
  for (const SimulationSample& sample : sim.samples) {
    EXPECT_GE(sample.engine_speed, pt.engine.speedMin() * (1 - 1e-6));
    EXPECT_LE(sample.engine_speed, pt.engine.speedMax() * (1 + 1e-6));
    EXPECT_GE(sample.phi, pt.torque_converter.phiMin() - 1e-6);
    EXPECT_LE(sample.phi, pt.torque_converter.phiMax() + 1e-6);
    for (int e = 0; e < box.numElements(); ++e)
      EXPECT_LE(std::abs(sample.element_torques[e]), box.elements[e].capacity * (1 + 1e-3)) << box.elements[e].name;
    for (int k = 0; k < m.state().s; ++k) {
      const int e = m.slipping()[k];
      // Dissipation in the known slip direction (a small tolerance: between the nodes).
      worst_slip = std::min(worst_slip, problem.slipSigns()[k] * sample.element_slips[e]);
      EXPECT_GE(problem.slipSigns()[k] * sample.element_slips[e], -slip_tolerance) << box.elements[e].name << " at " << sample.t;
    }
    const double margin = pt.engine.fullLoadMargin(sample.engine_speed, sample.controls[0], TableBounds::Extend).value;
    EXPECT_GE(margin, -1e-3);
  }
  std::printf("re-simulation: worst node state error %.2e (relative), worst wrong-direction slip %.3g rad/s\n", worst, -worst_slip);
}

TEST_F(ShiftOptimizationTest, ReSimulationReproducesTheOptimalStates) {
  const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0);
  ShiftOptimizer optimizer(problem, {});
  const ShiftSolution min_time = optimizer.minTime();
  ASSERT_TRUE(min_time.converged());
  expectHonestDiscretisation(*powertrain, problem, min_time);
  const ShiftSolution smooth = optimizer.minJerk(0.243, &min_time);
  ASSERT_TRUE(smooth.converged());
  expectHonestDiscretisation(*powertrain, problem, smooth);
  const ShiftProblem p45(*powertrain, shift("4", "5"), 15.0);
  const ShiftSolution s45 = ShiftOptimizer(p45, {}).minTime();
  ASSERT_TRUE(s45.converged());
  expectHonestDiscretisation(*powertrain, p45, s45);
}

TEST_F(ShiftOptimizationTest, WarmStartFromAnotherGridIsResampled) {
  const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0);
  const ShiftSolution coarse = ShiftOptimizer(problem, {}).minTime();
  ASSERT_TRUE(coarse.converged());
  const ocp::GridTrajectory fine = ShiftOptimizer::resample(coarse.grid, 100);
  ASSERT_EQ(fine.U.cols(), 100);
  for (int k = 0; k <= 50; ++k) EXPECT_LE((fine.X.col(2 * k) - coarse.grid.X.col(k)).cwiseAbs().maxCoeff(), 1e-12);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(fine.U.col(k), coarse.grid.U.col(k / 2));
  ShiftSolveOptions options;
  options.intervals = 100;
  const ShiftSolution solution = ShiftOptimizer(problem, options).minTime(&coarse);
  EXPECT_TRUE(solution.converged()) << ocp::toString(solution.solver.status);
}

TEST_F(ShiftOptimizationTest, TooWeakOnComingElementIsReportedInfeasible) {
  // K3 at 300 N·m cannot hold gear 2 at the end of the shift: no feasible shift exists.
  Powertrain weak = *powertrain;
  weak.gearbox.elements[weak.gearbox.findElement("K3")].capacity = 300.0;
  const ShiftProblem problem(weak, shift("1", "2"), 6.0);
  const ShiftSolution s = ShiftOptimizer(problem, {}).minTime();
  EXPECT_FALSE(s.converged());
  EXPECT_EQ(s.solver.status, ocp::SolveStatus::Infeasible) << ocp::toString(s.solver.status);
}

}  // namespace
}  // namespace atshift
