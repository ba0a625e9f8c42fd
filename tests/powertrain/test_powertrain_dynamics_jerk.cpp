// The dynamics' jerk output da/dt (the min-A objective's integrand) against two independent
// derivatives of its acceleration output a = dw_w/dt, on every locked set of every gearbox file:
//
//  (a) ∇_x a · f(x, u): a depends on x alone and u is constant between samples, so da/dt is
//      the directional derivative of a along f. ∇_x a by the per-entry central differences of
//      support/finite_difference.hpp, whose estimates give the bound;
//  (b) a central difference in time of a along a trajectory integrated with fixed-step RK4 at
//      fixed u (Richardson-extrapolated; two extrapolations for the truncation estimate, two
//      integration steps for the integration-error estimate).
//
// Each comparison must also resolve the jerk's shaft-damping term c·a/M (about 1 % of the
// jerk's terms, and the one whose sign flip no other test noticed) to 10 %: the count of
// points where it does not is bounded, so the check cannot pass by being coarse.
#include <gtest/gtest.h>

#include <random>

#include "powertrain_dynamics_cases.hpp"
#include "support/finite_difference.hpp"

namespace atshift {
namespace {

class PowertrainDynamicsJerkTest : public testing::PowertrainDynamicsCases {};

// ∇_x a · f at (x, u): the value, its error estimate and the size of its terms Σ|∂a/∂x_j·f_j|.
struct DirectionalDerivative {
  double value = 0.0, estimate = 0.0, terms = 0.0;
};

DirectionalDerivative accelerationRate(const PowertrainDynamics& model, PowertrainDynamicsData& probe, const Eigen::VectorXd& x,
                                       const Eigen::VectorXd& u, const Eigen::VectorXd& f) {
  const int row = model.nx() + model.outputs().acceleration();
  const auto a = [&](const Eigen::VectorXd& at) {
    model.calc(probe, at, u);
    return Eigen::VectorXd::Constant(1, probe.values[row]);
  };
  const testing::DifferenceTable t =
      testing::centralDifferences(a, x, testing::PowertrainDynamicsCases::typicalScales(model).head(model.nx()));
  DirectionalDerivative d;
  for (int j = 0; j < model.nx(); ++j) {
    d.value += t.fine(0, j) * f[j];
    d.estimate += t.estimate(0, j) * std::abs(f[j]);
    d.terms += std::abs(t.fine(0, j) * f[j]);
  }
  return d;
}

constexpr double kEstimateFactor = 4.0;      // as in DifferenceCheckOptions
constexpr double kRelativeTolerance = 1e-8;  // of the terms' size

TEST_P(PowertrainDynamicsJerkTest, JerkIsTheGradientOfTheAccelerationAlongTheDynamics) {
  std::mt19937 generator(41);
  const double damping = powertrain->driveline.damping(), M = powertrain->vehicle.effectiveInertia();
  int points = 0, damping_resolved = 0;
  double worst = 0.0;
  for (const testing::DynamicsCase& c : cases) {
    SCOPED_TRACE(c.label);
    const PowertrainDynamics model(*powertrain, c.locked, c.slipping);
    PowertrainDynamicsData data = model.createData(), probe = model.createData();
    for (int point = 0; point < 16; ++point) {
      Eigen::VectorXd x, u;
      samplePoint(model, generator, x, u);
      model.calc(data, x, u);
      const Eigen::VectorXd f = data.values.head(model.nx());
      const double jerk = data.values[model.nx() + model.outputs().jerk()];
      const double a = data.values[model.nx() + model.outputs().acceleration()];
      const DirectionalDerivative d = accelerationRate(model, probe, x, u, f);
      const double bound = kEstimateFactor * d.estimate + kRelativeTolerance * d.terms;
      EXPECT_LE(std::abs(jerk - d.value), bound) << "point " << point << ": jerk " << jerk << ", ∇a·f " << d.value;
      worst = std::max(worst, std::abs(jerk - d.value) / d.terms);
      ++points;
      if (bound <= 0.1 * damping * std::abs(a) / M) ++damping_resolved;
    }
  }
  std::printf("jerk against ∇a·f: %d points, worst |difference| %.1e of the terms, damping term resolved at %d\n",
              points, worst, damping_resolved);
  EXPECT_GE(damping_resolved, 0.95 * points);
}

// RK4 at fixed u from x0, n steps of dt; the states after every step (column 0 is x0).
Eigen::MatrixXd integrate(const PowertrainDynamics& model, PowertrainDynamicsData& data, const Eigen::VectorXd& x0,
                          const Eigen::VectorXd& u, double dt, int n) {
  Eigen::MatrixXd X(model.nx(), n + 1);
  X.col(0) = x0;
  const auto f = [&](const Eigen::VectorXd& x) {
    model.calc(data, x, u);
    return Eigen::VectorXd(data.values.head(model.nx()));
  };
  for (int k = 0; k < n; ++k) {
    const Eigen::VectorXd x = X.col(k);
    const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * dt * k1), k3 = f(x + 0.5 * dt * k2), k4 = f(x + dt * k3);
    X.col(k + 1) = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return X;
}

TEST_P(PowertrainDynamicsJerkTest, JerkIsTheTimeDerivativeOfTheAccelerationAlongATrajectory) {
  std::mt19937 generator(43);
  const double damping = powertrain->driveline.damping(), M = powertrain->vehicle.effectiveInertia();
  const double eps = std::numeric_limits<double>::epsilon();
  // RK4 at dt = 1 µs (and at 2 µs, for its error). The fastest modes (converter, shaft) are
  // ~1e3 rad/s, fast enough that a plain central difference over ±10 µs has a truncation
  // error of 1e-5 of the jerk, as large as the damping term at small a. So: central differences
  // over ±24, ±12 and ±6 µs, Richardson-extrapolated in pairs (O(H⁴)); the finer extrapolation
  // is the derivative, the two extrapolations' difference (15× its error) its truncation
  // estimate, the same on the 2 µs trajectory its integration-error estimate.
  const double dt = 1e-6;
  const int steps = 300;
  int points = 0, damping_resolved = 0;
  double worst = 0.0;
  for (const testing::DynamicsCase& c : cases) {
    SCOPED_TRACE(c.label);
    const PowertrainDynamics model(*powertrain, c.locked, c.slipping);
    PowertrainDynamicsData data = model.createData(), probe = model.createData();
    const int row_a = model.nx() + model.outputs().acceleration(), row_jerk = model.nx() + model.outputs().jerk();
    for (int trial = 0; trial < 2; ++trial) {
      Eigen::VectorXd x0, u;
      samplePoint(model, generator, x0, u);
      const Eigen::MatrixXd fine = integrate(model, data, x0, u, dt, steps);
      const Eigen::MatrixXd coarse = integrate(model, data, x0, u, 2.0 * dt, steps / 2);
      // (a(t + H) − a(t − H))/2H on trajectory X with steps of `step` fine steps, t and H in fine steps.
      const auto difference = [&](const Eigen::MatrixXd& X, int step, int t, int H) {
        model.calc(probe, X.col((t + H) / step), u);
        const double plus = probe.values[row_a];
        model.calc(probe, X.col((t - H) / step), u);
        return (plus - probe.values[row_a]) / (2 * H * dt);
      };
      const auto extrapolated = [&](const Eigen::MatrixXd& X, int step, int t, int H) {
        return (4.0 * difference(X, step, t, H / 2) - difference(X, step, t, H)) / 3.0;
      };
      for (int sample : {100, 200}) {
        const double wide = extrapolated(fine, 1, sample, 24), narrow = extrapolated(fine, 1, sample, 12);
        const double narrow_coarse = extrapolated(coarse, 2, sample, 12);
        model.calc(data, fine.col(sample), u);
        const double jerk = data.values[row_jerk], acceleration = data.values[row_a];
        const DirectionalDerivative terms =
            accelerationRate(model, probe, fine.col(sample), u, data.values.head(model.nx()));
        // Round-off of the extrapolation: (4·2 + 1)/3 = 3 rounding units of a over the ±6 µs step.
        const double estimate = std::abs(wide - narrow) + std::abs(narrow - narrow_coarse) +
                                10.0 * 3.0 * eps * std::abs(acceleration) / (6 * dt);
        const double bound = kEstimateFactor * estimate + kRelativeTolerance * terms.terms;
        EXPECT_LE(std::abs(jerk - narrow), bound)
            << "trial " << trial << " at t = " << sample * dt << ": jerk " << jerk << ", da/dt " << narrow;
        worst = std::max(worst, std::abs(jerk - narrow) / terms.terms);
        ++points;
        if (bound <= 0.1 * damping * std::abs(acceleration) / M) ++damping_resolved;
      }
    }
  }
  std::printf("jerk against da/dt on RK4 trajectories: %d points, worst |difference| %.1e of the terms, damping term "
              "resolved at %d\n", points, worst, damping_resolved);
  EXPECT_GE(damping_resolved, 0.95 * points);
}

INSTANTIATE_TEST_SUITE_P(AllGearboxes, PowertrainDynamicsJerkTest, ::testing::ValuesIn(testing::allGearboxFiles()),
                         testing::fileParameterName<::testing::TestParamInfo<std::string>>);

}  // namespace
}  // namespace atshift
