// Skip shifts that swap two or more element pairs, made in stages through an intermediate gear
// (staged_shift_problem.hpp, staged_shift_solver.hpp, docs/model.md §17): the gear chosen, the
// lift of a stage into the whole shift against the powertrain's own dynamics, the switch's
// kinematics, and a staged min T replayed, stage by stage, by the simulator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/staged_shift_solver.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

const Powertrain& hauler() {
  static const Powertrain pt = loadPowertrain(testing::referencePowertrain());
  return pt;
}

const Powertrain& car() {
  static const Powertrain pt = loadPowertrain(testing::gearboxPath("passenger-car-8hp70.yaml"));
  return pt;
}

const Shift& shiftOf(const Powertrain& pt, const std::string& from, const std::string& to) {
  const Shift* shift = pt.gearTable().findShift(pt.gearbox(), from, to);
  EXPECT_NE(shift, nullptr) << from << "-" << to;
  return *shift;
}

std::string gearName(const Powertrain& pt, int gear) { return gear < 0 ? "none" : pt.gearbox().gears[gear].name; }

int gearIndex(const Powertrain& pt, const std::string& name) {
  for (std::size_t g = 0; g < pt.gearbox().gears.size(); ++g)
    if (pt.gearbox().gears[g].name == name) return static_cast<int>(g);
  return -1;
}

TEST(StagedShift, TheIntermediateGearLiesBetweenAndSharesTheHeldElements) {
  // The car's 7-3 (A D -> B E, held C): gears 5 (B C D) and 6 (C D E) both qualify; 5's ratio
  // 1.2845 is nearer the geometric mean of 0.8392 and 2.1039 (1.329) than 6's 1.0.
  const Powertrain& c = car();
  EXPECT_EQ(gearName(c, intermediateGear(c, shiftOf(c, "7", "3"))), "5");
  EXPECT_NO_THROW(StagedShiftProblem(ShiftProblem(c, shiftOf(c, "7", "3"), 60.0), gearIndex(c, "6")));
  // 1-4 (A C -> D E, held B): through 2 (A B E) or 3 (B C E); 2's 3.13 is nearer sqrt(4.70·1.67).
  EXPECT_EQ(gearName(c, intermediateGear(c, shiftOf(c, "1", "4"))), "2");
  // The hauler's 9-5 (K2 B2 -> K1 B1, held K3) through 7 (K1 K2 K3); its 4-8 swaps three pairs
  // (K1 K3 B3 -> K2 B2 B5), one in the first stage, two in the second, through 6 (K1 K3 B2).
  const Powertrain& h = hauler();
  EXPECT_EQ(gearName(h, intermediateGear(h, shiftOf(h, "9", "5"))), "7");
  EXPECT_EQ(gearName(h, intermediateGear(h, shiftOf(h, "4", "8"))), "6");
  // A double swap between neighbours has no gear between (the hauler's 3-2: B3 B5 -> K3 B4), a
  // single swap nothing to stage.
  EXPECT_EQ(intermediateGear(h, shiftOf(h, "3", "2")), -1);
  EXPECT_EQ(intermediateGear(h, shiftOf(h, "1", "2")), -1);
  EXPECT_EQ(swappedElements(h.gearbox(), shiftOf(h, "9", "5")), "K2 B2 for K1 B1");
  // A gear whose stages are no direct shifts, or that is an end of the shift, is no stage.
  const ShiftProblem nine_five(h, shiftOf(h, "9", "5"), 15.0);
  EXPECT_THROW(StagedShiftProblem(nine_five, gearIndex(h, "9")), DomainError);
  EXPECT_THROW(StagedShiftProblem(nine_five, gearIndex(h, "1")), DomainError);
}

