// Synthetic planetary chains (synthetic_gearbox.hpp): every gear has exactly one degree of
// freedom with independent locks and the closed-form ratio, every upshift swaps one element
// pair, the file written from the chain loads as a valid gearbox, and each locked set's sparse
// KKT solve equals a dense solve; for n = 1, 5, 20, 100. A 2000-set chain (the benchmark's
// largest) is checked with sparse products only: the dense kinematics would take a while.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "atshift/gearbox/gear_kinematics.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/formats/gearbox_writer.hpp"
#include "atshift/gearbox/reduced_gearbox.hpp"
#include "atshift/gearbox/synthetic_gearbox.hpp"

namespace atshift {
namespace {

class SyntheticChainTest : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    n = GetParam();
    gearbox = makePlanetaryChain(n);
    assembly = assembleGearbox(gearbox);
  }
  int n = 0;
  Gearbox gearbox;
  GearboxAssembly assembly;
};

TEST_P(SyntheticChainTest, SizesFollowTheDocumentedTopology) {
  EXPECT_EQ(gearbox.numBodies(), 2 * n + 1);
  EXPECT_EQ(gearbox.numGearsets(), n);
  EXPECT_EQ(gearbox.numElements(), 2 * n);
  EXPECT_EQ(gearbox.numGears(), std::min(n, PlanetaryChainOptions{}.reduction_stages) + 1);
  EXPECT_EQ(gearbox.bodies[gearbox.input].name, "in");
  EXPECT_EQ(gearbox.bodies[gearbox.output].name, "out");
}

TEST_P(SyntheticChainTest, EveryGearHasOneDegreeOfFreedomAndTheClosedFormRatio) {
  const int b = gearbox.numGears() - 1;
  for (int g = 0; g < gearbox.numGears(); ++g) {
    SCOPED_TRACE("gear " + gearbox.gears[g].name);
    const std::vector<int>& engaged = gearbox.gears[g].engaged;
    const LockAnalysis analysis = analyseLocks(gearbox, engaged);
    EXPECT_EQ(analysis.degreesOfFreedom(), 1);
    EXPECT_TRUE(analysis.independent());
    EXPECT_EQ(describeLockProblem(gearbox, engaged, analysis), "");
    double expected = 1.0;
    for (int k = 0; k < b - g; ++k) expected *= 1.0 + planetaryChainSetRatio(k);
    EXPECT_NEAR(gearKinematics(gearbox, engaged).ratio, expected, 1e-12 * expected);
  }
}

TEST_P(SyntheticChainTest, UpshiftsSwapOneBrakeForOneClutch) {
  const GearTable table = buildGearTable(gearbox, assembly);
  ASSERT_GE(table.upshifts.size(), 1u);
  EXPECT_EQ(static_cast<int>(table.upshifts.size()), gearbox.numGears() - 1);
  for (const Shift& shift : table.upshifts) {
    SCOPED_TRACE("shift " + std::to_string(shift.from));
    ASSERT_EQ(shift.off_going.size(), 1u);
    ASSERT_EQ(shift.on_coming.size(), 1u);
    EXPECT_EQ(gearbox.elements[shift.off_going[0]].kind, ElementKind::Brake);
    EXPECT_EQ(gearbox.elements[shift.on_coming[0]].kind, ElementKind::Clutch);
    EXPECT_EQ(gearbox.elements[shift.off_going[0]].first, gearbox.elements[shift.on_coming[0]].first);
    EXPECT_EQ(static_cast<int>(shift.locked.size()), n - 1);
    const LockAnalysis analysis = analyseLocks(gearbox, shift.locked);
    EXPECT_EQ(analysis.degreesOfFreedom(), 2);
    EXPECT_TRUE(analysis.independent());
    EXPECT_GT(table.stepToNext(shift.from), 1.0);
  }
}

TEST_P(SyntheticChainTest, WrittenFileLoadsAsAValidGearbox) {
  const Gearbox loaded = parseGearbox(gearboxToYaml(gearbox), "chain.yaml");
  EXPECT_EQ(loaded.numBodies(), gearbox.numBodies());
  EXPECT_EQ(loaded.numGears(), gearbox.numGears());
  for (int g = 0; g < gearbox.numGears(); ++g) EXPECT_EQ(loaded.gears[g].engaged, gearbox.gears[g].engaged);
}

