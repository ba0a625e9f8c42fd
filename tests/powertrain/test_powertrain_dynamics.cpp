// The powertrain's dynamics (PowertrainDynamics): exact Jacobians and Hessians of f and of
// every output against per-entry-scaled central differences (support/finite_difference.hpp),
// on every gearbox file (with the reference powertrain's engine, converter, driveline and
// vehicle), in every gear and every upshift's inertia phase; the outputs against their
// definitions and the energy balance.
#include <gtest/gtest.h>

#include <random>

#include "powertrain_dynamics_cases.hpp"
#include "support/finite_difference.hpp"

namespace atshift {
namespace {

using PowertrainDynamicsTest = testing::PowertrainDynamicsCases;

constexpr int kPointsPerCase = 4;

TEST_P(PowertrainDynamicsTest, JacobianMatchesCentralDifferences) {
  std::mt19937 generator(17);
  testing::DifferenceChecker checker("d[f; y]/d[x; u]");
  for (const testing::DynamicsCase& c : cases) {
    const PowertrainDynamics model(*powertrain, c.locked, c.slipping);
    PowertrainDynamicsData data = model.createData(), probe = model.createData();
    const auto values = [&](const Eigen::VectorXd& z) {
      model.calc(probe, z.head(model.nx()), z.tail(model.nu()));
      return Eigen::VectorXd(probe.values);
    };
    for (int point = 0; point < kPointsPerCase; ++point) {
      Eigen::VectorXd x, u;
      samplePoint(model, generator, x, u);
      model.calcDiff(data, x, u);
      Eigen::VectorXd z(model.nz());
      z << x, u;
      EXPECT_EQ(data.values, values(z)) << c.label;  // calcDiff's values are calc's
      checker.jacobian(c.label + ", point " + std::to_string(point), values, z, typicalScales(model), data.jacobian);
    }
  }
  EXPECT_TRUE(checker.notVacuous());
}

// The Hessian of w'[f; y], as the Jacobian of the exact gradient J'w: with random weights on
// every row at once (the weighted accumulation), and with each row alone (w = e_r), so that a
// small row's curvature (the road load's, of order 1e-8 against a pump torque's 1e-1) is
// judged on its own scale and not under a large row's.
TEST_P(PowertrainDynamicsTest, HessianOfWeightedSumMatchesDifferencesOfJacobian) {
  std::mt19937 generator(23);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  testing::DifferenceChecker weighted("Hessian of w'[f; y], random w"), single("Hessian of each row of [f; y]");
  for (const testing::DynamicsCase& c : cases) {
    const PowertrainDynamics model(*powertrain, c.locked, c.slipping);
    PowertrainDynamicsData data = model.createData(), probe = model.createData();
    Eigen::VectorXd weights(model.nx() + model.ny());
    const auto gradient = [&](const Eigen::VectorXd& z) {
      model.calcDiff(probe, z.head(model.nx()), z.tail(model.nu()));
      return Eigen::VectorXd(probe.jacobian.transpose() * weights);
    };
    const Eigen::VectorXd scales = typicalScales(model);
    for (int point = 0; point < kPointsPerCase; ++point) {
      Eigen::VectorXd x, u;
      samplePoint(model, generator, x, u);
      Eigen::VectorXd z(model.nz());
      z << x, u;
      // Weights of order 1 over each row's size (its terms J_rj·s_j), as in a scaled NLP: no
      // row buries the others.
      model.calcDiff(data, x, u);
      const Eigen::MatrixXd jacobian = data.jacobian;
      const Eigen::VectorXd row_size =
          (jacobian.cwiseAbs() * scales + data.values.cwiseAbs()).cwiseMax(1e-300);
      for (int i = 0; i < weights.size(); ++i) weights[i] = uniform(generator) / row_size[i];
      model.calcHessian(data, x, u, weights);
      EXPECT_LE((data.hessian - data.hessian.transpose()).cwiseAbs().maxCoeff(),
                1e-14 * data.hessian.cwiseAbs().maxCoeff()) << c.label;
      // The gradient J'w is a sum of terms w_r·J_rj: its rounding is of their size.
      weighted.jacobian(c.label + ", point " + std::to_string(point), gradient, z, scales, data.hessian,
                        jacobian.cwiseAbs().transpose() * weights.cwiseAbs());
      for (int row = 0; row < weights.size(); ++row) {
        weights.setZero();
        weights[row] = 1.0;
        model.calcHessian(data, x, u, weights);
        single.jacobian(c.label + ", point " + std::to_string(point) + ", row " + std::to_string(row), gradient, z,
                        scales, data.hessian, jacobian.row(row).cwiseAbs().transpose());
      }
    }
  }
  EXPECT_TRUE(weighted.notVacuous());
  EXPECT_TRUE(single.notVacuous());
}

TEST_P(PowertrainDynamicsTest, OutputsAreConsistentWithDynamics) {
  // a equals dw_w/dt, body speeds keep the locked set's constraints, T_t = xi·T_p.
  std::mt19937 generator(29);
  for (const testing::DynamicsCase& c : cases) {
    SCOPED_TRACE(c.label);
    const PowertrainDynamics model(*powertrain, c.locked, c.slipping);
    PowertrainDynamicsData data = model.createData();
    Eigen::VectorXd x, u;
    samplePoint(model, generator, x, u);
    model.calc(data, x, u);
    const int nx = model.nx();
    const OutputLayout& y = model.outputs();
    EXPECT_DOUBLE_EQ(data.values[nx + y.acceleration()], data.values[model.state().wheelSpeed()]);
    const Eigen::VectorXd w = data.values.segment(nx + y.bodySpeed(0), y.n);
    const GearboxAssembly assembly = assembleGearbox(powertrain->gearbox());
    EXPECT_LE((assembly.K.transpose() * w).cwiseAbs().maxCoeff(), 1e-10 * w.cwiseAbs().maxCoeff());
    EXPECT_DOUBLE_EQ(w[powertrain->gearbox().input], x[1]);
    const double phi = x[1] / x[0];
    EXPECT_NEAR(data.values[nx + y.turbineTorque()],
                powertrain->torque_converter.torqueRatio().value(phi) * data.values[nx + y.pumpTorque()], 1e-9);
  }
}

// The friction outputs from their definitions and f against the energy balance, with every
// power computed from the component models and the element table, not from the dynamics:
//   slip_k = w_first − w_second (w_first for a brake),  P_k = −tau_k·slip_k,
//   dE/dt = (T_i − T_fr)·w_e − T_p·w_e + T_t·w_t + Σ tau_k·slip_k − c·(w_out/gamma − w_w)² − T_load·w_w
// with E = ½(J_e + J_p)w_e² + ½ΣJ_i w_i² + ½k·x_flex² + ½(m r² + J_w)w_w² (locked elements do
// no work: they do not slip).
TEST_P(PowertrainDynamicsTest, FrictionOutputsAndEnergyBalanceFromFirstPrinciples) {
  std::mt19937 generator(31);
  const Powertrain& pt = *powertrain;
  const Gearbox& box = pt.gearbox();
  const double Je = pt.engine.inertia() + pt.torque_converter.pumpInertia();
  const double k = pt.driveline.stiffness(), c_d = pt.driveline.damping(), gamma = pt.driveline.finalDrive();
  const double M = pt.vehicle.effectiveInertia();
  int slipping_checked = 0;
  for (const testing::DynamicsCase& c : cases) {
    SCOPED_TRACE(c.label);
    const PowertrainDynamics model(pt, c.locked, c.slipping);
    PowertrainDynamicsData data = model.createData(), probe = model.createData();
    const int nx = model.nx();
    const OutputLayout& y = model.outputs();
    for (int point = 0; point < kPointsPerCase; ++point) {
      Eigen::VectorXd x, u;
      samplePoint(model, generator, x, u);
      model.calc(data, x, u);
      const Eigen::VectorXd f = data.values.head(nx);
      const Eigen::VectorXd w = data.values.segment(nx + y.bodySpeed(0), y.n);
      // Body speeds are linear in x: their rate along f is exact from two evaluations (the
      // tables are extended: the points x ± 1e-3·f may leave them, the speeds do not use them).
      model.calc(probe, x + 1e-3 * f, u, TableBounds::Extend);
      const Eigen::VectorXd w_plus = probe.values.segment(nx + y.bodySpeed(0), y.n);
      model.calc(probe, x - 1e-3 * f, u, TableBounds::Extend);
      const Eigen::VectorXd w_rate = 0.5e3 * (w_plus - probe.values.segment(nx + y.bodySpeed(0), y.n));
      for (int l = 0; l < static_cast<int>(c.locked.size()); ++l) {
        const ShiftElement& e = box.elements[c.locked[l]];
        const double locked_slip = w[e.first] - (e.second == kHousing ? 0.0 : w[e.second]);
        EXPECT_LE(std::abs(locked_slip), 1e-12 * w.cwiseAbs().maxCoeff()) << e.name << " is locked";
      }
      double element_power = 0.0, scale = 0.0;
      for (int j = 0; j < static_cast<int>(c.slipping.size()); ++j) {
        const ShiftElement& e = box.elements[c.slipping[j]];
        const double slip = w[e.first] - (e.second == kHousing ? 0.0 : w[e.second]);
        const double tau = u[model.state().elementTorque(j)];
        EXPECT_NEAR(data.values[nx + y.slip(j)], slip, 1e-12 * w.cwiseAbs().maxCoeff()) << e.name;
        EXPECT_NEAR(data.values[nx + y.dissipatedPower(j)], -tau * slip, 1e-12 * std::abs(tau) * w.cwiseAbs().maxCoeff())
            << e.name;
        element_power += tau * slip;
        scale += std::abs(tau * slip);
        ++slipping_checked;
      }
      const double we = x[0], wt = x[1], xf = x[model.state().torsion()], ww = x[model.state().wheelSpeed()];
      const double engine = (pt.engine.indicatedTorque(u[0]) - pt.engine.frictionTorque(we).value) * we;
      const double pump = pt.torque_converter.pumpTorque(we, wt).value * we;
      const double turbine = pt.torque_converter.turbineTorque(we, wt).value * wt;
      const double twist = w[box.output] / gamma - ww;
      const double damper = c_d * twist * twist;
      const double road = pt.vehicle.roadLoadTorque(ww).value * ww;
      double rate = Je * we * f[0] + k * xf * f[model.state().torsion()] + M * ww * f[model.state().wheelSpeed()];
      for (int i = 0; i < y.n; ++i) rate += box.bodies[i].inertia * w[i] * w_rate[i];
      scale += std::abs(engine) + std::abs(pump) + std::abs(turbine) + damper + std::abs(road);
      EXPECT_NEAR(rate, engine - pump + turbine + element_power - damper - road, 1e-11 * scale) << "point " << point;
      EXPECT_NEAR(model.storedEnergy(x),
                  0.5 * (Je * we * we + w.dot(assembleGearbox(box).inertia.cwiseProduct(w)) + k * xf * xf + M * ww * ww),
                  1e-13 * (Je * we * we + M * ww * ww));
    }
  }
  EXPECT_GT(slipping_checked, 0);
}

INSTANTIATE_TEST_SUITE_P(AllGearboxes, PowertrainDynamicsTest, ::testing::ValuesIn(testing::allGearboxFiles()),
                         testing::fileParameterName<::testing::TestParamInfo<std::string>>);

}  // namespace
}  // namespace atshift
