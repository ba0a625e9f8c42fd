// ActuatedPowertrainDynamics (docs/model.md §19): the phases of an actuated 1→2 and 4→5 of the
// reference powertrain (fill: the on-coming element open and the off-going one holding; torque
// phase: the on-coming slipping at its pressure's friction torque and the off-going holding;
// inertia phase: both slipping), with actuators attached in code. Values against the base
// dynamics evaluated by hand at the friction torques, the holding margins against the base's
// reactions, and every derivative against central differences.

#include "atshift/powertrain/actuated_powertrain_dynamics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/finite_difference.hpp"
#include "support/reference_powertrain.hpp"

namespace atshift {
namespace {

/// An actuator of capacity C(p_max, 0) = `capacity`: the docs' example pack with its piston area
/// scaled, and a friction table rising with slip.
ElementActuator actuatorOfCapacity(double capacity) {
  ElementActuator a;
  a.friction_surfaces = 12;
  a.mean_radius = 0.16;
  a.return_spring_pressure = 1.5e5;
  a.max_pressure = 1.75e6;
  a.time_constant = 0.03;
  a.fill_time = 0.08;
  a.friction_slip = {0, 5, 20, 50, 200, 800, 2000};
  a.friction_mu = {0.12, 0.123, 0.128, 0.133, 0.138, 0.141, 0.142};
  a.piston_area = capacity / (a.friction_mu[0] * 12 * 0.16 * (a.max_pressure - a.return_spring_pressure));
  return a;
}

struct PhaseCase {
  std::string label;
  std::vector<int> locked, slipping;
  std::vector<ActuatedChannel> channels;
};

class ActuatedDynamicsTest : public testing::ReferencePowertrainTest {
 protected:
  void SetUp() override {
    Gearbox box = powertrain->gearbox();
    for (ShiftElement& e : box.elements) e.actuator = actuatorOfCapacity(e.capacity);
    actuated = std::make_unique<Powertrain>(*powertrain);
    actuated->setGearbox(box);
    for (const char* pair : {"1-2", "4-5"}) {
      const std::string text(pair);
      const Shift& s = shift(text.substr(0, 1), text.substr(2, 1));
      const std::vector<int>& from = actuated->gearbox().gears[s.from].engaged;
      const int off = s.off_going[0], on = s.on_coming[0];
      // The slip signs of the slip-direction form (model.md §14), from the two gears' kinematics:
      // the on-coming element's in the start gear, the off-going element's in the target gear.
      const double sigma_on = slipSign(from, on), sigma_off = slipSign(actuated->gearbox().gears[s.to].engaged, off);
      cases.push_back({text + " fill", from, {}, {{off, ActuatedRole::Holding, 0.0}, {on, ActuatedRole::Open, 0.0}}});
      cases.push_back({text + " torque phase", from, {on},
                       {{off, ActuatedRole::Holding, 0.0}, {on, ActuatedRole::Slipping, sigma_on}}});
      cases.push_back({text + " inertia phase", s.locked, {off, on},
                       {{off, ActuatedRole::Slipping, sigma_off}, {on, ActuatedRole::Slipping, sigma_on}}});
    }
  }

  /// The sign of `element`'s slip with `locked` held and the input turning forward.
  double slipSign(const std::vector<int>& locked, int element) const {
    const PowertrainDynamics gear(*actuated, locked, {});
    const ShiftElement& e = actuated->gearbox().elements[element];
    const Eigen::VectorXd w = gear.speedMap().col(0);
    const double slip = w[e.first] - (e.second == kHousing ? 0.0 : w[e.second]);
    return slip > 0 ? 1.0 : -1.0;
  }

  ActuatedPowertrainDynamics model(const PhaseCase& c) const {
    return ActuatedPowertrainDynamics(PowertrainDynamics(*actuated, c.locked, c.slipping), c.channels);
  }

