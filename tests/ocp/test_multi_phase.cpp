// MultiPhaseShooting: the multi-phase transcription's exact derivatives against finite
// differences, closed-form optima with known switch times, the one-phase case against
// MultipleShooting itself, allocation-free callbacks, and rejected input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/multi_phase_shooting.hpp"
#include "support/allocation_counter.hpp"
#include "support/nlp_finite_difference.hpp"
#include "support/toy_stages.hpp"

namespace atshift::ocp {
namespace {

using testing::Cart;
using testing::Cubic;
using testing::LinearStage;
using testing::ThreeState;

const double kNaN = std::numeric_limits<double>::quiet_NaN();

OcpProblem phaseProblem(std::shared_ptr<const StageFunction> stage, double u_bound) {
  OcpProblem p;
  const int nx = stage->nx(), nu = stage->nu();
  p.stage = std::move(stage);
  p.x_lower = Eigen::VectorXd::Constant(nx, -kInfinity);
  p.x_upper = Eigen::VectorXd::Constant(nx, kInfinity);
  p.u_lower = Eigen::VectorXd::Constant(nu, -u_bound);
  p.u_upper = Eigen::VectorXd::Constant(nu, u_bound);
  p.x_initial = Eigen::VectorXd::Constant(nx, kNaN);
  p.x_final = Eigen::VectorXd::Constant(nx, kNaN);
  return p;
}

// Three phases, nx = 2 → 3 → 1 and nu = 1 → 2 → 1: free, fixed and free durations; integrands,
// control-dependent, state-only and interior path constraints; junctions with non-identity
// maps, offsets, an extra end condition (a zero row of B) and a structurally zero entry of A.
MultiPhaseProblem threePhaseProblem() {
  MultiPhaseProblem mp;
  OcpProblem p0 = phaseProblem(std::make_shared<Cart>(0.3), 3.0);
  p0.x_initial = Eigen::Vector2d(0.0, 0.0);
  p0.time_weight = 0.7;
  p0.integrand = {{2, 0.5}, {3, 0.2}};
  p0.path_constraints = {{3, -5.0, 5.0}, {4, -4.0, 4.0, true}};
  p0.interior_node_constraints = {{1, -10.0, 10.0}};
  p0.t_final_lower = 0.5;
  p0.t_final_upper = 5.0;
  OcpProblem p1 = phaseProblem(std::make_shared<ThreeState>(), 2.0);
  p1.integrand = {{5, 0.3}, {3, 0.1}};
  p1.path_constraints = {{3, -5.0, 5.0}, {4, -3.0, 3.0, true}};
  p1.t_final_lower = p1.t_final_upper = 0.8;
  OcpProblem p2 = phaseProblem(std::make_shared<Cubic>(), 2.0);
  p2.x_final = Eigen::VectorXd::Constant(1, 1.0);
  p2.time_weight = 0.4;
  p2.integrand = {{1, 1.0}};
  p2.path_constraints = {{2, 0.0, 4.0, true}};
  p2.t_final_lower = 0.1;
  p2.t_final_upper = 3.0;
  mp.phases = {{p0, {4, 3}}, {p1, {3, 2}}, {p2, {4, 2}}};

  Eigen::MatrixXd P01(3, 2);
  P01 << 1.0, 0.5,  //
      -0.3, 2.0,    //
      0.7, 0.0;     // a zero: not in the Jacobian's pattern
  LinearJunction j01 = stateMap(P01, Eigen::Vector3d(0.1, -0.2, 0.3));
  j01.append(endCondition(Eigen::RowVector2d(1.0, -1.0), Eigen::VectorXd::Constant(1, 0.25), 3));
  Eigen::MatrixXd P12(1, 3);
  P12 << 1.0, 0.0, 2.0;  // s(0) = p + 2e + 0.5
  LinearJunction j12 = stateMap(P12, Eigen::VectorXd::Constant(1, 0.5));
  j12.append(endCondition(Eigen::RowVector3d(0.0, 1.0, -1.0), Eigen::VectorXd::Constant(1, 0.3), 1));
  mp.junctions = {j01, j12};
  mp.objective_scale = 2.5;
  return mp;
}

class MultiPhaseDerivatives : public ::testing::Test {
 protected:
  void SetUp() override {
    nlp = std::make_unique<MultiPhaseShooting>(threePhaseProblem());
    std::mt19937 generator(7);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    w = Eigen::VectorXd(nlp->numVariables());
    for (int i = 0; i < w.size(); ++i) w[i] = uniform(generator);
    nlp->setDuration(w, 0, 1.3);
    nlp->setDuration(w, 1, 0.8);
    nlp->setDuration(w, 2, 0.9);
    lambda = Eigen::VectorXd(nlp->numConstraints());
    for (int i = 0; i < lambda.size(); ++i) lambda[i] = uniform(generator);
  }
  std::unique_ptr<MultiPhaseShooting> nlp;
  Eigen::VectorXd w, lambda;
};

TEST_F(MultiPhaseDerivatives, GradientAndJacobianMatchCentralDifferences) {
  testing::DifferenceChecker checker("objective gradient and constraint Jacobian");
  testing::checkGradientAndJacobian(checker, *nlp, w, testing::gridScales(*nlp, nlp->unpack(w)));
  EXPECT_TRUE(checker.notVacuous());
}

TEST_F(MultiPhaseDerivatives, HessianOfLagrangianMatchesDifferencesOfItsGradient) {
  testing::DifferenceChecker checker("Hessian of the Lagrangian");
  testing::checkHessian(checker, *nlp, w, 0.8, lambda, testing::gridScales(*nlp, nlp->unpack(w)));
  EXPECT_TRUE(checker.notVacuous());
}

TEST_F(MultiPhaseDerivatives, LayoutIsThePhasesStackedWithEachJunctionAfterItsPhase) {
  ASSERT_EQ(nlp->phaseCount(), 3);
  int n = 0, m = 0;
  std::size_t jac = 0, hess = 0;
  for (int p = 0; p < 3; ++p) {
    const MultipleShooting& ms = nlp->phase(p);
    EXPECT_EQ(nlp->variableOffset(p), n);
    EXPECT_EQ(nlp->constraintOffset(p), m);
    EXPECT_EQ(nlp->stateIndex(p, 0), n);
    EXPECT_EQ(nlp->timeIndex(p, 1), n + ms.timeIndex(1));
    n += ms.numVariables();
    m += ms.numConstraints();
    jac += ms.jacobianRows().size();
    hess += ms.hessianRows().size();
    if (p < 2) {
      EXPECT_EQ(nlp->junctionRow(p), m);
      m += nlp->junction(p).rows();
    }
  }
  EXPECT_EQ(nlp->numVariables(), n);
  EXPECT_EQ(nlp->variableOffset(3), n);
  EXPECT_EQ(nlp->numConstraints(), m);
  EXPECT_EQ(nlp->junction(0).rows(), 4);
  EXPECT_EQ(nlp->junction(1).rows(), 2);
  // Only the nonzeros of A and B: junction 0 has 5 of 6 in A (P01 has a zero), 3 in B (−I) and
  // 2 in its end-condition row; junction 1 has 2 + 1 in its map row and 2 in its end condition.
  EXPECT_EQ(nlp->jacobianRows().size(), jac + (5 + 3 + 2) + (2 + 1 + 2));
  EXPECT_EQ(nlp->hessianRows().size(), hess);  // the junctions are linear
  // Banded: a junction row touches phase p's last state and phase p+1's first state only, which
  // are neighbours in w; every phase row touches its own phase's variables only.
  for (std::size_t k = 0; k < nlp->jacobianRows().size(); ++k) {
    const int r = nlp->jacobianRows()[k], c = nlp->jacobianCols()[k];
    for (int p = 0; p < 3; ++p) {
      if (r >= nlp->constraintOffset(p) && r < nlp->constraintOffset(p) + nlp->phase(p).numConstraints()) {
        EXPECT_GE(c, nlp->variableOffset(p));
        EXPECT_LT(c, nlp->variableOffset(p + 1));
      }
      if (p < 2 && r >= nlp->junctionRow(p) && r < nlp->junctionRow(p) + nlp->junction(p).rows()) {
        EXPECT_GE(c, nlp->stateIndex(p, nlp->phase(p).intervals()));
        EXPECT_LT(c, nlp->stateIndex(p + 1, 0) + nlp->phase(p + 1).problem().nx());
      }
    }
  }
  EXPECT_EQ(nlp->objectiveScale(), 2.5);
}

TEST_F(MultiPhaseDerivatives, JunctionRowsAreTheLinearMapAndTheirBoundsAreC) {
  Eigen::VectorXd g(nlp->numConstraints()), wl(nlp->numVariables()), wu(nlp->numVariables()),
      gl(nlp->numConstraints()), gu(nlp->numConstraints());
  nlp->constraints(w, g);
  nlp->bounds(wl, wu, gl, gu);
  for (int p = 0; p < 2; ++p) {
    const LinearJunction& j = nlp->junction(p);
    const Eigen::VectorXd x_end = w.segment(nlp->stateIndex(p, nlp->phase(p).intervals()), j.A.cols());
    const Eigen::VectorXd x_start = w.segment(nlp->stateIndex(p + 1, 0), j.B.cols());
    const Eigen::VectorXd expected = j.A * x_end + j.B * x_start;
    for (int r = 0; r < j.rows(); ++r) {
      EXPECT_NEAR(g[nlp->junctionRow(p) + r], expected[r], 1e-14) << "junction " << p << " row " << r;
      EXPECT_EQ(gl[nlp->junctionRow(p) + r], j.c[r]);
      EXPECT_EQ(gu[nlp->junctionRow(p) + r], j.c[r]);
    }
    // The phase's own rows are its MultipleShooting's.
    Eigen::VectorXd g_phase(nlp->phase(p).numConstraints());
    nlp->phase(p).constraints(w.segment(nlp->variableOffset(p), nlp->phase(p).numVariables()), g_phase);
    EXPECT_EQ(g.segment(nlp->constraintOffset(p), g_phase.size()), g_phase);
  }
  // A fixed duration fixes every copy of phase 1's duration; phase 0's end is free, its start fixed.
  for (int k = 0; k < nlp->phase(1).intervals(); ++k) {
    EXPECT_EQ(wl[nlp->timeIndex(1, k)], 0.8);
    EXPECT_EQ(wu[nlp->timeIndex(1, k)], 0.8);
  }
  EXPECT_EQ(wl[nlp->stateIndex(0, 0) + 1], 0.0);
  EXPECT_EQ(wu[nlp->stateIndex(0, 0) + 1], 0.0);
  EXPECT_EQ(wl[nlp->stateIndex(0, 4)], -kInfinity);
}

TEST_F(MultiPhaseDerivatives, PackUnpackAndSwitchTimes) {
  const std::vector<GridTrajectory> t = nlp->unpack(w);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[1].X.rows(), 3);
  EXPECT_EQ(t[1].U.rows(), 2);
  EXPECT_EQ(t[2].X.cols(), 5);
  EXPECT_EQ(nlp->pack(t), w);
  const Eigen::VectorXd s = nlp->switchTimes(w);
  ASSERT_EQ(s.size(), 2);
  EXPECT_DOUBLE_EQ(s[0], 1.3);
  EXPECT_DOUBLE_EQ(s[1], 1.3 + 0.8);
  EXPECT_DOUBLE_EQ(nlp->phaseStartTime(w, 3), 1.3 + 0.8 + 0.9);
  EXPECT_THROW(nlp->pack({t[0], t[1]}), std::invalid_argument);
}

TEST_F(MultiPhaseDerivatives, CallbacksAllocateNothing) {
  ASSERT_TRUE(testing::allocationCounterWorks());
  Eigen::VectorXd grad(nlp->numVariables()), g(nlp->numConstraints()), jac(nlp->jacobianRows().size()),
      hess(nlp->hessianRows().size());
  double sink = nlp->objective(w);  // first call: every buffer exists afterwards
  const long before = testing::heapAllocations();
  for (int k = 0; k < 3; ++k) {
    for (int p = 0; p < 3; ++p) w[nlp->stateIndex(p, 1)] += 1e-3;  // a new point in every phase: no cache hit
    sink += nlp->objective(w);
    nlp->objectiveGradient(w, grad);
    nlp->constraints(w, g);
    nlp->jacobianValues(w, jac);
    nlp->hessianValues(w, 1.0, lambda, hess);
  }
  EXPECT_EQ(testing::heapAllocations() - before, 0) << "callbacks allocated";
  EXPECT_TRUE(std::isfinite(sink + grad.sum() + g.sum() + jac.sum() + hess.sum()));
}

// One phase, no junction: the MultipleShooting of that phase, to the bit.
TEST(MultiPhaseShootingOnePhase, IsItsMultipleShootingBitForBit) {
  OcpProblem p = phaseProblem(std::make_shared<Cart>(0.3), 3.0);
  p.x_initial = Eigen::Vector2d(0.0, 0.0);
  p.x_final = Eigen::Vector2d(1.0, 0.0);
  p.time_weight = 0.7;
  p.integrand = {{2, 0.5}, {3, 0.2}};
  p.path_constraints = {{3, -5.0, 5.0}, {4, -4.0, 4.0, true}};
  p.interior_node_constraints = {{1, -10.0, 10.0}};
  p.t_final_lower = 0.5;
  p.t_final_upper = 5.0;
  p.objective_scale = 3.0;
  const MultipleShootingOptions options{6, 3};
  MultipleShooting single(p, options);
  MultiPhaseProblem mp;
  mp.phases = {{p, options}};
  mp.objective_scale = 3.0;
  MultiPhaseShooting multi(mp);

  const int n = single.numVariables(), m = single.numConstraints();
  ASSERT_EQ(multi.numVariables(), n);
  ASSERT_EQ(multi.numConstraints(), m);
  EXPECT_EQ(multi.jacobianRows(), single.jacobianRows());
  EXPECT_EQ(multi.jacobianCols(), single.jacobianCols());
  EXPECT_EQ(multi.hessianRows(), single.hessianRows());
  EXPECT_EQ(multi.hessianCols(), single.hessianCols());
  EXPECT_EQ(multi.objectiveScale(), single.objectiveScale());
  EXPECT_EQ(multi.switchTimes(Eigen::VectorXd::Zero(n)).size(), 0);

  std::mt19937 generator(11);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::VectorXd w(n), lambda(m);
  for (int i = 0; i < n; ++i) w[i] = uniform(generator);
  for (int i = 0; i < m; ++i) lambda[i] = uniform(generator);
  single.setDuration(w, 1.3);
  auto evaluate = [&](Nlp& nlp) {
    std::vector<Eigen::VectorXd> out = {Eigen::VectorXd(1), Eigen::VectorXd(n), Eigen::VectorXd(m),
                                        Eigen::VectorXd(nlp.jacobianRows().size()),
                                        Eigen::VectorXd(nlp.hessianRows().size()),
                                        Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(m),
                                        Eigen::VectorXd(m), Eigen::VectorXd(n)};
    out[0][0] = nlp.objective(w);
    nlp.objectiveGradient(w, out[1]);
    nlp.constraints(w, out[2]);
    nlp.jacobianValues(w, out[3]);
    nlp.hessianValues(w, 0.8, lambda, out[4]);
    nlp.bounds(out[5], out[6], out[7], out[8]);
    nlp.variableScale(out[9]);
    return out;
  };
  const auto a = evaluate(single), b = evaluate(multi);
  const char* names[] = {"objective", "gradient", "constraints", "Jacobian", "Hessian",
                         "w_lower", "w_upper", "g_lower", "g_upper", "scale"};
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].size(), b[k].size()) << names[k];
    // Bitwise (memcmp): EXPECT_EQ on doubles would also accept −0 == +0.
    EXPECT_EQ(std::memcmp(a[k].data(), b[k].data(), sizeof(double) * a[k].size()), 0) << names[k];
  }
}

