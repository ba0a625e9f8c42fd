// The paper's closed-form gear ratios (7c), (8a)–(8h), with (8e) as corrected in docs/model.md §21,
// against the ratios computed from the topology, for the reference file and random alphas.
#include <gtest/gtest.h>

#include <array>
#include <random>

#include "atshift/gearbox/gear_kinematics.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/gearbox/ratio_fit.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

std::array<double, 9> paperRatios(const Eigen::VectorXd& alpha) {
  const double a1 = alpha[0], a2 = alpha[1], a3 = alpha[2], a4 = alpha[3], a5 = alpha[4];
  const double g1 = (a3 + a2 * a3) / (a2 + a2 * a3 + a3);
  const double g2 = a3 / (1 + a3 - (1 + a1) / (1 + a1 + a1 * a2));  // (8e), corrected
  const double g3 = 1 + a1 + a1 * a2;
  const double gamma8 = a3 * (1 + a4) * (1 + a5) / ((a3 + a4 + a3 * a4) * g3 - a4 * (1 + a1));
  return {(1 + a4) * (1 + a5) / a4,                                   // (7c)
          (1 + a4) / a4,                                              // (8a)
          (1 + a3) * (1 + a4) * (1 + a5) / (a4 + a3 * a4 + a3),       // (8b)
          (1 + a3) * (1 + a4) / (a4 + a3 * a4 + a3),                  // (8c)
          (a4 + 1) / (a4 + g1),                                       // (8d)
          (a4 + 1) / (a4 + g2),                                       // (8e)
          1.0,                                                        // (8f)
          gamma8,                                                     // (8g)
          gamma8 / (1 + a5)};                                         // (8h)
}

void expectClosedForms(const Gearbox& gearbox) {
  const auto expected = paperRatios(setRatios(gearbox));
  ASSERT_EQ(gearbox.numGears(), 9);
  for (int g = 0; g < 9; ++g) {
    const double ratio = gearKinematics(gearbox, gearbox.gears[g].engaged).ratio;
    EXPECT_NEAR(ratio, expected[g], 1e-12 * std::abs(expected[g])) << "gear " << gearbox.gears[g].name;
  }
}

TEST(ClosedForms, ReferenceFileMatchesPaper) { expectClosedForms(loadGearbox(testing::referenceGearbox())); }

TEST(ClosedForms, HundredRandomAlphaVectors) {
  const Gearbox reference = loadGearbox(testing::referenceGearbox());
  std::mt19937 generator(42);
  std::uniform_real_distribution<double> uniform(0.3, 0.7);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::VectorXd alpha(5);
    for (int j = 0; j < 5; ++j) alpha[j] = uniform(generator);
    SCOPED_TRACE("trial " + std::to_string(trial));
    expectClosedForms(withSetRatios(reference, alpha));
  }
}

TEST(ClosedForms, PrintedEquation8eIsWrong) {
  // The paper's printed (8e) has 1 + alpha2 + alpha1·alpha2 in the inner denominator; it
  // does not match the topology (docs/model.md §21, erratum 2), so the check above can fail.
  const Gearbox gearbox = loadGearbox(testing::referenceGearbox());
  const Eigen::VectorXd a = setRatios(gearbox);
  const double printed_g2 = a[2] / (1 + a[2] - (1 + a[0]) / (1 + a[1] + a[0] * a[1]));
  const double printed = (a[3] + 1) / (a[3] + printed_g2);
  const double computed = gearKinematics(gearbox, gearbox.gears[5].engaged).ratio;
  EXPECT_GT(std::abs(printed - computed), 1e-3);
}

}  // namespace
}  // namespace atshift
