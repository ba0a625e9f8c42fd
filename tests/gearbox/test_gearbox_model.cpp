// GearboxModel: the gearbox built once. Its matrices and gear table equal a fresh assembly's,
// each locked set is reduced and factorised once (the same object on every request, from any
// thread), and what it hands out solves exactly like a ReducedGearbox built on its own.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <set>
#include <thread>
#include <vector>

#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/gearbox/gearbox_model.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

TEST(GearboxModel, MatricesAndGearTableEqualAFreshBuild) {
  const Gearbox gearbox = loadGearbox(testing::referenceGearbox());
  const auto model = GearboxModel::make(gearbox);
  const GearboxAssembly fresh = assembleGearbox(gearbox);
  EXPECT_EQ(model->assembly().inertia, fresh.inertia);
  EXPECT_EQ(Eigen::MatrixXd(model->assembly().K), Eigen::MatrixXd(fresh.K));
  EXPECT_EQ(Eigen::MatrixXd(model->assembly().kappa), Eigen::MatrixXd(fresh.kappa));
  const GearTable table = buildGearTable(gearbox, fresh);
  ASSERT_EQ(model->gearTable().gears.size(), table.gears.size());
  for (std::size_t g = 0; g < table.gears.size(); ++g)
    EXPECT_EQ(model->gearTable().gears[g].kinematics.ratio, table.gears[g].kinematics.ratio);
  ASSERT_EQ(model->gearTable().upshifts.size(), table.upshifts.size());
  for (std::size_t k = 0; k < table.upshifts.size(); ++k) EXPECT_EQ(model->gearTable().upshifts[k].locked, table.upshifts[k].locked);
}

TEST(GearboxModel, EachLockedSetIsReducedOnceAndSolvesLikeAFreshOne) {
  const Gearbox gearbox = loadGearbox(testing::referenceGearbox());
  const auto model = GearboxModel::make(gearbox);
  EXPECT_EQ(model->reducedGearboxCount(), 0);  // made on first use, not before
  std::set<std::vector<int>> sets;
  for (const Gear& gear : gearbox.gears) sets.insert(gear.engaged);
  for (const Shift& shift : model->gearTable().upshifts) sets.insert(shift.locked);
  for (const std::vector<int>& locked : sets) {
    const ReducedGearbox& first = model->reducedGearbox(locked);
    EXPECT_EQ(&model->reducedGearbox(locked), &first) << "a second request builds it again";
    const ReducedGearbox fresh(gearbox, assembleGearbox(gearbox), locked);
    ReducedGearboxData a = first.createData(), b = fresh.createData();
    Eigen::VectorXd torques = Eigen::VectorXd::LinSpaced(first.numTorques(), -300.0, 500.0);
    first.solve(torques, a);
    fresh.solve(torques, b);
    first.computeReactionTorques(torques, a);
    fresh.computeReactionTorques(torques, b);
    EXPECT_EQ(a.body_accelerations, b.body_accelerations);
    EXPECT_EQ(a.reaction_torques, b.reaction_torques);
  }
  EXPECT_EQ(model->reducedGearboxCount(), static_cast<int>(sets.size()));
}

TEST(GearboxModel, ASetThatLocksTheGearboxThrowsAndIsNotCached) {
  const auto model = GearboxModel::make(loadGearbox(testing::referenceGearbox()));
  std::vector<int> every(model->gearbox().numElements());
  for (int e = 0; e < model->gearbox().numElements(); ++e) every[e] = e;
  EXPECT_THROW(model->reducedGearbox(every), std::invalid_argument);
  EXPECT_EQ(model->reducedGearboxCount(), 0);
}

TEST(GearboxModel, ThreadsRequestingTheSameSetsShareOneObjectPerSet) {
  const auto model = GearboxModel::make(loadGearbox(testing::referenceGearbox()));
  const std::vector<Gear>& gears = model->gearbox().gears;
  constexpr int kThreads = 4;
  std::vector<std::vector<const ReducedGearbox*>> seen(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      for (int round = 0; round < 20; ++round)
        for (const Gear& gear : gears) seen[t].push_back(&model->reducedGearbox(gear.engaged));
    });
  for (std::thread& thread : threads) thread.join();
  for (int t = 1; t < kThreads; ++t) EXPECT_EQ(seen[t], seen[0]);
  EXPECT_EQ(model->reducedGearboxCount(), static_cast<int>(gears.size()));
}

// The powertrain's dynamics take their reduced gearbox from the powertrain's model: two models
// of the same gear share it, and a copy of the powertrain shares the gearbox model.
TEST(GearboxModel, PowertrainDynamicsShareTheModelsReducedGearboxes) {
  const Powertrain powertrain = loadPowertrain(testing::referencePowertrain());
  const PowertrainDynamics a = PowertrainDynamics::inGear(powertrain, 1);
  const PowertrainDynamics b = PowertrainDynamics::inGear(powertrain, 1);
  EXPECT_EQ(&a.reducedGearbox(), &b.reducedGearbox());
  const Powertrain copy = powertrain;
  EXPECT_EQ(copy.gearbox_model, powertrain.gearbox_model);
  EXPECT_EQ(&PowertrainDynamics::inGear(copy, 1).reducedGearbox(), &a.reducedGearbox());
}

// Ownership: what is built on a powertrain keeps what it needs, so it outlives the powertrain
// object it was made from (under AddressSanitizer a dangling reference fails here).
TEST(GearboxModel, DynamicsOutliveThePowertrainTheyWereMadeFrom) {
  std::unique_ptr<PowertrainDynamics> model;
  Eigen::VectorXd x, u;
  {
    const Powertrain powertrain = loadPowertrain(testing::referencePowertrain());
    model = std::make_unique<PowertrainDynamics>(PowertrainDynamics::inGear(powertrain, 0));
    x = Eigen::VectorXd::Constant(model->nx(), 100.0);
    x[model->state().torsion()] = 0.01;
    u = Eigen::VectorXd::Constant(model->nu(), 50.0);
  }
  PowertrainDynamicsData data = model->createData();
  model->calcDiff(data, x, u);
  EXPECT_TRUE(data.values.allFinite());
  EXPECT_GT(model->powertrain().vehicle.parameters().mass, 0.0);
}

}  // namespace
}  // namespace atshift