TEST(MultiPhaseShootingOnePhase, SolvesLikeItsMultipleShooting) {
  // Minimum time from rest at 0 to rest at d with |a| <= u_max: T = 2·sqrt(d/u_max).
  const double d = 2.0, u_max = 1.5;
  OcpProblem p = phaseProblem(std::make_shared<Cart>(0.0), u_max);
  p.x_initial = Eigen::Vector2d(0.0, 0.0);
  p.x_final = Eigen::Vector2d(d, 0.0);
  p.time_weight = 1.0;
  p.t_final_lower = 0.1;
  p.t_final_upper = 20.0;
  const int N = 20;
  MultipleShooting single(p, {N, 2});
  MultiPhaseProblem mp;
  mp.phases = {{p, {N, 2}}};
  MultiPhaseShooting multi(mp);
  GridTrajectory guess;
  guess.X = Eigen::MatrixXd::Zero(2, N + 1);
  guess.X.row(0) = Eigen::RowVectorXd::LinSpaced(N + 1, 0.0, d);
  guess.X.row(1).setConstant(d / 3.0);
  guess.U = Eigen::MatrixXd::Zero(1, N);
  guess.t_final = 3.0;
  const SolverResult a = solveWithIpopt(single, single.pack(guess), IpoptOptions{});
  const SolverResult b = solveWithIpopt(multi, multi.pack({guess}), IpoptOptions{});
  ASSERT_EQ(a.status, SolveStatus::Optimal) << a.solver_message;
  EXPECT_EQ(b.status, a.status);
  EXPECT_EQ(b.iterations, a.iterations);
  EXPECT_EQ(b.objective, a.objective);
  EXPECT_EQ(b.primal, a.primal);
  EXPECT_NEAR(multi.duration(b.primal, 0), 2.0 * std::sqrt(d / u_max), 1e-6);
}

