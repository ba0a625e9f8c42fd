// min T's start from the sync end (ShiftOptimizer::fromSyncEnded, docs/model.md §17): the
// target gear's states lifted into the shift's coordinates, the on-coming elements' holding
// torques, the two phases joined onto the steady end's grid, and the steady end solved from it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/powertrain/operating_point.hpp"
#include "support/dormand_prince.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

const Powertrain& hauler() {
  static const Powertrain pt = loadPowertrain(testing::referencePowertrain());
  return pt;
}

ShiftProblem problemOf(const std::string& from, const std::string& to, double speed_kmh) {
  const Powertrain& pt = hauler();
  static const GearTable table = pt.gearTable();
  return ShiftProblem(pt, *table.findShift(pt.gearbox(), from, to), speed_kmh);
}

/// The on-coming slips of an inertia-phase state (model().slipping() after the off-going ones).
Eigen::VectorXd onComingSlips(const ShiftProblem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  const PowertrainDynamics& m = p.model();
  PowertrainDynamicsData data = m.createData();
  m.calc(data, x, u, TableBounds::Extend);
  const int n_off = static_cast<int>(p.shift().off_going.size());
  Eigen::VectorXd slips(m.state().s - n_off);
  for (int k = n_off; k < m.state().s; ++k) slips[k - n_off] = data.values[m.nx() + m.outputs().slip(k)];
  return slips;
}

/// min T with the sync end, from nothing.
ShiftSolution syncEndedMinTime(const ShiftProblem& p) {
  ShiftSolveOptions options;
  options.end = ShiftEnd::Sync;
  return ShiftOptimizer(p, options).minTime();
}

TEST(SyncEndedStart, ALiftedTargetStateHasItsOnComingSlipsZeroAndMapsBack) {
  // 9-5 (K2 B2 -> K1 B1, held K3): the target gear's steady state and two states off it.
  const ShiftProblem p = problemOf("9", "5", 12.75);
  const Eigen::VectorXd x_gear = p.targetState(p.finalState());
  for (const double factor : {1.0, 0.7, 1.3}) {
    Eigen::VectorXd xg = x_gear;
    xg.head(xg.size() - 1) *= factor;  // the engine, the gear's speed and the twist moved together
    const Eigen::VectorXd x = p.shiftState(xg);
    EXPECT_LT((p.targetState(x) - xg).cwiseAbs().maxCoeff(), 1e-9 * xg.cwiseAbs().maxCoeff());
    EXPECT_LT(onComingSlips(p, x, p.finalControl()).cwiseAbs().maxCoeff(), 1e-9 * xg.cwiseAbs().maxCoeff());
  }
  EXPECT_LT((p.shiftState(x_gear) - p.finalState()).cwiseAbs().maxCoeff(), 1e-9 * x_gear.cwiseAbs().maxCoeff());
}

TEST(SyncEndedStart, HoldingTorquesKeepTheOnComingSlipsAtZeroRate) {
  // At the steady end they are the holding controls found by the other route (least squares on
  // the whole dynamics at rate 0); off the steady point, a step along f leaves the slips zero.
  const ShiftProblem p = problemOf("9", "5", 12.75);
  const Eigen::VectorXd& x = p.finalState();
  const Eigen::VectorXd& u_end = p.finalControl();
  const Eigen::VectorXd u = p.holdingTorques(x, u_end[StateLayout::fuel()]);
  const int n_off = static_cast<int>(p.shift().off_going.size());
  EXPECT_EQ(u.head(1 + n_off), u_end.head(1 + n_off));
  EXPECT_LT((u - u_end).cwiseAbs().maxCoeff(), 1e-6 * u_end.cwiseAbs().maxCoeff()) << u.transpose() << "\n" << u_end.transpose();
  // Off it: the engine at 1.2 times its speed and the fuel cut (the settle phase's kind of state).
  Eigen::VectorXd off = x;
  off[StateLayout::engineSpeed()] *= 1.2;
  const Eigen::VectorXd held = p.holdingTorques(off, 0.0);
  const PowertrainDynamics& m = p.model();
  PowertrainDynamicsData data = m.createData();
  m.calc(data, off, held, TableBounds::Extend);
  const double h = 1e-3;  // slips are linear in x: a step along f moves them by h·(their rate)
  const Eigen::VectorXd moved = off + h * Eigen::VectorXd(data.f(m.nx()));
  const double scale = h * data.f(m.nx()).cwiseAbs().maxCoeff();
  EXPECT_LT(onComingSlips(p, moved, held).cwiseAbs().maxCoeff(), 1e-9 * scale);
  // ...which the controls of the end, held at this state, would not do.
  const Eigen::VectorXd other = p.holdingTorques(x, 0.0);
  m.calc(data, off, other, TableBounds::Extend);
  const Eigen::VectorXd drifted = off + h * Eigen::VectorXd(data.f(m.nx()));
  EXPECT_GT(onComingSlips(p, drifted, other).cwiseAbs().maxCoeff(), 1e-6 * scale);
}

