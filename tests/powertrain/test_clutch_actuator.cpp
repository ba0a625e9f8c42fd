// ClutchActuatorModel (docs/model.md §19): the smooth positive part against its closed-form
// bounds, the capacity against C = mu·n·r_m·A·pos(p − p_ret) evaluated by hand, every derivative
// against central differences, the inverse of the static capacity, and the validation of
// parameters built in code.

#include "atshift/powertrain/components/clutch_actuator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "support/finite_difference.hpp"

namespace atshift {
namespace {

/// The example of docs/formats.md §2.4: C(p_max, 0) = 0.14·12·0.16·0.0186·1.6e6 ≈ 8000 N·m, with a
/// friction table that rises with slip (the anti-shudder slope of ATF linings).
ElementActuator exampleActuator() {
  ElementActuator a;
  a.piston_area = 0.0186;
  a.friction_surfaces = 12;
  a.mean_radius = 0.16;
  a.return_spring_pressure = 1.5e5;
  a.max_pressure = 1.75e6;
  a.time_constant = 0.03;
  a.fill_time = 0.08;
  a.friction_slip = {0, 5, 20, 50, 200, 800};
  a.friction_mu = {0.14, 0.142, 0.146, 0.150, 0.155, 0.158};
  return a;
}

TEST(ClutchActuator, ElementCapacityIsTheStaticCapacityAtMaxPressure) {
  const ElementActuator a = exampleActuator();
  const double by_hand = 0.14 * 12 * 0.16 * 0.0186 * (1.75e6 - 1.5e5);
  EXPECT_NEAR(a.staticCapacityAtMaxPressure(), by_hand, 1e-9 * by_hand);
  EXPECT_NEAR(by_hand, 7999.5, 0.1);
  const ClutchActuatorModel model(a, "K3.actuator");
  // The smooth part exceeds the exact one by ε²/(4Δ) at p_max: 2.5e-5 of it for ε = 1 % of Δ.
  const double delta = a.max_pressure - a.return_spring_pressure, eps = 0.01 * delta;
  EXPECT_DOUBLE_EQ(model.smoothingWidth(), eps);
  const double smooth = model.staticCapacity(a.max_pressure).value;
  EXPECT_NEAR(smooth, by_hand * (0.5 * (1.0 + std::sqrt(1.0 + 1e-4))), 1e-9 * by_hand);
  EXPECT_GT(smooth, by_hand);
  EXPECT_LT(smooth - by_hand, 3e-5 * by_hand);
}

TEST(ClutchActuator, PositivePartIsWithinItsWidthOfTheExactOneAndConvex) {
  const ClutchActuatorModel model(exampleActuator(), "a");
  const double p_ret = model.returnSpringPressure(), eps = model.smoothingWidth();
  EXPECT_NEAR(model.contactPressure(p_ret).value, 0.5 * eps, 1e-9 * eps);
  EXPECT_NEAR(model.contactPressure(p_ret).first, 0.5, 1e-15);
  for (double p = 0.0; p <= model.maxPressure(); p += 7.3e3) {
    const Derivatives1D pos = model.contactPressure(p);
    const double exact = std::max(0.0, p - p_ret), x = p - p_ret;
    EXPECT_GE(pos.value, exact) << p;
    EXPECT_LE(pos.value - exact, 0.5 * eps * (1 + 1e-12)) << p;
    // Far from the kiss point the excess is ε²/(4|x|) to leading order.
    if (std::abs(x) > 10 * eps) {
      EXPECT_NEAR(pos.value - exact, eps * eps / (4 * std::abs(x)), 0.02 * eps * eps / (4 * std::abs(x))) << p;
    }
    EXPECT_GT(pos.second, 0.0);
    EXPECT_GE(pos.first, 0.0);
    EXPECT_LE(pos.first, 1.0);
  }
  // Vented, the pack drags with ε²/(4 p_ret) of contact pressure: 0.027 % of its capacity here.
  const double vented = model.staticCapacity(0.0).value / model.staticCapacity(model.maxPressure()).value;
  EXPECT_NEAR(vented, eps * eps / (4 * p_ret) / (model.maxPressure() - p_ret), 1e-6);
  EXPECT_LT(vented, 3e-4);
}

TEST(ClutchActuator, CapacityIsFrictionTimesGainTimesContactPressure) {
  const ClutchActuatorModel model(exampleActuator(), "a");
  const double k = 12 * 0.16 * 0.0186;
  for (double v : {0.0, 5.0, 20.0, 50.0, 200.0, 800.0}) {
    // At a knot the spline is the table's value.
    const double mu = model.frictionCoefficient(v).value;
    const auto& table = model.parameters();
    const auto at = std::find(table.friction_slip.begin(), table.friction_slip.end(), v) - table.friction_slip.begin();
    EXPECT_NEAR(mu, table.friction_mu[static_cast<std::size_t>(at)], 1e-15);
    for (double p : {1.0e5, 1.5e5, 9.0e5, 1.75e6})
      EXPECT_NEAR(model.capacity(p, v).value, mu * k * model.contactPressure(p).value, 1e-12 * k * 2e6);
  }
  // Outside the table: an error in simulation, the end cubic for the optimiser.
  EXPECT_THROW(model.capacity(1e6, 900.0), std::domain_error);
  EXPECT_THROW(model.capacity(1e6, -1.0), std::domain_error);
  EXPECT_NO_THROW(model.capacity(1e6, -1.0, TableBounds::Extend));
  EXPECT_DOUBLE_EQ(model.maxSlipSpeed(), 800.0);
}

TEST(ClutchActuator, DerivativesMatchCentralDifferences) {
  const ClutchActuatorModel model(exampleActuator(), "a");
  testing::DifferenceChecker checker("actuator derivatives");
  const double eps = model.smoothingWidth();
  for (double p : {0.0, 1.2e5, 1.45e5, 1.5e5 - 0.3 * eps, 1.5e5 + 0.7 * eps, 3.0e5, 1.1e6, 1.75e6}) {
    const std::string at = "p " + std::to_string(p);
    // Near the kiss point the scale is the width, elsewhere the pressure range.
    const double scale = std::abs(p - model.returnSpringPressure()) < 5 * eps ? eps : 1e6;
    const Derivatives1D pos = model.contactPressure(p);
    checker.derivative(at + ", pos'", [&](double q) { return model.contactPressure(q).value; }, p, scale, pos.first);
    checker.derivative(at + ", pos''", [&](double q) { return model.contactPressure(q).first; }, p, scale, pos.second);
    const Derivatives1D c0 = model.staticCapacity(p);
    checker.derivative(at + ", C(p,0)'", [&](double q) { return model.staticCapacity(q).value; }, p, scale, c0.first);
    for (double v : {0.5, 3.0, 12.0, 35.0, 120.0, 610.0}) {
      const Eigen::Vector2d x(p, v), scales(scale, std::max(v, 5.0));
      const Derivatives<2> c = model.capacity(p, v);
      const std::string label = at + ", v " + std::to_string(v);
      checker.gradient<2>(label + ", C", [&](const Eigen::Vector2d& y) { return model.capacity(y(0), y(1)).value; }, x,
                          scales, c.gradient);
      checker.jacobianOf<2>(label + ", C Hessian",
                            [&](const Eigen::Vector2d& y) { return Eigen::Vector2d(model.capacity(y(0), y(1)).gradient); },
                            x, scales, c.hessian);
    }
  }
  EXPECT_TRUE(checker.notVacuous());
}

TEST(ClutchActuator, PressureForStaticCapacityInvertsIt) {
  const ClutchActuatorModel model(exampleActuator(), "a");
  for (double torque : {1.0, 20.0, 500.0, 4000.0, 7999.0}) {
    const double p = model.pressureForStaticCapacity(torque);
    EXPECT_NEAR(model.staticCapacity(p).value, torque, 1e-9 * torque) << torque;
  }
  EXPECT_THROW(model.pressureForStaticCapacity(0.0), std::invalid_argument);
}

TEST(ClutchActuator, PressureFollowsItsCommandWithTheTimeConstant) {
  const ClutchActuatorModel model(exampleActuator(), "a");
  EXPECT_DOUBLE_EQ(model.pressureRate(2.0e5, 8.0e5), (8.0e5 - 2.0e5) / 0.03);
  EXPECT_DOUBLE_EQ(model.pressureRate(8.0e5, 8.0e5), 0.0);
  EXPECT_DOUBLE_EQ(model.fillTime(), 0.08);
}

TEST(ClutchActuator, WidthFractionScalesTheSmoothing) {
  const ClutchActuatorModel half(exampleActuator(), "a", 0.005);
  EXPECT_DOUBLE_EQ(half.smoothingWidth(), 0.005 * 1.6e6);
  EXPECT_THROW(ClutchActuatorModel(exampleActuator(), "a", 0.0), std::invalid_argument);
  EXPECT_THROW(ClutchActuatorModel(exampleActuator(), "a", 1.5), std::invalid_argument);
}

/// The message of the invalid_argument that building `a` throws, or "" when it builds.
std::string rejection(const ElementActuator& a) {
  try {
    ClutchActuatorModel model(a, "shift_elements.K3.actuator");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ClutchActuator, RejectsParametersBuiltInCodeNamingTheKey) {
  ElementActuator a = exampleActuator();
  EXPECT_EQ(rejection(a), "");
  a.max_pressure = 1.0e5;  // below p_ret
  EXPECT_NE(rejection(a).find("shift_elements.K3.actuator.max_pressure: the maximum pressure 100000 Pa must exceed"),
            std::string::npos) << rejection(a);
  a = exampleActuator();
  a.friction_slip.front() = 1.0;
  EXPECT_NE(rejection(a).find("K3.actuator.friction.slip_rad_s: the table must start at slip 0"), std::string::npos)
      << rejection(a);
  a = exampleActuator();
  a.friction_mu[2] = 1.2;
  EXPECT_NE(rejection(a).find("K3.actuator.friction.mu"), std::string::npos) << rejection(a);
  a = exampleActuator();
  a.friction_slip[3] = a.friction_slip[2];
  EXPECT_NE(rejection(a).find("friction.slip_rad_s"), std::string::npos) << rejection(a);
  a = exampleActuator();
  a.friction_surfaces = 0;
  EXPECT_NE(rejection(a).find("K3.actuator.friction_surfaces"), std::string::npos) << rejection(a);
  a = exampleActuator();
  a.time_constant = 0.0;
  EXPECT_NE(rejection(a).find("K3.actuator.time_constant"), std::string::npos) << rejection(a);
  a = exampleActuator();
  a.piston_area = std::nan("");
  EXPECT_NE(rejection(a).find("K3.actuator.piston_area"), std::string::npos) << rejection(a);
  a = exampleActuator();
  a.return_spring_pressure = 1.5;  // bar written for Pa is fine by range; kPa for MPa is not
  a.max_pressure = 1.75e9;
  EXPECT_NE(rejection(a).find("max_pressure"), std::string::npos) << rejection(a);
}

}  // namespace
}  // namespace atshift
