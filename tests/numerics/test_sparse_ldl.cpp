// SparseLdl (lib/atshift/numerics/sparse_ldl.hpp) on its own: solves of KKT matrices
// [I K; K' 0] (the bodies' group before the tooth forces') and of a quasi-definite matrix
// [H K; K' −δI] against dense LU solves, their inertia (Sylvester: as many positive pivots as
// bodies, as many negative as constraints), refactorisation with new values, in-place solves, and
// every error: shapes, an uncompressed matrix, a changed pattern, a zero pivot, a non-finite
// pivot and a negligible one, while a tiny but regular inertia is no singularity.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "atshift/numerics/sparse_ldl.hpp"
#include "support/thrown_message.hpp"

namespace atshift {
namespace {

using testing::messageOf;

// Both triangles of a symmetric dense matrix, zeros left out, compressed.
Eigen::SparseMatrix<double> sparse(const Eigen::MatrixXd& dense) {
  Eigen::SparseMatrix<double> m = dense.sparseView();
  m.makeCompressed();
  return m;
}

// [diag(J) K; K' −δI] with K of full column rank (random, half its entries zero).
Eigen::MatrixXd kkt(const Eigen::VectorXd& inertias, const Eigen::MatrixXd& K, double delta = 0.0) {
  const Eigen::Index n = inertias.size(), m = K.cols();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + m, n + m);
  A.topLeftCorner(n, n) = inertias.asDiagonal();
  A.topRightCorner(n, m) = K;
  A.bottomLeftCorner(m, n) = K.transpose();
  A.bottomRightCorner(m, m) = -delta * Eigen::MatrixXd::Identity(m, m);
  return A;
}

Eigen::MatrixXd randomCoupling(int n, int m, std::mt19937& generator) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, m);
  for (int j = 0; j < m; ++j) {
    K(j, j) = 1.0 + uniform(generator) * 0.5;  // a nonzero on a distinct row per column: full rank
    for (int i = m; i < n; ++i)
      if (uniform(generator) > 0.0) K(i, j) = uniform(generator);
  }
  return K;
}

std::vector<int> groups(int bodies, int constraints) {
  std::vector<int> group(bodies, 0);
  group.insert(group.end(), constraints, 1);
  return group;
}

Eigen::VectorXd solve(const SparseLdl& ldl, const Eigen::VectorXd& b) {
  Eigen::VectorXd x(b.size()), work(b.size());
  ldl.solve(b.data(), x.data(), work.data());
  return x;
}

int positivePivots(const SparseLdl& ldl) {
  int count = 0;
  for (double d : ldl.pivots()) count += d > 0.0;
  return count;
}

TEST(SparseLdl, SolvesKktMatricesLikeADenseLuAndHasTheirInertia) {
  std::mt19937 generator(3);
  std::uniform_real_distribution<double> uniform(0.1, 10.0);
  for (const auto& [n, m] : std::vector<std::pair<int, int>>{{2, 1}, {8, 3}, {15, 6}}) {
    Eigen::VectorXd inertias(n);
    for (int i = 0; i < n; ++i) inertias[i] = uniform(generator);
    const Eigen::MatrixXd A = kkt(inertias, randomCoupling(n, m, generator));
    SparseLdl ldl;
    ldl.analyze(sparse(A), groups(n, m));
    ldl.factorize(sparse(A));
    EXPECT_EQ(ldl.size(), n + m);
    EXPECT_GT(ldl.factorNonzeros(), 0);
    EXPECT_EQ(positivePivots(ldl), n) << "bodies first: J_i > 0, then the negative definite Schur complement";
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n + m, -2.0, 3.0);
    const Eigen::VectorXd expected = A.fullPivLu().solve(b);
    EXPECT_LE((solve(ldl, b) - expected).norm(), 1e-12 * expected.norm()) << n << " bodies, " << m << " constraints";
  }
}

TEST(SparseLdl, SolvesAQuasiDefiniteMatrixWithCoupledBodies) {
  // H tridiagonal SPD instead of a diagonal, and a regularised constraint block −δI.
  std::mt19937 generator(5);
  const int n = 7, m = 3;
  Eigen::MatrixXd A = kkt(Eigen::VectorXd::Constant(n, 4.0), randomCoupling(n, m, generator), 1e-3);
  for (int i = 0; i + 1 < n; ++i) A(i, i + 1) = A(i + 1, i) = -1.0;
  SparseLdl ldl;
  ldl.analyze(sparse(A), groups(n, m));
  ldl.factorize(sparse(A));
  EXPECT_EQ(positivePivots(ldl), n);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n + m, 1.0, -1.0);
  const Eigen::VectorXd expected = A.fullPivLu().solve(b);
  EXPECT_LE((solve(ldl, b) - expected).norm(), 1e-12 * expected.norm());
}