// ---- closed forms -----------------------------------------------------------------------

std::shared_ptr<const StageFunction> linear(const Eigen::MatrixXd& F, const Eigen::MatrixXd& G,
                                            const Eigen::VectorXd& e, const Eigen::MatrixXd& C = {},
                                            const Eigen::MatrixXd& D = {}) {
  const Eigen::Index ny = C.rows();
  return std::make_shared<LinearStage>(F, G, e, ny ? C : Eigen::MatrixXd(0, F.rows()), ny ? D : Eigen::MatrixXd(0, G.cols()));
}

// p' = v, v' = u: h = [v, u, u] (the last one, an output, for ∫u²).
std::shared_ptr<const StageFunction> doubleIntegrator() {
  Eigen::MatrixXd F(2, 2), G(2, 1), C = Eigen::MatrixXd::Zero(1, 2), D = Eigen::MatrixXd::Ones(1, 1);
  F << 0, 1, 0, 0;
  G << 0, 1;
  return linear(F, G, Eigen::Vector2d::Zero(), C, D);
}

GridTrajectory constantGuess(const Eigen::VectorXd& x, int nu, int N, double T) {
  GridTrajectory g;
  g.X = x.replicate(1, N + 1);
  g.U = Eigen::MatrixXd::Zero(nu, N);
  g.t_final = T;
  return g;
}