  /// A state and control inside every table, pressures anywhere in [0, p_max] (half of them
  /// near the kiss point, where the positive part bends), slips in their known directions.
  static void samplePoint(const ActuatedPowertrainDynamics& m, std::mt19937& generator, Eigen::VectorXd& x,
                          Eigen::VectorXd& u) {
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const auto in = [&](double lo, double hi) { return lo + (hi - lo) * uniform(generator); };
    const PowertrainDynamics& base = m.base();
    x.resize(m.nx());
    u.resize(m.nu());
    for (int attempt = 0;; ++attempt) {
      x[0] = in(100.0, 200.0);
      x[1] = in(0.15, 1.1) * x[0];
      for (int k = 1; k < base.state().d; ++k) x[1 + k] = in(-80.0, 120.0);
      x[base.state().torsion()] = in(-0.01, 0.04);
      x[base.state().wheelSpeed()] = in(0.5, 6.0);
      bool directions = true;
      for (int k = 0; k < m.layout().m; ++k)
        if (m.channels()[k].role == ActuatedRole::Slipping) {
          const double v = m.channels()[k].slip_sign * m.slipGradient(k).dot(x.head(base.nx()));
          directions = directions && v > 1.0 && v < 700.0;
        }
      if (directions) break;
      ASSERT_LT(attempt, 10000) << "no sample with the slips in their directions";
    }
    for (int k = 0; k < m.layout().m; ++k) {
      const ClutchActuatorModel& a = m.actuator(k);
      x[m.layout().pressure(k)] = (uniform(generator) < 0.5 ? in(0.0, a.maxPressure())
                                                            : a.returnSpringPressure() + in(-3.0, 3.0) * a.smoothingWidth()) /
                                  kPascalPerBar;
      u[m.layout().command(k)] = in(0.0, a.maxPressure()) / kPascalPerBar;
    }
    u[0] = in(0.0, 300.0);
  }

  /// Typical magnitudes of z_a = [x; p; u_f; c].
  static Eigen::VectorXd scales(const ActuatedPowertrainDynamics& m, const Eigen::VectorXd& x) {
    const PowertrainDynamics& base = m.base();
    Eigen::VectorXd s(m.nx() + m.nu());
    s[0] = 150.0;
    for (int k = 0; k < base.state().d; ++k) s[1 + k] = 100.0;
    s[base.state().torsion()] = 0.02;
    s[base.state().wheelSpeed()] = 3.0;
    for (int k = 0; k < m.layout().m; ++k) {
      const ClutchActuatorModel& a = m.actuator(k);
      const bool near_kiss = std::abs(kPascalPerBar * x[m.layout().pressure(k)] - a.returnSpringPressure()) < 5 * a.smoothingWidth();
      s[m.layout().pressure(k)] = (near_kiss ? a.smoothingWidth() : 1e6) / kPascalPerBar;
      s[m.nx() + m.layout().command(k)] = 1e6 / kPascalPerBar;
    }
    s[m.nx()] = 150.0;
    return s;
  }