TEST(StagedShift, ALiftedStageMovesAsTheWholeShiftWithItsLockedElementsAtTheirReactions) {
  // x = T_k·x_k and u = the whole shift's control of u_k: the whole shift's dynamics at (x, u)
  // must be T_k·f_k(x_k, u_k), the stage's own, at states and torques off the ends too.
  const Powertrain& h = hauler();
  const ShiftProblem whole(h, shiftOf(h, "9", "5"), 15.0);
  const StagedShiftProblem staged(whole, intermediateGear(h, whole.shift()));
  const PowertrainDynamics& m = whole.model();
  PowertrainDynamicsData data = m.createData();
  for (int k = 0; k < 2; ++k) {
    const ShiftProblem& stage = staged.stage(k);
    const PowertrainDynamics& sm = stage.model();
    PowertrainDynamicsData stage_data = sm.createData();
    const Gearbox& box = h.gearbox();
    for (const double a : {0.0, 0.3, 0.8}) {
      Eigen::VectorXd x = (1.0 - a) * stage.initialState() + a * stage.finalState();
      x[0] *= 1.0 + 0.1 * a;  // the engine off the line between the ends
      Eigen::VectorXd u = (1.0 - a) * stage.initialControl() + a * stage.finalControl();
      for (int j = 0; j < sm.state().s; ++j)  // half of each capacity, in each torque's direction
        if (u[1 + j] != 0.0) u[1 + j] = std::copysign(0.5 * box.elements[sm.slipping()[j]].capacity, u[1 + j]);
      sm.calc(stage_data, x, u, TableBounds::Extend);
      const Eigen::VectorXd f_stage = stage_data.values.head(sm.nx());
      const Eigen::VectorXd u_whole = staged.wholeControl(k, u, stage_data.values.tail(sm.ny()));
      m.calc(data, staged.toWhole(k) * x, u_whole, TableBounds::Extend);
      const Eigen::VectorXd expected = staged.toWhole(k) * f_stage;
      const double scale = expected.cwiseAbs().maxCoeff();
      EXPECT_LT((data.values.head(m.nx()) - expected).cwiseAbs().maxCoeff(), 1e-9 * scale) << "stage " << k << " at " << a;
      // The elements the stage holds do not slip in the whole shift either.
      for (std::size_t l = 0; l < sm.locked().size(); ++l) {
        const auto it = std::find(m.slipping().begin(), m.slipping().end(), sm.locked()[l]);
        if (it == m.slipping().end()) continue;
        const int j = static_cast<int>(it - m.slipping().begin());
        EXPECT_NEAR(data.values[m.nx() + m.outputs().slip(j)], 0.0, 1e-9 * std::abs(x[0])) << box.elements[sm.locked()[l]].name;
        EXPECT_NE(u_whole[1 + j], 0.0) << "a held element carries its reaction";
      }
    }
  }
}

TEST(StagedShift, TheSwitchKeepsEveryBodySpeedAndStartsTheSecondStageWithItsOffGoingSlipsZero) {
  const Powertrain& h = hauler();
  const ShiftProblem whole(h, shiftOf(h, "9", "5"), 15.0);
  const StagedShiftProblem staged(whole, intermediateGear(h, whole.shift()));
  // Gear 7's steady point, in the first stage's coordinates, and the same point sped up by 30 %.
  for (const double factor : {1.0, 1.3}) {
    const Eigen::VectorXd x0 = factor * staged.stage(0).finalState();
    const Eigen::VectorXd x1 = staged.switchMap() * x0;
    const Eigen::VectorXd a = staged.toWhole(0) * x0, b = staged.toWhole(1) * x1;
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9 * a.cwiseAbs().maxCoeff()) << factor;
    const PowertrainDynamics& second = staged.stage(1).model();
    PowertrainDynamicsData data = second.createData();
    second.calc(data, x1, staged.stage(1).initialControl(), TableBounds::Extend);
    for (std::size_t k = 0; k < staged.stage(1).shift().off_going.size(); ++k)
      EXPECT_NEAR(data.values[second.nx() + second.outputs().slip(static_cast<int>(k))], 0.0, 1e-9 * a.cwiseAbs().maxCoeff());
  }
  // The switch map takes gear 7's point to where the second stage starts.
  const Eigen::VectorXd start = staged.switchMap() * staged.stage(0).finalState();
  EXPECT_LT((start - staged.stage(1).initialState()).cwiseAbs().maxCoeff(), 1e-9 * start.cwiseAbs().maxCoeff());
  // The stages begin and end where the whole shift does.
  EXPECT_LT((staged.toWhole(0) * staged.stage(0).initialState() - whole.initialState()).cwiseAbs().maxCoeff(),
            1e-9 * whole.initialState().cwiseAbs().maxCoeff());
  EXPECT_LT((staged.toWhole(1) * staged.stage(1).finalState() - whole.finalState()).cwiseAbs().maxCoeff(),
            1e-9 * whole.finalState().cwiseAbs().maxCoeff());
}

