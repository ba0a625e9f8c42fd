#pragma once
// Every locked set of a gearbox file (each gear, each upshift's inertia phase) with the
// reference powertrain's engine, converter, driveline and vehicle, and seeded sample points
// inside every table. Shared by the PowertrainDynamics tests (a fixture parameterised by the
// gearbox file).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"
#include "support/test_paths.hpp"

namespace atshift::testing {

struct DynamicsCase {
  std::string label;
  std::vector<int> locked, slipping;
};

class PowertrainDynamicsCases : public ::testing::TestWithParam<std::string> {
 public:
  /// Typical magnitudes of z = [x; u] (the finite-difference steps are relative to these).
  static Eigen::VectorXd typicalScales(const PowertrainDynamics& model) {
    Eigen::VectorXd s(model.nz());
    s[0] = 150.0;
    for (int k = 0; k < model.state().d; ++k) s[1 + k] = 100.0;
    s[model.state().torsion()] = 0.02;
    s[model.state().wheelSpeed()] = 3.0;
    s[model.nx()] = 150.0;
    for (int k = 0; k < model.state().s; ++k) s[model.nx() + 1 + k] = 1000.0;
    return s;
  }

 protected:
  void SetUp() override {
    powertrain = std::make_unique<Powertrain>(loadPowertrain(referencePowertrain()));
    powertrain->setGearbox(loadGearbox(GetParam()));
    const GearTable& table = powertrain->gearTable();
    for (int g = 0; g < powertrain->gearbox().numGears(); ++g)
      cases.push_back({"gear " + powertrain->gearbox().gears[g].name, powertrain->gearbox().gears[g].engaged, {}});
    for (const Shift& shift : table.upshifts) {
      std::vector<int> slipping = shift.off_going;
      slipping.insert(slipping.end(), shift.on_coming.begin(), shift.on_coming.end());
      cases.push_back({"shift " + powertrain->gearbox().gears[shift.from].name + "-" +
                           powertrain->gearbox().gears[shift.to].name, shift.locked, slipping});
    }
  }

  /// A point inside every table: engine 955–1910 rpm, phi in [0.15, 1.1], any transmission
  /// speeds, a loaded and twisting shaft, fuel and element torques anywhere in their range.
  static void samplePoint(const PowertrainDynamics& model, std::mt19937& generator, Eigen::VectorXd& x,
                          Eigen::VectorXd& u) {
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const auto in = [&](double lo, double hi) { return lo + (hi - lo) * uniform(generator); };
    x.resize(model.nx());
    u.resize(model.nu());
    x[0] = in(100.0, 200.0);
    x[1] = in(0.15, 1.1) * x[0];
    for (int k = 1; k < model.state().d; ++k) x[1 + k] = in(-80.0, 120.0);
    x[model.state().torsion()] = in(-0.01, 0.04);
    x[model.state().wheelSpeed()] = in(0.5, 6.0);
    u[0] = in(0.0, 300.0);
    for (int k = 0; k < model.state().s; ++k) u[1 + k] = in(-1500.0, 1500.0);
  }

  std::unique_ptr<Powertrain> powertrain;  // Powertrain has no default state
  std::vector<DynamicsCase> cases;
};

}  // namespace atshift::testing