TEST_P(SyntheticChainTest, ReducedKktSolveEqualsDenseSolve) {
  const GearTable table = buildGearTable(gearbox, assembly);
  std::vector<std::vector<int>> locked_sets;
  for (const Gear& gear : gearbox.gears) locked_sets.push_back(gear.engaged);
  for (const Shift& shift : table.upshifts) locked_sets.push_back(shift.locked);
  std::mt19937 generator(5);
  std::uniform_real_distribution<double> uniform(-500.0, 500.0);
  for (std::size_t p = 0; p < locked_sets.size(); ++p) {
    SCOPED_TRACE("locked set " + std::to_string(p));
    for (KktSolveMethod method : {KktSolveMethod::Automatic, KktSolveMethod::SparseLdl,
                                    KktSolveMethod::DenseMap}) {
      const ReducedGearbox reduced(gearbox, assembly, locked_sets[p], method);
      const int r = reduced.numReduced();
      const int m = reduced.numGearsets();
      EXPECT_EQ(r + m, p < static_cast<std::size_t>(gearbox.numGears()) ? 2 * n + 1 : 2 * n + 2);
      ReducedGearboxData data = reduced.createData();
      Eigen::VectorXd T(assembly.numTorques());
      for (Eigen::Index t = 0; t < T.size(); ++t) T[t] = uniform(generator);
      reduced.solve(T, data);
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(r + m);
      rhs.head(r) = reduced.reducedKappa() * T;
      const Eigen::VectorXd dense = Eigen::MatrixXd(reduced.kktMatrix()).partialPivLu().solve(rhs);
      EXPECT_LE((data.solution - dense).norm(), 1e-12 * dense.norm());
      EXPECT_LE((assembly.K.transpose() * data.body_accelerations).cwiseAbs().maxCoeff(),
                1e-10 * data.body_accelerations.cwiseAbs().maxCoeff());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, SyntheticChainTest, ::testing::Values(1, 5, 20, 100),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return "n" + std::to_string(info.param);
                         });

TEST(SyntheticChain, BenchmarkSizeBuildsAndSolvesSparsely) {
  const Gearbox gearbox = makePlanetaryChain(2000);
  const GearboxAssembly assembly = assembleGearbox(gearbox);
  const Shift shift = makeShift(gearbox, 0, 1);
  for (const std::vector<int>& locked : {gearbox.gears[0].engaged, shift.locked}) {
    const ReducedGearbox reduced(gearbox, assembly, locked);
    EXPECT_EQ(reduced.solveMethod(), KktSolveMethod::SparseLdl);
    EXPECT_LE(reduced.factorization().factorNonzeros(), 4 * reduced.kktMatrix().rows());  // O(n) fill
    ReducedGearboxData data = reduced.createData();
    Eigen::VectorXd T = Eigen::VectorXd::Zero(assembly.numTorques());
    T[GearboxAssembly::turbineTorqueIndex()] = 400.0;
    T[assembly.finalDriveTorqueIndex()] = 1000.0;
    for (int e : shift.off_going) T[GearboxAssembly::elementTorqueIndex(e)] = -300.0;
    for (int e : shift.on_coming) T[GearboxAssembly::elementTorqueIndex(e)] = -200.0;
    reduced.solve(T, data);
    // Residual of (17) with sparse products: I_r a + K_r F = kappa_r T, K_r' a = 0.
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(reduced.kktMatrix().rows());
    rhs.head(reduced.numReduced()) = reduced.reducedKappa() * T;
    const Eigen::VectorXd residual = reduced.kktMatrix() * data.solution - rhs;
    EXPECT_LE(residual.cwiseAbs().maxCoeff(), 1e-9 * rhs.cwiseAbs().maxCoeff());
  }
}

TEST(SyntheticChain, RejectsAnEmptyChain) {
  EXPECT_THROW(makePlanetaryChain(0), std::invalid_argument);
  PlanetaryChainOptions options;
  options.reduction_stages = 0;
  EXPECT_THROW(makePlanetaryChain(3, options), std::invalid_argument);
}

}  // namespace
}  // namespace atshift