TEST(SyncEndedStart, TheJoinedShiftKeepsItsEndsItsDurationAndEveryTorquesImpulse) {
  const ShiftProblem p = problemOf("9", "5", 12.75);
  const ocp::GridTrajectory inertia = p.linearGuess(10, 0.01);
  ocp::GridTrajectory settle = p.settleGuess(7);
  settle.t_final = 0.05;
  for (int k = 0; k < 7; ++k) settle.U(0, k) *= 0.5 + 0.1 * k;  // a fuel that varies
  const int N = 12;  // T0 = 0.01 s falls on node 2 of 12 over 0.06 s
  const ocp::GridTrajectory g = p.joinedAtSynchronisation(inertia, settle, N);
  ASSERT_EQ(g.X.cols(), N + 1);
  ASSERT_EQ(g.U.cols(), N);
  EXPECT_DOUBLE_EQ(g.t_final, 0.06);
  const double tol = 1e-9 * p.finalState().cwiseAbs().maxCoeff();
  EXPECT_LT((g.X.col(0) - inertia.X.col(0)).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((g.X.col(2) - inertia.X.col(10)).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((g.X.col(N) - p.shiftState(settle.X.col(7))).cwiseAbs().maxCoeff(), tol);
  // Impulses: every control integrated over the joined grid equals its integral over the phases.
  Eigen::VectorXd phases = inertia.U.rowwise().sum() * (0.01 / 10);
  for (int k = 0; k < 7; ++k)
    phases += p.holdingTorques(p.shiftState(settle.X.col(k)), settle.U(0, k)) * (0.05 / 7);
  const Eigen::VectorXd joined = g.U.rowwise().sum() * (0.06 / N);
  EXPECT_LT((joined - phases).cwiseAbs().maxCoeff(), 1e-9 * phases.cwiseAbs().maxCoeff()) << joined.transpose() << "\n"
                                                                                          << phases.transpose();
}

TEST(SyncEndedStart, FromTheJoinedShiftTheSteadyEndFindsTheSameOptimum) {
  // The reference 1-2 at 6 km/h (B5 -> K3, held K1 B4): from min T with the sync end, its two
  // phases joined, min T with the steady end converges to the min T from nothing.
  const ShiftProblem p = problemOf("1", "2", 6.0);
  const ShiftSolution sync = syncEndedMinTime(p);
  ASSERT_TRUE(sync.converged()) << sync.message;
  const ShiftSolveOptions options;
  const ocp::GridTrajectory joined = p.joinedAtSynchronisation(sync.grid, sync.settle_grid, options.intervals);
  EXPECT_NEAR(joined.t_final, sync.grid.t_final + sync.settle_grid.t_final, 1e-12);
  const ShiftSolution cold = ShiftOptimizer(p, options).minTime();
  ASSERT_TRUE(cold.converged()) << cold.message;
  ShiftSolution warm;
  warm.objective = ShiftObjective::MinTime;
  warm.grid = joined;
  ShiftOptimizer optimizer(p, options);
  const ShiftSolution from_sync = optimizer.minTime(&warm);
  ASSERT_TRUE(from_sync.converged()) << from_sync.message;
  EXPECT_NEAR(from_sync.duration, cold.duration, 1e-3 * cold.duration);
}

// The steady end reached in two stages (ShiftOptimizer::minTimeInTwoStages, docs/model.md §17):
// the hauler's 9-5 at road load (K2 B2 -> K1 B1), which the one-phase form does not solve.
struct TwoStages : ::testing::Test {
  static void SetUpTestSuite() {
    problem = std::make_unique<ShiftProblem>(problemOf("9", "5", 15.0));
    sync = std::make_unique<ShiftSolution>(syncEndedMinTime(*problem));
    ASSERT_TRUE(sync->converged()) << sync->message;
    optimizer = std::make_unique<ShiftOptimizer>(*problem, ShiftSolveOptions{});
    staged = std::make_unique<ShiftSolution>(optimizer->minTimeInTwoStages(*sync));
  }
  static void TearDownTestSuite() {
    staged.reset();
    optimizer.reset();
    sync.reset();
    problem.reset();
  }
  static std::unique_ptr<ShiftProblem> problem;
  static std::unique_ptr<ShiftSolution> sync, staged;
  static std::unique_ptr<ShiftOptimizer> optimizer;
};
std::unique_ptr<ShiftProblem> TwoStages::problem;
std::unique_ptr<ShiftSolution> TwoStages::sync, TwoStages::staged;
std::unique_ptr<ShiftOptimizer> TwoStages::optimizer;

TEST_F(TwoStages, MinTimeIsTheTimeToTheSteadyPointAndShorterThanTheSyncEndsSettling) {
  ASSERT_EQ(staged->solver.status, ocp::SolveStatus::Optimal) << staged->message;
  EXPECT_TRUE(staged->in_two_stages);
  EXPECT_NEAR(staged->settling_time, staged->grid.t_final + staged->settle_grid.t_final, 1e-12);
  EXPECT_EQ(staged->shiftDuration(), staged->settling_time);
  EXPECT_EQ(staged->sync_time, staged->grid.t_final);
  // The sync end minimises the synchronisation time and then the settling; the two stages the
  // sum: each is shorter in what it minimises (the sync end's solution is feasible here).
  EXPECT_LT(staged->settling_time, sync->settling_time * (1.0 - 1e-3));
  EXPECT_GT(staged->sync_time, sync->sync_time * (1.0 + 1e-3));
  // The whole jerk is the shift's: it ends at the steady point.
  EXPECT_EQ(staged->shiftJerkIntegral(), staged->jerk_integral);
  std::printf("9-5 at 15 km/h: two stages lock at %.4f s, steady at %.4f s (%d iterations, %.2f s); the sync end locks at %.4f "
              "s, steady at %.4f s (%d iterations, %.2f s)\n",
              staged->sync_time, staged->settling_time, staged->total_iterations, staged->total_cpu_time, sync->sync_time,
              sync->settling_time, sync->total_iterations, sync->total_cpu_time);
}

TEST_F(TwoStages, TheShiftLocksAtTheJunctionAndTheLockedGearReachesItsSteadyPointWithinCapacity) {
  ASSERT_TRUE(staged->converged()) << staged->message;
  const ShiftProblem& p = *problem;
  const ocp::GridTrajectory& g = staged->grid;
  const ocp::GridTrajectory& settle = staged->settle_grid;
  const Eigen::VectorXd x_sync = g.X.col(g.X.cols() - 1);
  const double scale = p.finalState().cwiseAbs().maxCoeff();
  EXPECT_LT(onComingSlips(p, x_sync, g.U.col(g.U.cols() - 1)).cwiseAbs().maxCoeff(), 1e-6 * scale);
  EXPECT_LT((settle.X.col(0) - p.targetState(x_sync)).cwiseAbs().maxCoeff(), 1e-6 * scale);
  // The end: the target gear's steady point at the start speed (operating_point.cpp's own solve).
  const OperatingPoint steady = steadyOperatingPoint(hauler(), p.shift().to, 15.0);
  const Eigen::VectorXd x_end = settle.X.col(settle.X.cols() - 1);
  EXPECT_LT((x_end - steady.state).cwiseQuotient(steady.state.cwiseAbs().cwiseMax(1e-3)).cwiseAbs().maxCoeff(), 1e-6)
      << x_end.transpose() << "\n" << steady.state.transpose();
  // Every engaged element of gear 5 holds within its capacity at every settle node; and an
  // on-coming one holds against its slip direction, which the one-phase form cannot (why the
  // one-phase form finds no shift here: docs/model.md §22).
  const PowertrainDynamics& gear = p.targetModel();
  PowertrainDynamicsData data = gear.createData();
  const Gearbox& box = hauler().gearbox();
  const int n_off = static_cast<int>(p.shift().off_going.size());
  double against = 0.0;
  for (Eigen::Index k = 0; k < settle.U.cols(); ++k) {
    for (const Eigen::Index node : {k, k + 1}) {
      gear.calc(data, settle.X.col(node), settle.U.col(k), TableBounds::Extend);
      for (int l = 0; l < gear.outputs().L; ++l) {
        const int element = gear.locked()[l];
        const double reaction = data.values[gear.nx() + gear.outputs().reactionTorque(l)];
        EXPECT_LE(std::abs(reaction), box.elements[element].capacity * (1.0 + 1e-6)) << box.elements[element].name;
        for (int j = n_off; j < p.model().state().s; ++j)
          if (p.model().slipping()[j] == element) against = std::max(against, p.slipSigns()[j] * reaction);
      }
    }
  }
  EXPECT_GT(against, 10.0) << "N·m held against an on-coming element's slip direction";
  // The reported settle peaks: at least the nodes' reactions, within capacity.
  ASSERT_EQ(staged->settle_peak_reaction.size(), static_cast<std::size_t>(gear.outputs().L));
  for (int l = 0; l < gear.outputs().L; ++l) {
    double at_nodes = 0.0;
    for (Eigen::Index k = 0; k < settle.U.cols(); ++k) {
      gear.calc(data, settle.X.col(k), settle.U.col(k), TableBounds::Extend);
      at_nodes = std::max(at_nodes, std::abs(data.values[gear.nx() + gear.outputs().reactionTorque(l)]));
    }
    EXPECT_GE(staged->settle_peak_reaction[l], at_nodes * (1.0 - 1e-12));
    EXPECT_LE(staged->settle_peak_reaction[l], box.elements[gear.locked()[l]].capacity * (1.0 + 1e-6));
  }
  EXPECT_TRUE(sync->settle_peak_reaction.size() == staged->settle_peak_reaction.size());
}

TEST_F(TwoStages, TheLockedGearsSecondStageReintegratesToItsNodesAndHoldsWithinCapacityBetweenThem) {
  // The settle phase's fuel, held over each interval, integrated by the tests' own adaptive
  // Dormand–Prince from its first node: every node is met (the optimiser's RK4 resolves the
  // stage), and at every accepted step every reaction is within its capacity.
  ASSERT_TRUE(staged->converged()) << staged->message;
  const ocp::GridTrajectory& settle = staged->settle_grid;
  const PowertrainDynamics& gear = problem->targetModel();
  PowertrainDynamicsData data = gear.createData();
  const Gearbox& box = hauler().gearbox();
  const int N = static_cast<int>(settle.U.cols()), nx = gear.nx();
  const double h = settle.t_final / N;
  const Eigen::VectorXd scale = settle.X.cwiseAbs().rowwise().maxCoeff().cwiseMax(1e-3);
  testing::DormandPrinceOptions options;
  options.relative_tolerance = 1e-10;
  options.absolute_tolerance = 1e-12 * scale;
  Eigen::VectorXd x = settle.X.col(0);
  double worst = 0.0, worst_reaction = 0.0;
  for (int k = 0; k < N; ++k) {
    const Eigen::VectorXd u = settle.U.col(k);
    const auto f = [&](const Eigen::VectorXd& state) {
      gear.calc(data, state, u, TableBounds::Extend);
      return Eigen::VectorXd(data.values.head(nx));
    };
    const auto observe = [&](double, const Eigen::VectorXd& state) {
      gear.calc(data, state, u, TableBounds::Extend);
      for (int l = 0; l < gear.outputs().L; ++l)
        worst_reaction = std::max(worst_reaction, std::abs(data.values[nx + gear.outputs().reactionTorque(l)]) /
                                                      box.elements[gear.locked()[l]].capacity);
    };
    x = testing::integrateDormandPrince(f, x, k * h, (k + 1) * h, options, observe);
    worst = std::max(worst, (x - settle.X.col(k + 1)).cwiseQuotient(scale).cwiseAbs().maxCoeff());
    x = settle.X.col(k + 1);  // node by node, as the shooting does
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_LE(worst_reaction, 1.0 + 1e-6);
  std::printf("settle stage: worst node error %.3g of the states' sizes, largest reaction %.3f of its capacity\n", worst,
              worst_reaction);
}

TEST_F(TwoStages, TheInertiaPhaseReplaysWithFrictionNeverMotoringAndTheEnergyAccountClosed) {
  ASSERT_TRUE(staged->converged()) << staged->message;
  EXPECT_TRUE(staged->replay_message.empty()) << staged->replay_message;
  double dissipated = 0.0;
  for (double e : staged->dissipated_energy) dissipated += e;
  EXPECT_GT(dissipated, 0.0);
  for (std::size_t k = 0; k < staged->dissipated_energy.size(); ++k) {
    EXPECT_GE(staged->dissipated_energy[k], 0.0) << "element " << k;
    EXPECT_LE(-staged->replay_negative_dissipation[k], 1e-9 * dissipated) << "element " << k;
  }
  const SimulationResult replay = optimizer->replaySimulation(*staged);
  EXPECT_LE(replay.energyResidualRelative(), 1e-6);
  EXPECT_LT(staged->replay_state_error, 1e-5);
}

TEST_F(TwoStages, AreRejectedWhereTheyDoNotApply) {
  ShiftSolveOptions sync_options;
  sync_options.end = ShiftEnd::Sync;
  EXPECT_THROW(ShiftOptimizer(*problem, sync_options).minTimeInTwoStages(*sync), std::invalid_argument);
  ShiftSolution not_min_time = *sync;
  not_min_time.objective = ShiftObjective::MinJerk;
  EXPECT_THROW(optimizer->minTimeInTwoStages(not_min_time), std::invalid_argument);
  ShiftSolution failed = *sync;
  failed.solver.status = ocp::SolveStatus::Infeasible;
  EXPECT_THROW(optimizer->minTimeInTwoStages(failed), std::invalid_argument);
  ShiftSolveOptions finer;
  finer.intervals = 30;
  EXPECT_THROW(ShiftOptimizer(*problem, finer).minTimeInTwoStages(*sync), std::invalid_argument);
  const Powertrain& pt = hauler();
  const ShiftProblem coasting(pt, *pt.gearTable().findShift(pt.gearbox(), "1", "2"), 6.0, 0.0, 0.0);
  ASSERT_EQ(coasting.engineEnd(), EngineEnd::Free);
  try {
    ShiftOptimizer(coasting, {}).minTimeInTwoStages(*sync);
    ADD_FAILURE() << "a power-off pedal shift's free engine has no steady point to reach in two stages";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("engine free"), std::string::npos) << e.what();
  }
}

TEST(TwoStagesNearStandstill, TheLockMayComeLaterThanTheOnePhaseBoundOnTheDuration) {
  // The hauler's 3-2 at 2.99 km/h, road load (B3 B5 -> K3 B4): its time scale from the start's
  // rates is 4.4 ms, and the two stages lock after 20 of them (the one-phase bound), at about
  // 93 ms: they are bounded as the settling is (ShiftProblem::settleUpper).
  const ShiftProblem p = problemOf("3", "2", 2.9875);
  const ShiftSolution sync = syncEndedMinTime(p);
  ASSERT_TRUE(sync.converged()) << sync.message;
  const ShiftSolution staged = ShiftOptimizer(p, {}).minTimeInTwoStages(sync);
  ASSERT_EQ(staged.solver.status, ocp::SolveStatus::Optimal) << staged.message;
  EXPECT_GT(staged.sync_time, p.durationUpper() * (1.0 + 1e-3)) << "beyond the one-phase bound, 20 T_s";
  EXPECT_LT(staged.sync_time, staged.settling_time);
  std::printf("3-2 at 2.99 km/h: T_s %.4g s, the two stages lock at %.4f s and are steady at %.4f s (%d + %d iterations)\n",
              p.timeScale(), staged.sync_time, staged.settling_time, sync.total_iterations, staged.total_iterations);
}

}  // namespace
}  // namespace atshift