TEST(MultiPhaseClosedForm, AccelerateThenBrakeSwitchesAtTheClosedFormTime) {
  // Minimum time from rest at 0 to rest at d, phase 1 accelerating only (u ∈ [0, a1]) and
  // phase 2 braking only (u ∈ [−a2, 0]): v_max = sqrt(2·d·a1·a2/(a1 + a2)), T1 = v_max/a1,
  // T2 = v_max/a2. With d = 3, a1 = 2, a2 = 1: v_max = 2, T1 = 1, T2 = 2. Controls are constant
  // within each phase and the dynamics polynomial, so the discrete optimum is the continuous one.
  // Phase 2 once in the same coordinates (identity junction) and once in z = [v, d − p]
  // (permuted and shifted: z(0) = P·x(T1) + o, P = [[0, 1], [−1, 0]], o = [0, d]), which must
  // give the same switch.
  const double d = 3.0, a1 = 2.0, a2 = 1.0;
  const double v_max = std::sqrt(2.0 * d * a1 * a2 / (a1 + a2)), T1 = v_max / a1, T2 = v_max / a2;
  const int N = 10;
  for (const bool permuted : {false, true}) {
    SCOPED_TRACE(permuted ? "phase 2 in [v, d - p]" : "phase 2 in [p, v]");
    Eigen::MatrixXd F(2, 2), G(2, 1);
    F << 0, 1, 0, 0;
    G << 0, 1;
    OcpProblem p1 = phaseProblem(linear(F, G, Eigen::Vector2d::Zero()), 1.0);
    p1.u_lower[0] = 0.0;
    p1.u_upper[0] = a1;
    p1.x_initial = Eigen::Vector2d(0.0, 0.0);
    p1.time_weight = 1.0;
    p1.t_final_lower = 0.1;
    p1.t_final_upper = 20.0;
    Eigen::MatrixXd F2 = F, G2 = G;
    if (permuted) {
      F2 << 0, 0, -1, 0;  // v' = u, r' = −v
      G2 << 1, 0;
    }
    OcpProblem p2 = phaseProblem(linear(F2, G2, Eigen::Vector2d::Zero()), 1.0);
    p2.u_lower[0] = -a2;
    p2.u_upper[0] = 0.0;
    p2.x_final = permuted ? Eigen::Vector2d(0.0, 0.0) : Eigen::Vector2d(d, 0.0);
    p2.time_weight = 1.0;
    p2.t_final_lower = 0.1;
    p2.t_final_upper = 20.0;
    MultiPhaseProblem mp;
    mp.phases = {{p1, {N, 2}}, {p2, {N, 2}}};
    Eigen::MatrixXd P(2, 2);
    P << 0, 1, -1, 0;
    mp.junctions = {permuted ? stateMap(P, Eigen::Vector2d(0.0, d)) : continuity(2)};
    MultiPhaseShooting nlp(mp);
    const Eigen::Vector2d mid(d / 2, 1.0);
    const SolverResult r = solveWithIpopt(
        nlp, nlp.pack({constantGuess(mid, 1, N, 1.5), constantGuess(permuted ? Eigen::Vector2d(1.0, d / 2) : mid, 1, N, 1.5)}),
        IpoptOptions{});
    ASSERT_EQ(r.status, SolveStatus::Optimal) << r.solver_message;
    EXPECT_NEAR(nlp.switchTimes(r.primal)[0], T1, 1e-7);
    EXPECT_NEAR(nlp.duration(r.primal, 1), T2, 1e-7);
    EXPECT_NEAR(r.objective, T1 + T2, 1e-7);
    const std::vector<GridTrajectory> t = nlp.unpack(r.primal);
    EXPECT_NEAR(t[0].X(0, N), v_max * v_max / (2 * a1), 1e-7);  // position at the switch
    EXPECT_NEAR(t[0].X(1, N), v_max, 1e-7);
    for (int k = 0; k < N; ++k) {
      EXPECT_NEAR(t[0].U(0, k), a1, 1e-6) << "phase 1 interval " << k;
      EXPECT_NEAR(t[1].U(0, k), -a2, 1e-6) << "phase 2 interval " << k;
    }
    // Phase 2 on its own clock τ: p = p_s + v_max·τ − a2·τ²/2, v = v_max − a2·τ.
    for (int k = 0; k <= N; ++k) {
      const double tau = T2 * k / N, pos = v_max * v_max / (2 * a1) + v_max * tau - a2 * tau * tau / 2,
                   vel = v_max - a2 * tau;
      EXPECT_NEAR(t[1].X(0, k), permuted ? vel : pos, 1e-6) << "phase 2 node " << k;
      EXPECT_NEAR(t[1].X(1, k), permuted ? d - pos : vel, 1e-6) << "phase 2 node " << k;
    }
  }
}