  std::unique_ptr<Powertrain> actuated;
  std::vector<PhaseCase> cases;
};

constexpr int kPoints = 6;

TEST_F(ActuatedDynamicsTest, ValuesAreTheBaseDynamicsAtTheFrictionTorquesAndThePressureLag) {
  std::mt19937 generator(5);
  for (const PhaseCase& c : cases) {
    SCOPED_TRACE(c.label);
    const ActuatedPowertrainDynamics m = model(c);
    const PowertrainDynamics& base = m.base();
    ActuatedPowertrainDynamicsData data = m.createData();
    PowertrainDynamicsData by_hand = base.createData();
    for (int point = 0; point < kPoints; ++point) {
      Eigen::VectorXd x, u;
      samplePoint(m, generator, x, u);
      m.calc(data, x, u, TableBounds::Extend);
      // The base's control by hand: each slipping element's torque −sigma·mu(v)·n·r_m·A·pos(p − p_ret)
      // from its own actuator's parameters and the base's own slip output.
      Eigen::VectorXd u_base(base.nu());
      u_base[0] = u[0];
      Eigen::VectorXd zero_torques = Eigen::VectorXd::Zero(base.nu());
      base.calc(by_hand, x.head(base.nx()), zero_torques, TableBounds::Extend);
      for (std::size_t j = 0; j < base.slipping().size(); ++j) {
        const int k = m.channelOf(base.slipping()[j]);
        const ElementActuator& a = m.actuator(k).parameters();
        const double sigma = c.channels[k].slip_sign;
        const double slip = by_hand.values[base.nx() + base.outputs().slip(static_cast<int>(j))];
        const double eps = 0.01 * (a.max_pressure - a.return_spring_pressure);
        const double dp = kPascalPerBar * x[m.layout().pressure(k)] - a.return_spring_pressure;
        const double pos = 0.5 * (dp + std::sqrt(dp * dp + eps * eps));
        const double mu = m.actuator(k).friction().value(sigma * slip, TableBounds::Extend);
        u_base[1 + static_cast<long>(j)] = -sigma * mu * a.friction_surfaces * a.mean_radius * a.piston_area * pos;
        EXPECT_NEAR(data.values[m.layout().channelOutput(k, 0)], u_base[1 + static_cast<long>(j)], 1e-9 * a.max_pressure * 1e-3);
        EXPECT_NEAR(data.values[m.layout().channelOutput(k, 1)], std::abs(u_base[1 + static_cast<long>(j)]), 1e-6);
      }
      base.calc(by_hand, x.head(base.nx()), u_base, TableBounds::Extend);
      const int nx = base.nx(), mm = m.layout().m, ny = base.ny();
      for (int i = 0; i < nx; ++i) EXPECT_NEAR(data.values[i], by_hand.values[i], 1e-9 * (1 + std::abs(by_hand.values[i])));
      for (int i = 0; i < ny; ++i)
        EXPECT_NEAR(data.values[m.layout().baseOutput(i)], by_hand.values[nx + i], 1e-9 * (1 + std::abs(by_hand.values[nx + i])));
      for (int k = 0; k < mm; ++k) {
        const ClutchActuatorModel& a = m.actuator(k);
        const double p = x[m.layout().pressure(k)];
        EXPECT_DOUBLE_EQ(data.values[nx + k], (u[m.layout().command(k)] - p) / a.timeConstant());  // in bar/s
        const double c0 = a.staticCapacity(kPascalPerBar * p).value;
        if (c.channels[k].role == ActuatedRole::Holding) {
          const int l = static_cast<int>(std::find(base.locked().begin(), base.locked().end(), c.channels[k].element) -
                                         base.locked().begin());
          const double rho = by_hand.values[nx + base.outputs().reactionTorque(l)];
          EXPECT_NEAR(data.values[m.layout().channelOutput(k, 0)], c0 - rho, 1e-9 * (c0 + std::abs(rho)));
          EXPECT_NEAR(data.values[m.layout().channelOutput(k, 1)], c0 + rho, 1e-9 * (c0 + std::abs(rho)));
        } else if (c.channels[k].role == ActuatedRole::Open) {
          EXPECT_DOUBLE_EQ(data.values[m.layout().channelOutput(k, 0)], c0);
        }
      }
      (void)ny;
    }
  }
}

TEST_F(ActuatedDynamicsTest, JacobianMatchesCentralDifferences) {
  std::mt19937 generator(11);
  testing::DifferenceChecker checker("dh_a/dz_a");
  for (const PhaseCase& c : cases) {
    const ActuatedPowertrainDynamics m = model(c);
    ActuatedPowertrainDynamicsData data = m.createData(), probe = m.createData();
    const auto values = [&](const Eigen::VectorXd& z) {
      m.calc(probe, z.head(m.nx()), z.tail(m.nu()), TableBounds::Extend);
      return Eigen::VectorXd(probe.values);
    };
    for (int point = 0; point < kPoints; ++point) {
      Eigen::VectorXd x, u;
      samplePoint(m, generator, x, u);
      Eigen::VectorXd z(m.nx() + m.nu());
      z << x, u;
      m.calcDiff(data, x, u, TableBounds::Extend);
      checker.jacobian(c.label + ", point " + std::to_string(point), values, z, scales(m, x), data.jacobian);
    }
  }
  EXPECT_TRUE(checker.notVacuous());
}

TEST_F(ActuatedDynamicsTest, HessianOfWeightedSumMatchesDifferencesOfJacobian) {
  std::mt19937 generator(29);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  testing::DifferenceChecker weighted("Hessian of w'h_a, random w"), single("Hessian of each row of h_a");
  for (const PhaseCase& c : cases) {
    const ActuatedPowertrainDynamics m = model(c);
    ActuatedPowertrainDynamicsData data = m.createData(), probe = m.createData();
    Eigen::VectorXd weights(m.nh());
    const auto gradient = [&](const Eigen::VectorXd& z) {
      m.calcDiff(probe, z.head(m.nx()), z.tail(m.nu()), TableBounds::Extend);
      return Eigen::VectorXd(probe.jacobian.transpose() * weights);
    };
    for (int point = 0; point < kPoints; ++point) {
      Eigen::VectorXd x, u;
      samplePoint(m, generator, x, u);
      Eigen::VectorXd z(m.nx() + m.nu());
      z << x, u;
      const Eigen::VectorXd s = scales(m, x);
      m.calcDiff(data, x, u, TableBounds::Extend);
      const Eigen::MatrixXd jacobian = data.jacobian;
      const Eigen::VectorXd row_size = (jacobian.cwiseAbs() * s + data.values.cwiseAbs()).cwiseMax(1e-300);
      for (int i = 0; i < weights.size(); ++i) weights[i] = uniform(generator) / row_size[i];
      m.calcHessian(data, x, u, weights, TableBounds::Extend);
      EXPECT_LE((data.hessian - data.hessian.transpose()).cwiseAbs().maxCoeff(),
                1e-13 * data.hessian.cwiseAbs().maxCoeff()) << c.label;
      weighted.jacobian(c.label + ", point " + std::to_string(point), gradient, z, s, data.hessian,
                        jacobian.cwiseAbs().transpose() * weights.cwiseAbs());
      for (int row = 0; row < weights.size(); ++row) {
        weights.setZero();
        weights[row] = 1.0;
        m.calcHessian(data, x, u, weights, TableBounds::Extend);
        single.jacobian(c.label + ", point " + std::to_string(point) + ", row " + std::to_string(row), gradient, z, s,
                        data.hessian, jacobian.row(row).cwiseAbs().transpose());
      }
    }
  }
  EXPECT_TRUE(weighted.notVacuous());
  EXPECT_TRUE(single.notVacuous());
}

TEST_F(ActuatedDynamicsTest, ChannelsMustMatchThePhase) {
  const Shift& s = shift("1", "2");
  const std::vector<int>& from = actuated->gearbox().gears[s.from].engaged;
  const int off = s.off_going[0], on = s.on_coming[0];
  const auto build = [&](std::vector<int> locked, std::vector<int> slipping, std::vector<ActuatedChannel> channels) {
    ActuatedPowertrainDynamics(PowertrainDynamics(*actuated, locked, slipping), std::move(channels));
  };
  EXPECT_NO_THROW(build(from, {on}, {{on, ActuatedRole::Slipping, 1.0}}));
  EXPECT_THROW(build(from, {on}, {}), std::invalid_argument);                                // torque undefined
  EXPECT_THROW(build(from, {on}, {{on, ActuatedRole::Slipping, 0.5}}), std::invalid_argument);  // sign
  EXPECT_THROW(build(from, {on}, {{on, ActuatedRole::Holding, 0.0}}), std::invalid_argument);   // not locked
  EXPECT_THROW(build(from, {on}, {{on, ActuatedRole::Slipping, 1.0}, {off, ActuatedRole::Slipping, 1.0}}),
               std::invalid_argument);  // off-going locked here
  EXPECT_THROW(build(from, {}, {{off, ActuatedRole::Open, 0.0}}), std::invalid_argument);  // locked, not open
  EXPECT_THROW(build(from, {on}, {{on, ActuatedRole::Slipping, 1.0}, {on, ActuatedRole::Slipping, 1.0}}),
               std::invalid_argument);  // twice
  // An element without an actuator.
  EXPECT_THROW(ActuatedPowertrainDynamics(PowertrainDynamics(*powertrain, from, {on}), {{on, ActuatedRole::Slipping, 1.0}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace atshift
