// The gearbox parametrisation (docs/model.md §7): exact ratio Jacobian against finite differences,
// and the fit recovering known alphas from their ratios.
#include <gtest/gtest.h>

#include <random>

#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/gearbox/ratio_fit.hpp"
#include "support/finite_difference.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

TEST(RatioFit, JacobianMatchesCentralDifferences) {
  testing::DifferenceChecker checker("d(gear ratios)/d(alpha)");
  for (const std::string& file : testing::allGearboxFiles()) {
    const Gearbox gearbox = loadGearbox(file);
    const Eigen::VectorXd alpha = setRatios(gearbox);
    Eigen::MatrixXd J;
    gearRatiosForAlpha(gearbox, alpha, &J);
    checker.jacobian(
        file, [&](const Eigen::VectorXd& a) { return gearRatiosForAlpha(gearbox, a); }, alpha, alpha.cwiseAbs(), J);
  }
  EXPECT_TRUE(checker.notVacuous());
}

TEST(RatioFit, RecoversKnownAlphasFromTheirRatios) {
  const Gearbox reference = loadGearbox(testing::referenceGearbox());
  std::mt19937 generator(5);
  std::uniform_real_distribution<double> uniform(0.3, 0.7);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd truth(5);
    for (int j = 0; j < 5; ++j) truth[j] = uniform(generator);
    const Eigen::VectorXd ratios = gearRatiosForAlpha(reference, truth);
    // Start from the file's alphas (0.45..0.6), not from the truth.
    const RatioFitResult result = fitSetRatios(reference, ratios);
    EXPECT_TRUE(result.converged);
    EXPECT_LE((result.alpha - truth).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    EXPECT_LE(result.rms_relative, 1e-12);
  }
}

TEST(RatioFit, LeastSquaresWithPerturbedRatiosHasResiduals) {
  // Nine equations, five unknowns: perturbed data cannot be matched exactly; the fit must
  // still land near the truth and report a non-zero residual of the right size.
  const Gearbox reference = loadGearbox(testing::referenceGearbox());
  const Eigen::VectorXd truth = setRatios(reference);
  Eigen::VectorXd ratios = gearRatiosForAlpha(reference, truth);
  for (int g = 0; g < ratios.size(); ++g) ratios[g] *= 1.0 + 1e-3 * ((g % 2) ? 1.0 : -1.0);
  const RatioFitResult result = fitSetRatios(reference, ratios);
  EXPECT_GT(result.rms_relative, 1e-5);
  EXPECT_LT(result.rms_relative, 1e-3);
  EXPECT_LE((result.alpha - truth).cwiseAbs().maxCoeff(), 0.02);
}

TEST(RatioFit, FitsPublishedRatiosOfRealGearboxes) {
  // The 8HP's tooth counts reproduce its 4-decimal ratios. Fitting to the rounded ratios is
  // least squares: its residual can be no larger than that of the tooth-count alphas (which
  // is rounding only), and the fitted alphas must stay close to the tooth ratios.
  const Gearbox gearbox = loadGearbox(testing::gearboxPath("zf-8hp70.yaml"));
  Eigen::VectorXd published(9);
  published << 4.6957, 3.1304, 2.1039, 1.6667, 1.2845, 1.0000, 0.8392, 0.6667, -3.2968;
  const RatioFitResult result = fitSetRatios(gearbox, published);
  const Eigen::VectorXd teeth_ratios = gearRatiosForAlpha(gearbox, setRatios(gearbox));
  const double teeth_rms = std::sqrt(((teeth_ratios - published).cwiseQuotient(published)).squaredNorm() / 9.0);
  EXPECT_LE(result.rms_relative, teeth_rms * (1.0 + 1e-9));
  EXPECT_LE(result.rms_relative, 5e-5);  // the rounding level of 4-decimal ratios
  EXPECT_LE((result.alpha - setRatios(gearbox)).cwiseAbs().maxCoeff(), 2e-3);
}

}  // namespace
}  // namespace atshift