TEST(MultiPhaseClosedForm, SlipPhaseThenLockedPhaseWithOneStateFewer) {
  // A synchronisation followed by a locked phase, as in a gearshift (nx = 2 → 1). Phase 1: two
  // inertias joined by a slipping clutch of torque u ∈ [0, 1], the first driven by a = 1:
  // ω1' = a − u, ω2' = u, from (2, 0). It ends when the slip is zero: junction row ω1 − ω2 = 0
  // (B = 0). Phase 2: locked, one speed ω (the common one: ω(0) = (ω1 + ω2)/2, a map of rank 1),
  // ω' = a/2 + w, w ∈ [−1.5, 1.5], to ω = 5, minimum total time.
  // The slip s = ω1 − ω2 obeys s' = a − 2u >= −1, so it closes at T1 >= 2, with u = 1 throughout;
  // ω1 + ω2 grows at a whatever u, so the locked phase starts at ω_s = (2 + a·T1)/2 and lasts
  // T2 = (5 − ω_s)/(a/2 + 1.5); dT/dT1 = 1 − (a/2)/(a/2 + 1.5) > 0, so the shortest slip phase
  // is optimal: T1 = 2, ω_s = 2, T2 = 1.5. On the common clock: ω1 = 2, ω2 = t on [0, 2], then
  // ω = 2 + 2·(t − 2) on [2, 3.5].
  const double a = 1.0;
  Eigen::MatrixXd G1(2, 1);
  G1 << -1, 1;
  OcpProblem p1 = phaseProblem(linear(Eigen::MatrixXd::Zero(2, 2), G1, Eigen::Vector2d(a, 0.0)), 1.0);
  p1.u_lower[0] = 0.0;
  p1.x_initial = Eigen::Vector2d(2.0, 0.0);
  p1.time_weight = 1.0;
  p1.t_final_lower = 0.1;
  p1.t_final_upper = 20.0;
  OcpProblem p2 = phaseProblem(linear(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1),
                                      Eigen::VectorXd::Constant(1, a / 2)),
                               1.5);
  p2.x_final = Eigen::VectorXd::Constant(1, 5.0);
  p2.time_weight = 1.0;
  p2.t_final_lower = 0.1;
  p2.t_final_upper = 20.0;
  const int N1 = 10, N2 = 6;
  MultiPhaseProblem mp;
  mp.phases = {{p1, {N1, 2}}, {p2, {N2, 2}}};
  LinearJunction sync = stateMap(Eigen::RowVector2d(0.5, 0.5), Eigen::VectorXd::Zero(1));
  sync.append(endCondition(Eigen::RowVector2d(1.0, -1.0), Eigen::VectorXd::Zero(1), 1));
  mp.junctions = {sync};
  MultiPhaseShooting nlp(mp);
  const SolverResult r = solveWithIpopt(
      nlp, nlp.pack({constantGuess(Eigen::Vector2d(2.0, 1.0), 1, N1, 1.0), constantGuess(Eigen::VectorXd::Constant(1, 3.0), 1, N2, 1.0)}),
      IpoptOptions{});
  ASSERT_EQ(r.status, SolveStatus::Optimal) << r.solver_message;
  EXPECT_NEAR(nlp.switchTimes(r.primal)[0], 2.0, 2e-7);
  EXPECT_NEAR(nlp.phaseStartTime(r.primal, 2), 3.5, 2e-7);
  const std::vector<GridTrajectory> t = nlp.unpack(r.primal);
  ASSERT_EQ(t[1].X.rows(), 1);
  for (int k = 0; k <= N1; ++k) {
    const double time = 2.0 * k / N1;
    EXPECT_NEAR(t[0].X(0, k), 2.0, 1e-6) << "phase 1 node " << k;
    EXPECT_NEAR(t[0].X(1, k), time, 1e-6) << "phase 1 node " << k;
  }
  for (int k = 0; k <= N2; ++k) {
    const double time = 2.0 + 1.5 * k / N2;
    EXPECT_NEAR(t[1].X(0, k), 2.0 + 2.0 * (time - 2.0), 1e-6) << "phase 2 node " << k;
  }
  for (int k = 0; k < N1; ++k) EXPECT_NEAR(t[0].U(0, k), 1.0, 1e-6) << "phase 1 interval " << k;
  for (int k = 0; k < N2; ++k) EXPECT_NEAR(t[1].U(0, k), 1.5, 1e-6) << "phase 2 interval " << k;
}

