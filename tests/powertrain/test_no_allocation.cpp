// "Evaluation allocates nothing": every component evaluation runs with a counting global
// operator new and malloc and must not call either (stronger than Eigen's malloc guard, which sees only
// Eigen's own allocations in this translation unit: this catches std::vector, std::string,
// std::function and Eigen alike, in the library too.)

#include <gtest/gtest.h>


#include "atshift/numerics/cubic_spline.hpp"
#include "atshift/powertrain/components/engine_model.hpp"
#include "atshift/powertrain/components/torque_converter.hpp"
#include "atshift/numerics/units.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"
#include "reference_parameters.hpp"
#include "support/allocation_counter.hpp"
#include "support/test_paths.hpp"


namespace atshift {
namespace {

TEST(NoAllocation, ComponentEvaluationsDoNotAllocate) {
  const EngineModel engine(testing::referenceEngine());
  const TorqueConverterModel tc(testing::referenceConverter());
  const DrivelineModel shaft(testing::referenceDriveline());
  const VehicleModel car(testing::referenceVehicle());
  const CubicSpline& curve = tc.mp1000();
  double sink = 0.0;

  const long before = testing::heapAllocations();
  for (int k = 0; k < 100; ++k) {
    const double w_e = (900.0 + k) * kRpmToRadPerSecond;
    sink += curve.evaluate(0.01 * k).value + curve.evaluateUnchecked(1.5).second;
    sink += engine.frictionTorque(w_e).first + engine.netTorque(w_e, 100.0).hessian(0, 0);
    sink += engine.maxNetTorque(w_e).second + engine.fullLoadMargin(w_e, 200.0).value;
    sink += tc.pumpTorque(w_e, 0.4 * w_e).hessian(0, 1) + tc.turbineTorque(w_e, 0.6 * w_e).gradient(1);
    sink += tc.turbineTorque(w_e, 1.4 * w_e, TableBounds::Extend).value;
    sink += shaft.wheelTorqueDerivatives(1e-3, 40.0, 2.0).gradient(0);
    sink += car.roadLoadTorque(2.0, 0.05).first + car.wheelAcceleration(2e4, 2.0).hessian(1, 1);
    sink += shaft.torsionRateDerivatives(40.0, 2.0).gradient(0) + shaft.finalDriveTorque(3e4);
    sink += car.roadLoadRate(2e4, 2.0, 0.05).hessian(1, 1) + car.accelerationFromTorques(3e4, 1e4);
  }
  const long after = testing::heapAllocations();
  EXPECT_EQ(after - before, 0) << "component evaluations allocated " << (after - before) << " times";
  EXPECT_TRUE(std::isfinite(sink));

  // The counter does see allocations (the test would be vacuous otherwise).
  const long probe = testing::heapAllocations();
  auto* p = new std::vector<double>(10);
  EXPECT_GT(testing::heapAllocations(), probe);
  delete p;
}

TEST(NoAllocation, DynamicsAndReducedGearboxSolvesDoNotAllocate) {
  const Powertrain powertrain = loadPowertrain(testing::referencePowertrain());
  const GearTable& table = powertrain.gearTable();
  for (const Shift& shift : table.upshifts) {
    const PowertrainDynamics model = PowertrainDynamics::inShift(powertrain, shift);
    PowertrainDynamicsData data = model.createData();
    ReducedGearboxData reduced_data = model.reducedGearbox().createData();
    Eigen::VectorXd x = Eigen::VectorXd::Constant(model.nx(), 100.0);
    x[0] = 150.0;
    x[1] = 120.0;
    x[model.state().torsion()] = 0.01;
    x[model.state().wheelSpeed()] = 2.0;
    Eigen::VectorXd u = Eigen::VectorXd::Constant(model.nu(), 200.0);
    const Eigen::VectorXd weights = Eigen::VectorXd::Ones(model.nx() + model.ny());
    const Eigen::VectorXd torques = Eigen::VectorXd::Ones(model.reducedGearbox().numTorques());
    const long before = testing::heapAllocations();
    for (int k = 0; k < 10; ++k) {
      x[0] += 0.1;
      model.calc(data, x, u);
      model.calcDiff(data, x, u, TableBounds::Extend);
      model.calcHessian(data, x, u, weights);
      model.reducedGearbox().solve(torques, reduced_data);
      model.reducedGearbox().computeReactionTorques(torques, reduced_data);
    }
    EXPECT_EQ(testing::heapAllocations() - before, 0) << "dynamics of shift " << shift.from << "-" << shift.to;
  }
}

TEST(NoAllocation, ReducedGearboxSolvesDoNotAllocateWithEitherMethod) {
  const Powertrain powertrain = loadPowertrain(testing::referencePowertrain());
  const Gearbox& gearbox = powertrain.gearbox();
  const GearboxAssembly assembly = assembleGearbox(gearbox);
  for (KktSolveMethod method : {KktSolveMethod::SparseLdl, KktSolveMethod::DenseMap}) {
    for (const Gear& gear : gearbox.gears) {
      const ReducedGearbox reduced(gearbox, assembly, gear.engaged, method);
      ReducedGearboxData data = reduced.createData();
      Eigen::VectorXd torques = Eigen::VectorXd::Ones(reduced.numTorques());
      const long before = testing::heapAllocations();
      for (int k = 0; k < 10; ++k) {
        torques[0] += 1.0;
        reduced.solve(torques, data);
        reduced.computeReactionTorques(torques, data);
      }
      EXPECT_EQ(testing::heapAllocations() - before, 0) << toString(method) << ", gear " << gear.name;
    }
  }
}

}  // namespace
}  // namespace atshift
