// How Ipopt's KKT systems are factorised changes what the solves cost, not the optimum.
//
// MUMPS's workspace head room (ocp::IpoptOptions::mumps_mem_percent) changes what MUMPS
// allocates, not what it computes: the sanitizer build runs with a smaller head room than the
// normal build, and this is what makes its results stand for the normal build's. The same shift
// solved with Ipopt's default head room and with the sanitizer build's takes the same iterations
// to the same iterate, bit for bit. With a head room so small that MUMPS runs short (Ipopt then
// enlarges it and factorises again) the iterations are the same and the iterate differs only in
// its last digits.
//
// The LDL' of ldl_kkt_solver.hpp (ocp::LinearSolver::Ldl) reaches the MUMPS solve's optimum: min
// T's duration to 1e-9 and its iterate to 1e-6, min jerk's jerk integral to 1e-5.
#include <gtest/gtest.h>

#include "atshift/optimization/solve_shift.hpp"
#include "support/reference_powertrain.hpp"

namespace atshift {
namespace {

class KktFactorisations : public testing::ReferencePowertrainTest {};

TEST_F(KktFactorisations, MumpssHeadRoomChangesNeitherTheIterationsNorTheIterate) {
  const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0);
  ShiftRequest request;
  request.objective = ShiftObjective::MinTime;
  request.options.intervals = 20;
  request.options.ipopt.linear_solver = ocp::LinearSolver::Mumps;
  std::vector<ShiftResult> results;
  const std::vector<int> head_rooms = {1000, 100, 1};
  for (int percent : head_rooms) {
    request.options.ipopt.mumps_mem_percent = percent;
    results.push_back(solveShift(problem, request));
  }
  const ShiftResult& reference = results.front();
  ASSERT_EQ(reference.status, ShiftStatus::Optimal);
  ASSERT_TRUE(reference.torque.has_value());
  for (std::size_t i = 1; i < results.size(); ++i) {
    SCOPED_TRACE("mumps_mem_percent " + std::to_string(head_rooms[i]));
    const ShiftResult& other = results[i];
    ASSERT_EQ(other.status, reference.status);
    ASSERT_TRUE(other.torque.has_value());
    EXPECT_EQ(other.statistics.total_iterations, reference.statistics.total_iterations);
    EXPECT_EQ(other.timing.duration, reference.timing.duration);  // exactly
    const Eigen::VectorXd& w = other.torque->solver.primal;
    const Eigen::VectorXd& w_ref = reference.torque->solver.primal;
    ASSERT_EQ(w.size(), w_ref.size());
    const double scale = w_ref.cwiseAbs().maxCoeff();
    if (head_rooms[i] >= 100)
      EXPECT_EQ((w - w_ref).cwiseAbs().maxCoeff(), 0.0);
    else
      EXPECT_LE((w - w_ref).cwiseAbs().maxCoeff(), 1e-12 * scale);
  }
}

TEST_F(KktFactorisations, LdlReachesMumpssOptimum) {
  const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0);
  for (ShiftObjective objective : {ShiftObjective::MinTime, ShiftObjective::MinJerk}) {
    ShiftRequest request;
    request.objective = objective;
    request.duration = 0.3;
    request.options.intervals = 20;
    request.options.ipopt.linear_solver = ocp::LinearSolver::Mumps;
    const ShiftResult mumps = solveShift(problem, request);
    request.options.ipopt.linear_solver = ocp::LinearSolver::Ldl;
    const ShiftResult ldl = solveShift(problem, request);
    SCOPED_TRACE(objective == ShiftObjective::MinTime ? "min T" : "min jerk");
    ASSERT_EQ(mumps.status, ShiftStatus::Optimal);
    ASSERT_EQ(ldl.status, ShiftStatus::Optimal);
    ASSERT_TRUE(ldl.torque.has_value() && mumps.torque.has_value());
    EXPECT_EQ(ldl.torque->solver.solver_message.find("MUMPS"), std::string::npos) << "solved by the LDL' itself";
    EXPECT_NEAR(ldl.timing.duration, mumps.timing.duration, 1e-9 * mumps.timing.duration);
    // Min jerk's optimum is flat along controls that barely move the jerk: its value agrees to
    // the solver's tolerance, its iterate need not.
    EXPECT_NEAR(ldl.torque->jerk_integral, mumps.torque->jerk_integral, 1e-5 * mumps.torque->jerk_integral);
    if (objective != ShiftObjective::MinTime) continue;
    const Eigen::VectorXd& w = ldl.torque->solver.primal;
    const Eigen::VectorXd& w_ref = mumps.torque->solver.primal;
    ASSERT_EQ(w.size(), w_ref.size());
    EXPECT_LE((w - w_ref).cwiseAbs().maxCoeff(), 1e-6 * w_ref.cwiseAbs().maxCoeff());
  }
}

}  // namespace
}  // namespace atshift