TEST(MultiPhaseClosedForm, FixedDurationMinimumEnergySplitInTwoMatchesOnePhase) {
  // min ∫u² over [0, 1] from (0, 0) to (1, 0), split at t = 0.5 into two fixed phases of 25
  // intervals each: the same grid as one phase of N = 50 (FixedTimeMinimumEnergyMatchesClosedForm),
  // so the same discrete optimum u_k = (6 − 12·t_k)/(1 − 1/N²) at the interval midpoints t_k,
  // cost 12/(1 − 1/N²), with the continuity junction in the middle.
  OcpProblem p1 = phaseProblem(doubleIntegrator(), 100.0);
  p1.integrand = {{2, 1.0}};
  p1.t_final_lower = p1.t_final_upper = 0.5;
  OcpProblem p2 = p1;
  p1.x_initial = Eigen::Vector2d(0.0, 0.0);
  p2.x_final = Eigen::Vector2d(1.0, 0.0);
  const int N = 50, Nh = N / 2;
  MultiPhaseProblem mp;
  mp.phases = {{p1, {Nh, 4}}, {p2, {Nh, 4}}};
  mp.junctions = {continuity(2)};
  MultiPhaseShooting nlp(mp);
  const SolverResult r = solveWithIpopt(
      nlp, nlp.pack({constantGuess(Eigen::Vector2d(0.25, 1.0), 1, Nh, 0.5), constantGuess(Eigen::Vector2d(0.75, 1.0), 1, Nh, 0.5)}),
      IpoptOptions{});
  ASSERT_EQ(r.status, SolveStatus::Optimal) << r.solver_message;
  const double discrete = 1.0 / (1.0 - 1.0 / (N * N));
  EXPECT_NEAR(r.objective, 12.0 * discrete, 1e-7);
  const std::vector<GridTrajectory> t = nlp.unpack(r.primal);
  for (int k = 0; k < N; ++k) {
    const double u = k < Nh ? t[0].U(0, k) : t[1].U(0, k - Nh);
    EXPECT_NEAR(u, (6.0 - 12.0 * (k + 0.5) / N) * discrete, 1e-7) << "interval " << k;
  }
  // At the switch the continuous optimum has p = 3t² − 2t³ = 1/2 and v = 6t − 6t² = 3/2. The
  // discrete one is symmetric about t = 1/2 (p = 1/2 exactly) and its v is the midpoint sum of
  // u_k, 3/2 times the discrete correction.
  EXPECT_NEAR(t[0].X(0, Nh), 0.5, 1e-8);
  EXPECT_NEAR(t[0].X(1, Nh), 1.5 * discrete, 1e-7);
}

