// The debug checks (core/debug_check.hpp): in a build with ATSHIFT_DEBUG_CHECKS (Debug, and the
// sanitizer build of scripts/test.sh) a data object used with a model that did not make it, or
// a vector of the wrong size, aborts with a message that names the contract. Without the checks
// these tests skip: the Release build compiles them out. A copy of a model is the same model:
// its data fit, and no check fires.

#include <gtest/gtest.h>

#include "atshift/core/debug_check.hpp"
#include "atshift/gearbox/synthetic_gearbox.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

struct Models {
  Powertrain powertrain = loadPowertrain(testing::referencePowertrain());
  GearTable table = powertrain.gearTable();
};

const Models& models() {
  static const Models loaded;
  return loaded;
}

TEST(DebugChecks, AreOnWhereTheBuildSaysSo) {
#ifdef ATSHIFT_DEBUG_CHECKS
  EXPECT_TRUE(debugChecksEnabled());
#else
  EXPECT_FALSE(debugChecksEnabled());
#endif
}

TEST(DebugChecks, TheDynamicsRefuseDataMadeByOtherDynamics) {
  if (!debugChecksEnabled()) GTEST_SKIP() << "built without ATSHIFT_DEBUG_CHECKS";
  const PowertrainDynamics first = PowertrainDynamics::inShift(models().powertrain, models().table.upshifts[0]);
  const PowertrainDynamics second = PowertrainDynamics::inShift(models().powertrain, models().table.upshifts[0]);
  PowertrainDynamicsData data = second.createData();
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(first.nx(), 100.0), u = Eigen::VectorXd::Zero(first.nu());
  EXPECT_DEATH(first.calc(data, x, u, TableBounds::Extend), "PowertrainDynamicsData made by another PowertrainDynamics");
}

TEST(DebugChecks, TheDynamicsRefuseVectorsOfTheWrongSize) {
  if (!debugChecksEnabled()) GTEST_SKIP() << "built without ATSHIFT_DEBUG_CHECKS";
  const PowertrainDynamics model = PowertrainDynamics::inShift(models().powertrain, models().table.upshifts[0]);
  PowertrainDynamicsData data = model.createData();
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(model.nx() - 1, 100.0), u = Eigen::VectorXd::Zero(model.nu());
  EXPECT_DEATH(model.calc(data, x, u, TableBounds::Extend), "x: nx states, u: nu controls");
  const Eigen::VectorXd good = Eigen::VectorXd::Constant(model.nx(), 100.0);
  const Eigen::VectorXd weights = Eigen::VectorXd::Zero(model.nx());
  EXPECT_DEATH(model.calcHessian(data, good, u, weights, TableBounds::Extend), "weights: one per value");
}

TEST(DebugChecks, AReducedGearboxRefusesAnotherOnesData) {
  if (!debugChecksEnabled()) GTEST_SKIP() << "built without ATSHIFT_DEBUG_CHECKS";
  const PowertrainDynamics first = PowertrainDynamics::inShift(models().powertrain, models().table.upshifts[0]);
  const PowertrainDynamics second = PowertrainDynamics::inShift(models().powertrain, models().table.upshifts[1]);
  ReducedGearboxData data = second.reducedGearbox().createData();
  const Eigen::VectorXd torques = Eigen::VectorXd::Zero(first.reducedGearbox().numTorques());
  EXPECT_DEATH(first.reducedGearbox().solve(torques, data), "ReducedGearboxData made by another ReducedGearbox");
  ReducedGearboxData own = first.reducedGearbox().createData();
  const Eigen::VectorXd short_torques = Eigen::VectorXd::Zero(first.reducedGearbox().numTorques() - 1);
  EXPECT_DEATH(first.reducedGearbox().solve(short_torques, own), "torques: one per shift element");
}

TEST(DebugChecks, AReducedGearboxRefusesAnotherGearboxsAssemblyAndABadLockedSet) {
  if (!debugChecksEnabled()) GTEST_SKIP() << "built without ATSHIFT_DEBUG_CHECKS";
  const Powertrain powertrain = loadPowertrain(testing::referencePowertrain());
  const Gearbox& box = powertrain.gearbox();
  const Gearbox other = makePlanetaryChain(3);
  EXPECT_DEATH(ReducedGearbox(box, assembleGearbox(other), box.gears[0].engaged), "the assembly is not this gearbox's");
  EXPECT_DEATH(ReducedGearbox(box, assembleGearbox(box), {0, box.numElements()}), "a locked element out of range");
  EXPECT_DEATH(ReducedGearbox(box, assembleGearbox(box), {0, 0}), "an element locked twice");
}

TEST(DebugChecks, ACopyOfAModelTakesTheOriginalsData) {
  const PowertrainDynamics model = PowertrainDynamics::inShift(models().powertrain, models().table.upshifts[0]);
  PowertrainDynamicsData data = model.createData();
  const PowertrainDynamics copy = model;  // NOLINT(performance-unnecessary-copy-initialization)
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(model.nx(), 100.0), u = Eigen::VectorXd::Zero(model.nu());
  copy.calc(data, x, u, TableBounds::Extend);
  const Eigen::VectorXd copied = data.values;
  model.calc(data, x, u, TableBounds::Extend);
  EXPECT_EQ(copied, data.values);
}

}  // namespace
}  // namespace atshift