TEST(SparseLdl, RefactorisesNewValuesOnTheAnalysedPatternAndSolvesInPlace) {
  std::mt19937 generator(11);
  const int n = 6, m = 2;
  const Eigen::MatrixXd K = randomCoupling(n, m, generator);
  const Eigen::MatrixXd A1 = kkt(Eigen::VectorXd::LinSpaced(n, 1.0, 2.0), K);
  const Eigen::MatrixXd A2 = kkt(Eigen::VectorXd::LinSpaced(n, 5.0, 0.5), 3.0 * K);
  SparseLdl ldl;
  ldl.analyze(sparse(A1), groups(n, m));
  ldl.factorize(sparse(A1));
  ldl.factorize(sparse(A2));
  Eigen::VectorXd x = Eigen::VectorXd::Ones(n + m), work(n + m);
  const Eigen::VectorXd expected = A2.fullPivLu().solve(x);
  ldl.solve(x.data(), x.data(), work.data());  // x and b the same array
  EXPECT_LE((x - expected).norm(), 1e-12 * expected.norm());
}

TEST(SparseLdl, ATinyButRegularInertiaIsNotSingular) {
  // A 1e-6 kg·m² sun gear beside 1 kg·m² bodies (a fuzz finding when the threshold was relative
  // to the largest pivot): each pivot is judged against its own row's scale.
  std::mt19937 generator(13);
  Eigen::VectorXd inertias = Eigen::VectorXd::Ones(5);
  inertias[2] = 1e-6;
  const Eigen::MatrixXd A = kkt(inertias, randomCoupling(5, 2, generator));
  SparseLdl ldl;
  ldl.analyze(sparse(A), groups(5, 2));
  EXPECT_NO_THROW(ldl.factorize(sparse(A)));
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(7);
  const Eigen::VectorXd expected = A.fullPivLu().solve(b);
  EXPECT_LE((solve(ldl, b) - expected).norm(), 1e-9 * expected.norm());
}

TEST(SparseLdl, RefusesMatricesOfTheWrongShapeOrPattern) {
  SparseLdl ldl;
  Eigen::SparseMatrix<double> rectangular(3, 2);
  rectangular.insert(0, 0) = 1.0;
  rectangular.makeCompressed();
  EXPECT_THROW(ldl.analyze(rectangular, {0, 0, 0}), std::invalid_argument);
  const Eigen::MatrixXd A = kkt(Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(1.0, 1.0));
  EXPECT_THROW(ldl.analyze(sparse(A), {0, 1}), std::invalid_argument) << "one group per row";
  Eigen::SparseMatrix<double> uncompressed(3, 3);
  uncompressed.insert(0, 0) = 1.0;
  EXPECT_NE(messageOf<std::exception>([&] { ldl.analyze(uncompressed, {0, 0, 0}); }).find("compressed"), std::string::npos);
  ldl.analyze(sparse(A), groups(2, 1));
  Eigen::MatrixXd fuller = A;
  fuller(0, 1) = fuller(1, 0) = 0.5;
  EXPECT_NE(messageOf<std::exception>([&] { ldl.factorize(sparse(fuller)); }).find("pattern differs"), std::string::npos);
}

TEST(SparseLdl, NamesAZeroANonFiniteAndANegligiblePivot) {
  SparseLdl ldl;
  Eigen::SparseMatrix<double> zero_stored(1, 1);
  zero_stored.insert(0, 0) = 0.0;  // stored, so that the pattern has the diagonal
  zero_stored.makeCompressed();
  ldl.analyze(zero_stored, {0});
  EXPECT_NE(messageOf<std::exception>([&] { ldl.factorize(zero_stored); }).find("zero pivot at position 0"), std::string::npos);

  Eigen::MatrixXd A = kkt(Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(1.0, 1.0));
  ldl.analyze(sparse(A), groups(2, 1));
  A(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(messageOf<std::exception>([&] { ldl.factorize(sparse(A)); }).find("is not finite"), std::string::npos);

  // Two bodies with a coupling that leaves 1.1e-15 of the second's 1 + 1e-15: round-off of a zero.
  Eigen::MatrixXd nearly(2, 2);
  nearly << 1.0, 1.0, 1.0, 1.0 + 1e-15;
  ldl.analyze(sparse(nearly), {0, 0});
  EXPECT_NE(messageOf<std::exception>([&] { ldl.factorize(sparse(nearly)); }).find("negligible: the matrix is singular"),
            std::string::npos);

  // Constraints that repeat one another: the Schur complement is singular.
  Eigen::MatrixXd K(3, 2);
  K << 1.0, 2.0, -0.5, -1.0, 0.25, 0.5;
  const Eigen::MatrixXd dependent = kkt(Eigen::Vector3d(1.0, 3.0, 2.0), K);
  ldl.analyze(sparse(dependent), groups(3, 2));
  EXPECT_THROW(ldl.factorize(sparse(dependent)), std::runtime_error);
}

}  // namespace
}  // namespace atshift