TEST(MultiPhaseTotalDuration, FixesTheWholeHorizonWhileTheSwitchMovesToItsClosedFormTime) {
  // A double integrator from rest accelerates (|u| <= 1) in a first phase whose duration is the
  // cost, then coasts (u = 0) in a second, and must be at x = 1 when the whole horizon, fixed at
  // 2, ends. The shortest first phase accelerates at u = 1 throughout: x(2) = t1²/2 + t1·(2 − t1)
  // = 1 gives t1 = 2 − sqrt(2). RK4 is exact for this piecewise-constant control.
  OcpProblem accelerate = phaseProblem(doubleIntegrator(), 1.0);
  accelerate.time_weight = 1.0;
  accelerate.x_initial = Eigen::Vector2d(0.0, 0.0);
  accelerate.t_final_lower = 0.05;
  accelerate.t_final_upper = 1.95;
  OcpProblem coast = phaseProblem(doubleIntegrator(), 0.0);
  coast.x_final = Eigen::Vector2d(1.0, kNaN);
  coast.t_final_lower = 0.05;
  coast.t_final_upper = 1.95;
  const int N = 10;
  MultiPhaseProblem mp;
  mp.phases = {{accelerate, {N, 4}}, {coast, {N, 4}}};
  mp.junctions = {continuity(2)};
  mp.total_duration_lower = mp.total_duration_upper = 2.0;
  MultiPhaseShooting nlp(mp);
  ASSERT_EQ(nlp.totalDurationRow(), nlp.numConstraints() - 1);
  const Eigen::VectorXd w0 =
      nlp.pack({constantGuess(Eigen::Vector2d(0.2, 0.5), 1, N, 1.0), constantGuess(Eigen::Vector2d(0.7, 0.5), 1, N, 1.0)});
  const SolverResult r = solveWithIpopt(nlp, w0, IpoptOptions{});
  ASSERT_EQ(r.status, SolveStatus::Optimal) << r.solver_message;
  const double t1 = 2.0 - std::sqrt(2.0);
  EXPECT_NEAR(nlp.phaseStartTime(r.primal, 2), 2.0, 1e-9);
  EXPECT_NEAR(nlp.switchTimes(r.primal)[0], t1, 1e-7);
  const std::vector<GridTrajectory> t = nlp.unpack(r.primal);
  for (int k = 0; k < N; ++k) EXPECT_NEAR(t[0].U(0, k), 1.0, 1e-6) << "interval " << k;
  EXPECT_NEAR(t[0].X(1, N), t1, 1e-7);  // v(t1) = t1
  // Without the row the horizon is free: the coast runs to its upper bound 1.95 and the first
  // phase is shorter, t1²/2 + 1.95·t1 = 1.
  mp.total_duration_lower = -kInfinity;
  mp.total_duration_upper = kInfinity;
  MultiPhaseShooting free_total(mp);
  EXPECT_EQ(free_total.totalDurationRow(), -1);
  EXPECT_EQ(free_total.numConstraints(), nlp.numConstraints() - 1);
  const SolverResult shorter = solveWithIpopt(free_total, w0, IpoptOptions{});
  ASSERT_EQ(shorter.status, SolveStatus::Optimal) << shorter.solver_message;
  EXPECT_NEAR(free_total.switchTimes(shorter.primal)[0], -1.95 + std::sqrt(1.95 * 1.95 + 2.0), 1e-7);
}