// The hauler's 9-5 at 15 km/h, road load, in stages through gear 7 (9-7: B2 for K1, then 7-5:
// K2 for B1): one solve for every test of the suite, which runs in one process (tests/CMakeLists.txt).
struct StagedNineFive : ::testing::Test {
  static void SetUpTestSuite() {
    whole = std::make_unique<ShiftProblem>(hauler(), shiftOf(hauler(), "9", "5"), 15.0);
    staged = std::make_unique<StagedShiftProblem>(*whole, intermediateGear(hauler(), whole->shift()));
    // Through the optimizer's policy (its message too): the same solve as minTimeInStages.
    ShiftSolveOptions options;
    options.stages = StagePolicy::Always;
    solution = std::make_unique<ShiftSolution>(ShiftOptimizer(*whole, options).minTime());
  }
  static void TearDownTestSuite() {
    solution.reset();
    staged.reset();
    whole.reset();
  }
  static std::unique_ptr<ShiftProblem> whole;
  static std::unique_ptr<StagedShiftProblem> staged;
  static std::unique_ptr<ShiftSolution> solution;
  /// The whole shift's slipping index of an element.
  static int slipIndex(const std::string& name) {
    const PowertrainDynamics& m = whole->model();
    for (std::size_t j = 0; j < m.slipping().size(); ++j)
      if (hauler().gearbox().elements[m.slipping()[j]].name == name) return static_cast<int>(j);
    return -1;
  }
};
std::unique_ptr<ShiftProblem> StagedNineFive::whole;
std::unique_ptr<StagedShiftProblem> StagedNineFive::staged;
std::unique_ptr<ShiftSolution> StagedNineFive::solution;

TEST_F(StagedNineFive, ConvergesAndSaysThroughWhichGearAndWhen) {
  const ShiftSolution& s = *solution;
  ASSERT_EQ(s.solver.status, ocp::SolveStatus::Optimal) << s.message;
  EXPECT_EQ(s.stages.through_gear, gearIndex(hauler(), "7"));
  EXPECT_GT(s.stages.switchTime(), 0.0);
  EXPECT_LT(s.stages.switchTime(), s.duration);
  EXPECT_EQ(s.settling_time, s.duration);
  EXPECT_EQ(s.message.find("the swap of K2 B2 for K1 B1 made in stages (asked for); in stages through gear 7: 9-7 (B2 for "
                           "K1) synchronises at"),
            0u)
      << s.message;
  EXPECT_NE(s.message.find("7-5 (K2 for B1)"), std::string::npos) << s.message;
  EXPECT_TRUE(s.outputsFinite());
}

