// TorqueConverterModel: equations (4), (5) with the erratum, and their derivatives.

#include "atshift/powertrain/components/torque_converter.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "atshift/numerics/units.hpp"
#include "reference_parameters.hpp"
#include "support/finite_difference.hpp"

namespace atshift {
namespace {

TEST(TorqueConverter, PumpTorqueFollowsFourWithEngineSpeedInRpm) {
  const TorqueConverterModel tc(testing::referenceConverter());
  // At 1000 rpm the pump torque is the MP1000 table itself; at 2000 rpm four times it.
  const double w1000 = 1000.0 * kRpmToRadPerSecond;
  EXPECT_NEAR(tc.pumpTorque(w1000, 0.5 * w1000).value, 900.0, 1e-9);   // table at phi = 0.5
  EXPECT_NEAR(tc.pumpTorque(2.0 * w1000, 0.0).value, 4.0 * 900.0, 1e-9);  // stall, phi = 0
  EXPECT_NEAR(tc.turbineTorque(w1000, 0.0).value, 2.1 * 900.0, 1e-9);  // stall torque ratio
}

TEST(TorqueConverter, TurbineTorqueScalesWithSpeedSquaredTheErratumOnFive) {
  // The paper's (5) prints T_t = MP1000(phi)·xi(phi), without the speed factor. Corrected,
  // T_t = xi(phi)·T_p: at fixed phi it scales with w_e², and T_t/T_p = xi(phi).
  const TorqueConverterModel tc(testing::referenceConverter());
  const double phi = 0.37;
  const double w = 900.0 * kRpmToRadPerSecond;
  const double t1 = tc.turbineTorque(w, phi * w).value;
  const double t2 = tc.turbineTorque(2.0 * w, 2.0 * phi * w).value;
  const double t3 = tc.turbineTorque(3.0 * w, 3.0 * phi * w).value;
  EXPECT_NEAR(t2 / t1, 4.0, 1e-12);
  EXPECT_NEAR(t3 / t1, 9.0, 1e-12);
  EXPECT_NEAR(t1 / tc.pumpTorque(w, phi * w).value, tc.torqueRatio().value(phi), 1e-12);
  // And it is not the paper's printed form, which would not depend on speed at all.
  EXPECT_GT(std::abs(t1 - tc.mp1000().value(phi) * tc.torqueRatio().value(phi)), 1.0);
}

TEST(TorqueConverter, DerivativesMatchCentralDifferences) {
  const TorqueConverterModel tc(testing::referenceConverter());
  testing::DifferenceChecker checker("converter derivatives");
  for (double rpm : {650.0, 1000.0, 1450.0, 2050.0}) {
    const double w_e = rpm * kRpmToRadPerSecond;
    for (double phi = 0.013; phi < 1.29; phi += 0.0571) {
      const Eigen::Vector2d x(w_e, phi * w_e), scales(w_e, w_e);
      for (int which = 0; which < 2; ++which) {
        const auto eval = [&](const Eigen::Vector2d& v) {
          return which == 0 ? tc.pumpTorque(v(0), v(1)) : tc.turbineTorque(v(0), v(1));
        };
        const Derivatives<2> d = eval(x);
        const std::string label = std::string(which ? "T_t" : "T_p") + " at " + std::to_string(rpm) + " rpm, phi " +
                                  std::to_string(phi);
        checker.gradient<2>(label, [&](const Eigen::Vector2d& v) { return eval(v).value; }, x, scales, d.gradient);
        checker.jacobianOf<2>(label + " Hessian", [&](const Eigen::Vector2d& v) { return Eigen::Vector2d(eval(v).gradient); },
                              x, scales, d.hessian);
        EXPECT_NEAR(d.hessian(0, 1), d.hessian(1, 0), 1e-14);
      }
    }
  }
  EXPECT_TRUE(checker.notVacuous());
}

TEST(TorqueConverter, TurbineTableProductDerivativesMatchCentralDifferences) {
  const TorqueConverterModel tc(testing::referenceConverter());
  testing::DifferenceChecker checker("MP1000·xi derivatives");
  for (double phi = 0.011; phi < 1.29; phi += 0.0437) {
    const Derivatives1D n = tc.turbineTorqueAt1000(phi);
    const std::string at = "phi " + std::to_string(phi);
    checker.derivative(at + ", first", [&](double p) { return tc.turbineTorqueAt1000(p).value; }, phi, 1.0, n.first);
    checker.derivative(at + ", second", [&](double p) { return tc.turbineTorqueAt1000(p).first; }, phi, 1.0, n.second);
  }
  EXPECT_TRUE(checker.notVacuous());
}

TEST(TorqueConverter, OutOfTableAndStandingEngineAreErrorsInSimulation) {
  const TorqueConverterModel tc(testing::referenceConverter());
  const double w = 1000.0 * kRpmToRadPerSecond;
  EXPECT_DOUBLE_EQ(tc.phiMin(), 0.0);
  EXPECT_NEAR(tc.phiMax(), 1.3, 1e-12);
  EXPECT_THROW(tc.pumpTorque(w, 1.4 * w), std::domain_error);
  EXPECT_THROW(tc.turbineTorque(w, -0.1 * w), std::domain_error);
  EXPECT_THROW(tc.pumpTorque(0.0, 10.0), std::domain_error);
  EXPECT_NO_THROW(tc.pumpTorque(w, 1.4 * w, TableBounds::Extend));
  try {
    tc.turbineTorque(w, 1.5 * w);
    FAIL();
  } catch (const std::domain_error& e) {
    EXPECT_NE(std::string(e.what()).find("torque_converter"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace atshift
