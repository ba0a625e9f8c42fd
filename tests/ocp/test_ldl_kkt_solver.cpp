// The LDL' factorisation of Ipopt's KKT systems (ldl_kkt_solver.hpp), called through its MA27
// routines exactly as Ipopt calls them, against dense linear algebra: the solution against a
// dense LU solve, the inertia against the signs of the dense eigenvalues, on random systems in
// Ipopt's block layout with an indefinite Hessian block; the elimination order's rules; the
// workspace and singularity flags Ipopt acts on; and a whole Ipopt solve with either solver.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/ldl_kkt_solver.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "one_square_nlp.hpp"
#include "support/double_integrator.hpp"

namespace atshift::ocp {
namespace {

/// A symmetric system in Ipopt's layout [x, s, c, d] as 1-based lower-triangle triplets (one
/// Hessian entry split in two, which the factorisation must sum), and the same matrix dense.
struct KktSystem {
  KktBlocks blocks;
  std::vector<int> irn, icn;
  std::vector<double> values;
  Eigen::MatrixXd dense;

  void add(int i, int j, double v) {
    if (i < j) std::swap(i, j);
    irn.push_back(i + 1);
    icn.push_back(j + 1);
    values.push_back(v);
    dense(i, j) += v;
    if (i != j) dense(j, i) += v;
  }
};

KktSystem randomKkt(unsigned seed, int nx, int mc, int md) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0), positive(0.5, 2.0);
  KktSystem k;
  k.blocks = {nx, mc, md};
  const int n = k.blocks.dimension();
  k.dense = Eigen::MatrixXd::Zero(n, n);
  const int s0 = nx, c0 = nx + md, d0 = nx + md + mc;
  for (int i = 0; i < nx; ++i) {
    k.add(i, i, 2.0 * uniform(rng));  // W + Σx: indefinite
    for (int j = i + 1; j < std::min(nx, i + 3); ++j) k.add(j, i, uniform(rng));
  }
  k.add(1, 0, 0.25);  // a duplicate of an entry above
  for (int r = 0; r < md; ++r) {
    k.add(s0 + r, s0 + r, positive(rng));  // Σs
    k.add(d0 + r, s0 + r, -1.0);
    k.add(d0 + r, d0 + r, 0.0);  // −δd, structurally present as Ipopt gives it
    const int first = (r * nx) / md;
    for (int j = first; j < std::min(nx, first + 3); ++j) k.add(d0 + r, j, uniform(rng));
  }
  for (int r = 0; r < mc; ++r) {
    const int first = (r * nx) / mc;
    for (int j = first; j < std::min(nx, first + 4); ++j) k.add(c0 + r, j, uniform(rng) + 2.0);
    k.add(c0 + r, c0 + r, 0.0);  // −δc = 0
  }
  return k;
}

struct Factorisation {
  int flag = 0, error = 0, negative = 0;
  std::vector<double> a;
  std::vector<int> iw, ikeep;
  int n = 0, la = 0, liw = 0, maxfrt = 0, nsteps = 0;
  int reals_needed = 0, integers_needed = 0;
};

/// Ipopt's calls (IpMa27TSolverInterface): the analysis, then the factorisation in arrays of the
/// sizes it asked for, plus `extra_reals` and `extra_integers` (negative: too small).
Factorisation factorise(const KktSystem& k, int extra_reals = 0, int extra_integers = 0) {
  Factorisation f;
  f.n = static_cast<int>(k.dense.rows());
  int nz = static_cast<int>(k.values.size());
  int icntl[30] = {0}, info[20] = {0}, iflag = 0;
  double cntl[5] = {0.0}, ops = 0.0;
  std::vector<int> work(2 * (2 * nz + 3 * f.n + 1)), iw1(2 * f.n);
  int lwork = static_cast<int>(work.size());
  f.ikeep.assign(3 * f.n, 0);
  const KktBlocksScope scope(k.blocks);
  ma27::analyse(&f.n, &nz, k.irn.data(), k.icn.data(), work.data(), &lwork, f.ikeep.data(), iw1.data(), &f.nsteps,
                &iflag, icntl, cntl, info, &ops);
  EXPECT_EQ(info[0], 0);
  f.reals_needed = info[4];
  f.integers_needed = info[5];
  f.la = std::max(nz, f.reals_needed + extra_reals);
  f.liw = f.integers_needed + extra_integers;
  f.a.assign(f.la, 0.0);
  std::copy(k.values.begin(), k.values.end(), f.a.begin());
  f.iw.assign(f.liw, 0);
  ma27::factorise(&f.n, &nz, k.irn.data(), k.icn.data(), f.a.data(), &f.la, f.iw.data(), &f.liw, f.ikeep.data(),
                  &f.nsteps, &f.maxfrt, iw1.data(), icntl, cntl, info);
  f.flag = info[0];
  f.error = info[1];
  f.negative = info[14];
  return f;
}

