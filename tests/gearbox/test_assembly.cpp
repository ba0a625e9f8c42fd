// K and kappa of (17) built from the reference file against the paper's printed matrices.
#include <gtest/gtest.h>

#include "atshift/gearbox/gearbox_assembly.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

TEST(Assembly, LeverArmMatrixEqualsPaperUpToColumnSigns) {
  const Gearbox gearbox = loadGearbox(testing::referenceGearbox());
  const GearboxAssembly assembly = assembleGearbox(gearbox);
  const Eigen::MatrixXd K = Eigen::MatrixXd(assembly.K);
  double S[5], R[5];
  for (int j = 0; j < 5; ++j) {
    S[j] = gearbox.gearsets[j].sun_radius;
    R[j] = gearbox.gearsets[j].ring_radius;
  }
  // The paper's K in (17): rows J1..J8 = S1, R1C2R3, C1S2, R2C3R4, C4R5, S3S4, C5, S5.
  Eigen::MatrixXd paper(8, 5);
  paper << -S[0], 0, 0, 0, 0,
           -R[0], R[1] + S[1], R[2], 0, 0,
           R[0] + S[0], -S[1], 0, 0, 0,
           0, -R[1], -R[2] - S[2], R[3], 0,
           0, 0, 0, -R[3] - S[3], R[4],
           0, 0, S[2], S[3], 0,
           0, 0, 0, 0, -S[4] - R[4],
           0, 0, 0, 0, S[4];
  const char* rows[8] = {"S1", "R1C2R3", "C1S2", "R2C3R4", "C4R5", "S3S4", "C5", "S5"};
  for (int j = 0; j < 5; ++j) {
    int first = 0;
    while (paper(first, j) == 0.0) ++first;
    const double sign = K(gearbox.findBody(rows[first]), j) * paper(first, j) > 0 ? 1.0 : -1.0;
    for (int k = 0; k < 8; ++k)
      EXPECT_DOUBLE_EQ(K(gearbox.findBody(rows[k]), j), sign * paper(k, j)) << "row " << rows[k] << " col " << j;
    EXPECT_EQ(K(gearbox.findBody("turbine"), j), 0.0);
  }
  // P3's column is the one the paper writes with the opposite sign convention.
  EXPECT_DOUBLE_EQ(K(gearbox.findBody("S3S4"), 2), -S[2]);
}

TEST(Assembly, TorqueMapEqualsPaperColumns) {
  const Gearbox gearbox = loadGearbox(testing::referenceGearbox());
  const GearboxAssembly assembly = assembleGearbox(gearbox);
  const Eigen::MatrixXd kappa = Eigen::MatrixXd(assembly.kappa);
  // Paper's kappa columns for T_B4, T_K3, T_B5, T_f (rows J1..J8); T_t acts on J6 (S3S4 with
  // the turbine lumped in), here on the separate turbine body.
  const char* rows[8] = {"S1", "R1C2R3", "C1S2", "R2C3R4", "C4R5", "S3S4", "C5", "S5"};
  const double B4[8] = {0, 0, 0, 1, 0, 0, 0, 0};
  const double K3[8] = {0, 0, 0, 0, 0, 0, -1, 1};
  const double B5[8] = {0, 0, 0, 0, 0, 0, 0, 1};
  const double Tf[8] = {0, 0, 0, 0, 0, 0, -1, 0};
  for (int k = 0; k < 8; ++k) {
    const int body = gearbox.findBody(rows[k]);
    EXPECT_EQ(kappa(body, GearboxAssembly::elementTorqueIndex(gearbox.findElement("B4"))), B4[k]);
    EXPECT_EQ(kappa(body, GearboxAssembly::elementTorqueIndex(gearbox.findElement("K3"))), K3[k]);
    EXPECT_EQ(kappa(body, GearboxAssembly::elementTorqueIndex(gearbox.findElement("B5"))), B5[k]);
    EXPECT_EQ(kappa(body, assembly.finalDriveTorqueIndex()), Tf[k]);
  }
  EXPECT_EQ(kappa(gearbox.findBody("turbine"), GearboxAssembly::turbineTorqueIndex()), 1.0);
  EXPECT_EQ(assembly.kappa.col(GearboxAssembly::turbineTorqueIndex()).nonZeros(), 1);
}

}  // namespace
}  // namespace atshift
