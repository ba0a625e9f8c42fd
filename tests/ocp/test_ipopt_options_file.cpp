// Ipopt reads ./ipopt.opt by itself whenever one is there; atshift reads an options file only
// when the caller names one (IpoptOptions::options_file), so a stray file changes nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "support/double_integrator.hpp"

namespace atshift::ocp {
namespace {

// The minimum time of the double integrator without drag over a distance of 1 with |a| <= 1.
SolverResult solveMinimumTime(const IpoptOptions& options) { return testing::solveDoubleIntegratorMinimumTime(options, 10); }

class InTemporaryDirectory : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/atshift-ipopt-opt-XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    directory_ = pattern;
    ASSERT_NE(::getcwd(previous_, sizeof previous_), nullptr);
    ASSERT_EQ(::chdir(directory_.c_str()), 0);
    std::ofstream("ipopt.opt") << "max_iter 1\n";  // would stop any solve at once
  }
  void TearDown() override {
    std::remove((directory_ + "/ipopt.opt").c_str());
    std::remove((directory_ + "/bad.opt").c_str());
    ASSERT_EQ(::chdir(previous_), 0);
    ::rmdir(directory_.c_str());
  }
  std::string directory_;
  char previous_[4096] = {};
};

TEST_F(InTemporaryDirectory, AStrayIpoptOptIsNotRead) {
  const SolverResult r = solveMinimumTime(IpoptOptions{});
  EXPECT_EQ(r.status, SolveStatus::Optimal) << r.solver_message;
  EXPECT_GT(r.iterations, 1);
}

TEST_F(InTemporaryDirectory, ANamedOptionsFileIsReadAndOverrides) {
  IpoptOptions options;
  options.options_file = directory_ + "/ipopt.opt";
  EXPECT_EQ(checkIpoptOptionsFile(options.options_file), "");
  const SolverResult r = solveMinimumTime(options);
  EXPECT_EQ(r.status, SolveStatus::MaximumIterations) << r.solver_message;
  EXPECT_EQ(r.iterations, 1);
}

TEST_F(InTemporaryDirectory, AMissingOrBadOptionsFileIsReportedNotIgnored) {
  EXPECT_NE(checkIpoptOptionsFile(directory_ + "/no-such.opt").find("cannot read"), std::string::npos);
  std::ofstream(directory_ + "/bad.opt") << "no_such_option 3\n";
  EXPECT_NE(checkIpoptOptionsFile(directory_ + "/bad.opt").find("rejects"), std::string::npos);
}

}  // namespace
}  // namespace atshift::ocp