Eigen::VectorXd solve(Factorisation& f, const Eigen::VectorXd& rhs) {
  Eigen::VectorXd x = rhs;
  std::vector<double> w(f.maxfrt);
  std::vector<int> iw1(std::max(1, f.nsteps));
  int icntl[30] = {0};
  double cntl[5] = {0.0};
  ma27::solve(&f.n, f.a.data(), &f.la, f.iw.data(), &f.liw, w.data(), &f.maxfrt, x.data(), iw1.data(), &f.nsteps, icntl,
              cntl);
  return x;
}

TEST(LdlKktSolver, TheSolveIsTheDenseSolveAndTheInertiaCountsTheNegativeEigenvalues) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const KktSystem k = randomKkt(seed, 14, 4, 9);
    Factorisation f = factorise(k);
    ASSERT_EQ(f.flag, 0);
    const Eigen::VectorXd eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(k.dense).eigenvalues();
    EXPECT_EQ(f.negative, (eigenvalues.array() < 0.0).count());
    EXPECT_GT(eigenvalues.cwiseAbs().minCoeff(), 1e-8) << "the random system should be regular";
    std::mt19937 rng(100 + seed);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    Eigen::VectorXd rhs(f.n);
    for (int i = 0; i < f.n; ++i) rhs[i] = uniform(rng);
    const Eigen::VectorXd x = solve(f, rhs);
    const Eigen::VectorXd x_dense = k.dense.fullPivLu().solve(rhs);
    EXPECT_LE((x - x_dense).norm(), 1e-10 * x_dense.norm());
    EXPECT_LE((k.dense * x - rhs).norm(), 1e-12 * (k.dense.norm() * x.norm() + rhs.norm()));
  }
}

TEST(LdlKktSolver, TheOrderTakesEachSlackThenItsRowBeforeTheirVariablesAndEachEqualityRowAfterItsOwn) {
  const KktSystem k = randomKkt(7, 14, 4, 9);
  const int n = k.blocks.dimension(), nx = 14, md = 9, mc = 4;
  // The pattern, both triangles, as CSC.
  std::vector<std::vector<int>> columns(n);
  for (std::size_t e = 0; e < k.irn.size(); ++e) {
    columns[k.icn[e] - 1].push_back(k.irn[e] - 1);
    columns[k.irn[e] - 1].push_back(k.icn[e] - 1);
  }
  std::vector<int> Ap{0}, Ai;
  for (const auto& c : columns) {
    Ai.insert(Ai.end(), c.begin(), c.end());
    Ap.push_back(static_cast<int>(Ai.size()));
  }
  const std::vector<int> order = kktEliminationOrder(k.blocks, n, Ap.data(), Ai.data());
  ASSERT_EQ(static_cast<int>(order.size()), n);
  std::vector<int> position(n, -1);
  for (int p = 0; p < n; ++p) position[order[p]] = p;
  for (int i = 0; i < n; ++i) ASSERT_GE(position[i], 0) << "a permutation";
  for (int i = 0; i + 1 < nx; ++i) EXPECT_LT(position[i], position[i + 1]) << "the variables in their order";
  for (int r = 0; r < md; ++r) {
    const int slack = nx + r, row = nx + md + mc + r;
    EXPECT_EQ(position[row], position[slack] + 1) << "inequality row " << r << " right after its slack";
    for (int p = Ap[row]; p < Ap[row + 1]; ++p) {
      if (Ai[p] >= nx) continue;
      EXPECT_LT(position[row], position[Ai[p]]) << "inequality row " << r << " before its variables";
    }
  }
  for (int r = 0; r < mc; ++r) {
    const int row = nx + md + r;
    for (int p = Ap[row]; p < Ap[row + 1]; ++p) {
      if (Ai[p] >= nx) continue;
      EXPECT_GT(position[row], position[Ai[p]]) << "equality row " << r << " after its variables";
    }
  }
  // Not that structure: no order of its own (the analysis then orders by minimum degree).
  EXPECT_TRUE(kktEliminationOrder({nx, mc, md + 1}, n, Ap.data(), Ai.data()).empty()) << "other sizes";
  EXPECT_TRUE(kktEliminationOrder({nx + 1, mc, md - 1}, n + 0 - 0, Ap.data(), Ai.data()).empty())
      << "a variable taken for a slack: the slack block is then coupled to more than its row";
}

TEST(LdlKktSolver, AnotherSystemIsOrderedByMinimumDegreeAndStillSolved) {
  const KktSystem k = randomKkt(8, 14, 4, 9);
  KktSystem shifted = k;
  shifted.blocks = {13, 4, 9};  // blocks that do not describe it (dimension one short)
  Factorisation f = factorise(shifted);
  ASSERT_EQ(f.flag, 0) << "the minimum-degree order meets no zero pivot on this system";
  const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(f.n, -1.0, 1.0);
  const Eigen::VectorXd x_dense = k.dense.fullPivLu().solve(rhs);
  EXPECT_LE((solve(f, rhs) - x_dense).norm(), 1e-10 * x_dense.norm());
}