TEST_F(StagedNineFive, TheWholeShiftRunsFromItsStartThroughTheLockToItsSteadyEnd) {
  const ShiftSolution& s = *solution;
  const SampledTrajectory& tr = s.trajectory;
  const Eigen::VectorXd scale = whole->stateScale();
  EXPECT_LT((tr.x.col(0) - whole->initialState()).cwiseQuotient(scale).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((tr.x.col(tr.x.cols() - 1) - whole->finalState()).cwiseQuotient(scale).cwiseAbs().maxCoeff(), 1e-6);
  // The junction: the first stage's end and the second's start are one state of the whole
  // shift, and K1, the first stage's on-coming element, has locked there (its slip rows).
  const std::array<ocp::GridTrajectory, 2>& grids = s.stages.grids;
  ASSERT_EQ(grids[0].U.cols(), 50);
  ASSERT_EQ(grids[1].U.cols(), 50);
  EXPECT_NEAR(grids[0].t_final, s.stages.switchTime(), 1e-15);
  EXPECT_NEAR(grids[0].t_final + grids[1].t_final, s.duration, 1e-12);
  const Eigen::VectorXd end0 = staged->toWhole(0) * grids[0].X.col(50), start1 = staged->toWhole(1) * grids[1].X.col(0);
  EXPECT_LT((end0 - start1).cwiseQuotient(scale).cwiseAbs().maxCoeff(), 1e-8);
  const OutputLayout& out = whole->model().outputs();
  PowertrainDynamicsData data = whole->model().createData();
  whole->model().calc(data, end0, tr.u.col(0), TableBounds::Extend);
  const double w = std::abs(whole->initialState()[0]);
  EXPECT_NEAR(data.values[whole->model().nx() + out.slip(slipIndex("K1"))], 0.0, 1e-8 * w);
  // The elements a stage holds do so within their capacities, with whatever reaction it takes:
  // K2 through the first stage, K1 through the second.
  const Gearbox& box = hauler().gearbox();
  const auto capacity = [&](const char* name) { return box.elements[whole->model().slipping()[slipIndex(name)]].capacity; };
  double k2 = 0.0, k1 = 0.0;
  for (Eigen::Index i = 0; i < tr.x.cols(); ++i) {
    if (tr.t[static_cast<std::size_t>(i)] < s.stages.switchTime() * (1.0 - 1e-9))
      k2 = std::max(k2, std::abs(tr.u(1 + slipIndex("K2"), i)));
    else
      k1 = std::max(k1, std::abs(tr.u(1 + slipIndex("K1"), i)));
  }
  EXPECT_GT(k2, 1.0);
  EXPECT_LE(k2, capacity("K2") * (1.0 + 1e-6));
  EXPECT_GT(k1, 1.0);
  EXPECT_LE(k1, capacity("K1") * (1.0 + 1e-6));
  // K1's slip closes through the first stage: at its last sample, one RK4 step before the lock,
  // it is a small part of its slip at the start (the junction's rows, not only the state map).
  Eigen::Index last = 0;
  while (last + 1 < tr.x.cols() && tr.t[static_cast<std::size_t>(last + 1)] < s.stages.switchTime() * (1.0 - 1e-9)) ++last;
  const double k1_start = std::abs(tr.y(out.slip(slipIndex("K1")), 0));
  ASSERT_GT(k1_start, 1.0);
  EXPECT_LT(std::abs(tr.y(out.slip(slipIndex("K1")), last)), 0.05 * k1_start);
  // The grid handed on as a start is the whole shift's, uniform, from its start to its end.
  EXPECT_EQ(s.grid.U.cols(), 50);
  EXPECT_NEAR(s.grid.t_final, s.duration, 1e-12);
  EXPECT_LT((s.grid.X.col(50) - whole->finalState()).cwiseQuotient(scale).cwiseAbs().maxCoeff(), 1e-6);
}

TEST_F(StagedNineFive, EachStageReplaysToItsNodesWithFrictionNeverMotoring) {
  const ShiftSolution& s = *solution;
  EXPECT_TRUE(s.replay_message.empty()) << s.replay_message;
  EXPECT_LT(s.replay_state_error, 1e-5);
  for (std::size_t k = 0; k < s.dissipated_energy.size(); ++k) {
    EXPECT_GE(s.dissipated_energy[k], -1e-9) << k;
    EXPECT_LE(-s.replay_negative_dissipation[k], 1e-6 * std::max(s.dissipated_energy[k], 1.0)) << k;
  }
  // Every element but the ones that only lock dissipates in its own stage: B2 and K2 release
  // under load, the on-coming K1 and B1 close their slips.
  EXPECT_GT(s.dissipated_energy[static_cast<std::size_t>(slipIndex("B2"))] + s.dissipated_energy[static_cast<std::size_t>(slipIndex("K1"))], 1.0);
  // The held K3 within its capacity (the elements a stage holds: above).
  const Gearbox& box = hauler().gearbox();
  for (std::size_t l = 0; l < s.peak_reaction.size(); ++l)
    EXPECT_LE(s.peak_reaction[l], box.elements[whole->model().locked()[l]].capacity * (1.0 + 1e-6));
}

TEST_F(StagedNineFive, AStageIsOnlyAsLongAsItsShiftAlone) {
  // The first stage ends at gear 7's synchronisation; the shift 9-7 alone, ended at its
  // synchronisation (its own min T with the sync end), can be no slower to lock than the
  // stage, which also has to leave the engine and the shaft where the second stage can go on.
  ShiftSolveOptions sync;
  sync.end = ShiftEnd::Sync;
  const ShiftSolution alone = ShiftOptimizer(staged->stage(0), sync).minTime();
  ASSERT_TRUE(alone.converged()) << alone.message;
  EXPECT_LE(alone.duration, solution->stages.switchTime() * (1.0 + 1e-3));
}

}  // namespace
}  // namespace atshift