TEST(MultiPhaseTotalDuration, ItsRowIsTheSumOfTheDurationsWithExactDerivativesAndItsBoundsAreChecked) {
  MultiPhaseProblem mp = threePhaseProblem();
  mp.total_duration_lower = 1.5;
  mp.total_duration_upper = 4.0;
  MultiPhaseShooting nlp(mp);
  std::mt19937 generator(11);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::VectorXd w(nlp.numVariables());
  for (int i = 0; i < w.size(); ++i) w[i] = uniform(generator);
  nlp.setDuration(w, 0, 1.3);
  nlp.setDuration(w, 1, 0.8);
  nlp.setDuration(w, 2, 0.9);
  Eigen::VectorXd g(nlp.numConstraints()), wl(nlp.numVariables()), wu(nlp.numVariables()), gl(nlp.numConstraints()),
      gu(nlp.numConstraints());
  nlp.constraints(w, g);
  nlp.bounds(wl, wu, gl, gu);
  const int row = nlp.totalDurationRow();
  ASSERT_GE(row, 0);
  EXPECT_NEAR(g[row], 1.3 + 0.8 + 0.9, 1e-14);
  EXPECT_EQ(gl[row], 1.5);
  EXPECT_EQ(gu[row], 4.0);
  testing::DifferenceChecker jacobian("gradient and Jacobian with the total-duration row");
  testing::checkGradientAndJacobian(jacobian, nlp, w, testing::gridScales(nlp, nlp.unpack(w)));
  EXPECT_TRUE(jacobian.notVacuous());
  Eigen::VectorXd lambda(nlp.numConstraints());
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = uniform(generator);
  testing::DifferenceChecker hessian("Hessian with the total-duration row");
  testing::checkHessian(hessian, nlp, w, 0.8, lambda, testing::gridScales(nlp, nlp.unpack(w)));
  EXPECT_TRUE(hessian.notVacuous());
  // Its entries: one per phase, on each duration's copy 0.
  int entries = 0;
  for (std::size_t k = 0; k < nlp.jacobianRows().size(); ++k)
    if (nlp.jacobianRows()[k] == row) {
      ++entries;
      bool a_duration = false;
      for (int p = 0; p < 3; ++p) a_duration = a_duration || nlp.jacobianCols()[k] == nlp.timeIndex(p);
      EXPECT_TRUE(a_duration) << nlp.jacobianCols()[k];
    }
  EXPECT_EQ(entries, 3);
  mp.total_duration_lower = 5.0;  // above the upper bound
  EXPECT_THROW(MultiPhaseShooting{mp}, std::invalid_argument);
}

TEST(LinearJunction, HelpersBuildTheDocumentedRows) {
  Eigen::MatrixXd P(1, 2);
  P << 0.5, 0.5;
  LinearJunction j = stateMap(P, Eigen::VectorXd::Constant(1, 0.7));  // y = P·x + 0.7
  j.append(endCondition(Eigen::RowVector2d(1.0, -1.0), Eigen::VectorXd::Constant(1, 0.2), 1));  // x0 − x1 = 0.2
  ASSERT_EQ(j.rows(), 2);
  const Eigen::Vector2d x(1.5, 1.3);
  const Eigen::VectorXd y = P * x + Eigen::VectorXd::Constant(1, 0.7);
  EXPECT_NEAR((j.A * x + j.B * y - j.c).cwiseAbs().maxCoeff(), 0.0, 1e-15);  // both rows hold
  EXPECT_EQ(j.B(1, 0), 0.0);
  const LinearJunction id = continuity(3);
  EXPECT_EQ(id.A, Eigen::MatrixXd::Identity(3, 3));
  EXPECT_EQ(id.B, -Eigen::MatrixXd::Identity(3, 3));
  EXPECT_EQ(id.c, Eigen::VectorXd::Zero(3));
  LinearJunction empty;
  empty.append(id);
  EXPECT_EQ(empty.A, id.A);
  EXPECT_THROW(j.append(continuity(3)), std::invalid_argument);  // 2 → 1 and 3 → 3 do not stack
}

// ---- rejected input ---------------------------------------------------------------------

void expectRejected(const MultiPhaseProblem& mp, const std::vector<std::string>& words) {
  try {
    MultiPhaseShooting nlp(mp);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    for (const std::string& w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what();
  }
}

TEST(MultiPhaseShootingInput, BadInputIsRejectedNamingWhatIsWrong) {
  expectRejected(MultiPhaseProblem{}, {"no phases"});
  const MultiPhaseProblem good = threePhaseProblem();
  EXPECT_NO_THROW(MultiPhaseShooting{good});

  MultiPhaseProblem mp = good;
  mp.junctions.pop_back();
  expectRejected(mp, {"3 phases need 2 junctions, got 1"});

  mp = good;  // A must have phase 0's nx = 2 columns
  mp.junctions[0].A = Eigen::MatrixXd::Ones(4, 3);
  expectRejected(mp, {"junction 0", "A has 3 columns", "phase 0 has nx = 2"});

  mp = good;  // B must have phase 2's nx = 1 column
  mp.junctions[1].B = Eigen::MatrixXd::Ones(2, 3);
  expectRejected(mp, {"junction 1", "B has 3 columns", "phase 2 has nx = 1"});

  mp = good;
  mp.junctions[1].c = Eigen::VectorXd::Zero(3);
  expectRejected(mp, {"junction 1", "same number of rows", "c has 3"});

  mp = good;
  mp.junctions[0].B(1, 1) = kNaN;
  expectRejected(mp, {"junction 0", "finite"});

  mp = good;
  mp.phases[1].problem.stage.reset();
  expectRejected(mp, {"phase 1", "no stage function"});

  mp = good;
  mp.phases[2].options.intervals = 0;
  expectRejected(mp, {"phase 2", "intervals"});
}

}  // namespace
}  // namespace atshift::ocp