TEST(LdlKktSolver, WorkspacesTooSmallAreReportedWithTheSizesNeeded) {
  const KktSystem k = randomKkt(9, 14, 4, 9);
  const Factorisation reals = factorise(k, -1, 0);
  EXPECT_EQ(reals.flag, -4);
  EXPECT_EQ(reals.error, reals.reals_needed);
  const Factorisation integers = factorise(k, 0, -1);
  EXPECT_EQ(integers.flag, -3);
  EXPECT_EQ(integers.error, integers.integers_needed);
  EXPECT_EQ(factorise(k, 5, 5).flag, 0) << "larger than asked is fine";
}

TEST(LdlKktSolver, ARankDeficientJacobianWithoutRegularisationIsReportedSingular) {
  KktSystem k = randomKkt(10, 14, 4, 9);
  // A fifth equality row, the first one again: the Jacobian loses rank and δc is zero.
  KktSystem twice;
  twice.blocks = {14, 5, 9};
  const int n = twice.blocks.dimension();
  twice.dense = Eigen::MatrixXd::Zero(n, n);
  const auto moved = [&](int i) { return i < 14 + 9 + 4 ? i : i + 1; };  // d rows move one down
  for (std::size_t e = 0; e < k.values.size(); ++e) twice.add(moved(k.irn[e] - 1), moved(k.icn[e] - 1), k.values[e]);
  const int first_equality = 14 + 9, copy = 14 + 9 + 4;
  for (std::size_t e = 0; e < k.values.size(); ++e)
    if (k.irn[e] - 1 == first_equality) twice.add(copy, k.icn[e] - 1 == first_equality ? copy : k.icn[e] - 1, k.values[e]);
  const Factorisation f = factorise(twice);
  EXPECT_EQ(f.flag, -5);
}

SolverResult minimumTime(LinearSolver solver) {
  IpoptOptions options;
  options.linear_solver = solver;
  return testing::solveDoubleIntegratorMinimumTime(options, 20);
}

TEST(LdlKktSolver, IpoptReachesTheSameOptimumWithEitherFactorisation) {
  const SolverResult ldl = minimumTime(LinearSolver::Ldl);
  const SolverResult mumps = minimumTime(LinearSolver::Mumps);
  ASSERT_EQ(ldl.status, SolveStatus::Optimal);
  ASSERT_EQ(mumps.status, SolveStatus::Optimal);
  EXPECT_NEAR(ldl.objective, 2.0, 1e-6) << "bang-bang over a distance of 1 with |a| <= 1: t = 2";
  EXPECT_NEAR(ldl.objective, mumps.objective, 1e-9);
  EXPECT_LE((ldl.primal - mumps.primal).lpNorm<Eigen::Infinity>(), 1e-6);
}

TEST(LdlKktSolver, ASolveTheLdlCannotEndIsSolvedAgainWithMumpsAndCountsBoth) {
  // x² <= -1: Ipopt's way to its verdict passes dual infeasibilities of 1e17, where a
  // factorisation without pivoting loses the step (a numerical failure); MUMPS reaches the
  // verdict of local infeasibility, and the result says what was solved twice.
  test_nlp::OneSquare infeasible(1.0, -1.0);
  IpoptOptions options;
  options.linear_solver = LinearSolver::Mumps;
  const SolverResult mumps = solveWithIpopt(infeasible, Eigen::VectorXd::Constant(1, 1.0), options);
  ASSERT_EQ(mumps.status, SolveStatus::LocalInfeasibility);
  options.linear_solver = LinearSolver::Ldl;
  const SolverResult both = solveWithIpopt(infeasible, Eigen::VectorXd::Constant(1, 1.0), options);
  EXPECT_EQ(both.status, SolveStatus::LocalInfeasibility);
  EXPECT_NE(both.solver_message.find("solved again with MUMPS"), std::string::npos) << both.solver_message;
  EXPECT_GT(both.iterations, mumps.iterations) << "both solves' iterations";
  // A solve the LDL' ends itself is not repeated.
  test_nlp::OneSquare feasible(1.0, 1.0);
  const SolverResult once = solveWithIpopt(feasible, Eigen::VectorXd::Constant(1, 0.5), options);
  EXPECT_EQ(once.status, SolveStatus::Optimal);
  EXPECT_NEAR(once.primal[0], -1.0, 1e-7);
  EXPECT_EQ(once.solver_message.find("MUMPS"), std::string::npos) << once.solver_message;
}

}  // namespace
}  // namespace atshift::ocp
