// EngineModel: equations (2a), (2b), the full-load curve and their derivatives.

#include "atshift/powertrain/components/engine_model.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "atshift/numerics/units.hpp"
#include "reference_parameters.hpp"
#include "support/finite_difference.hpp"

namespace atshift {
namespace {

TEST(EngineModel, IndicatedTorqueFollowsTwoAWithTheCylinderCountErratum) {
  const EngineModel engine(testing::referenceEngine());
  // (2a) with n_cyl = 6: 6e-6 · 0.45 · 42.9e6 · u_f / (4 pi). At 300 mg: 2765.2 N·m.
  const double expected = 6.0 * 1e-6 * 0.45 * 42.9e6 * 300.0 / (4.0 * kPi);
  EXPECT_NEAR(engine.indicatedTorque(300.0), expected, 1e-9);
  EXPECT_NEAR(expected, 2765.2, 0.1);
  // The erratum: the paper's 6e-6 is n_cyl times 1e-6; a four-cylinder engine gives 4/6.
  EngineParameters four = testing::referenceEngine();
  four.cylinders = 4;
  EXPECT_NEAR(EngineModel(four).indicatedTorque(300.0), expected * 4.0 / 6.0, 1e-9);
  EXPECT_NEAR(engine.fuelForIndicatedTorque(engine.indicatedTorque(123.0)), 123.0, 1e-12);
}

TEST(EngineModel, FrictionFollowsTwoB) {
  const EngineModel engine(testing::referenceEngine());
  const double w = 150.0;
  EXPECT_DOUBLE_EQ(engine.frictionTorque(w).value, 1e-3 * w * w + 0.15 * w + 90.0);
}

TEST(EngineModel, FullLoadCurveIsTheTableOverRpm) {
  const EngineModel engine(testing::referenceEngine());
  EXPECT_NEAR(engine.maxNetTorque(1000.0 * kRpmToRadPerSecond).value, 2525.0, 1e-9);
  EXPECT_NEAR(engine.maxNetTorque(2100.0 * kRpmToRadPerSecond).value, 1250.0, 1e-9);
  EXPECT_NEAR(engine.speedMin(), 600.0 * kRpmToRadPerSecond, 1e-12);
  EXPECT_NEAR(engine.speedMax(), 2100.0 * kRpmToRadPerSecond, 1e-12);
  EXPECT_TRUE(engine.speedInRange(1500.0 * kRpmToRadPerSecond));
  EXPECT_FALSE(engine.speedInRange(599.0 * kRpmToRadPerSecond));
  // Outside the table: an error in simulation, the extended cubic for the optimiser.
  EXPECT_THROW(engine.maxNetTorque(2300.0 * kRpmToRadPerSecond), std::domain_error);
  EXPECT_NO_THROW(engine.maxNetTorque(2300.0 * kRpmToRadPerSecond, TableBounds::Extend));
}

TEST(EngineModel, DerivativesMatchCentralDifferences) {
  const EngineModel engine(testing::referenceEngine());
  testing::DifferenceChecker checker("engine derivatives");
  for (double rpm = 520.0; rpm < 2200.0; rpm += 61.7) {
    const double w = rpm * kRpmToRadPerSecond;
    const std::string at = std::to_string(rpm) + " rpm";
    // Friction (2b).
    const Derivatives1D fr = engine.frictionTorque(w);
    checker.derivative(at + ", friction'", [&](double v) { return engine.frictionTorque(v).value; }, w, w, fr.first);
    checker.derivative(at + ", friction''", [&](double v) { return engine.frictionTorque(v).first; }, w, w, fr.second);
    // Full-load curve, chain rule rpm -> rad/s.
    const Derivatives1D full = engine.maxNetTorque(w);
    checker.derivative(at + ", full load'", [&](double v) { return engine.maxNetTorque(v).value; }, w, w, full.first);
    checker.derivative(at + ", full load''", [&](double v) { return engine.maxNetTorque(v).first; }, w, w, full.second);
    // Net torque and full-load margin in (w_e, u_f).
    for (double u_f : {0.0, 120.0, 300.0}) {
      const Eigen::Vector2d x(w, u_f), scales(w, 150.0);
      for (int which = 0; which < 2; ++which) {
        const auto eval = [&](const Eigen::Vector2d& v) {
          return which == 0 ? engine.netTorque(v(0), v(1)) : engine.fullLoadMargin(v(0), v(1));
        };
        const Derivatives<2> d = eval(x);
        const std::string label = at + ", u_f " + std::to_string(u_f) + (which == 0 ? ", net torque" : ", margin");
        checker.gradient<2>(label, [&](const Eigen::Vector2d& v) { return eval(v).value; }, x, scales, d.gradient);
        checker.jacobianOf<2>(label + " Hessian", [&](const Eigen::Vector2d& v) { return Eigen::Vector2d(eval(v).gradient); },
                              x, scales, d.hessian);
      }
    }
  }
  EXPECT_TRUE(checker.notVacuous());
}

TEST(EngineModel, RejectsParametersBuiltInCodeOutsideTheLimits) {
  EngineParameters p = testing::referenceEngine();
  p.indicated_efficiency = 1.2;
  EXPECT_THROW(EngineModel{p}, std::invalid_argument);
  p = testing::referenceEngine();
  p.speed_min_rpm = 400;  // the full-load table starts at 500 rpm
  EXPECT_THROW(EngineModel{p}, std::invalid_argument);
  p = testing::referenceEngine();
  p.cylinders = 0;
  EXPECT_THROW(EngineModel{p}, std::invalid_argument);
}

}  // namespace
}  // namespace atshift
