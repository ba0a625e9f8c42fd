#include "atshift/optimization/staged_shift_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "atshift/core/thread_cpu_clock.hpp"
#include "atshift/ocp/multi_phase_shooting.hpp"
#include "atshift/optimization/grid_replay.hpp"

namespace atshift {
namespace {

std::unique_ptr<ocp::MultiPhaseShooting> transcribe(const StagedShiftProblem& problem, const ShiftSolveOptions& options,
                                                    const std::array<int, 2>& M) {
  // A given M caps each stage where its step stops resolving the fastest mode.
  const std::array<double, 2> longest{longestForGivenSubsteps(problem.stage(0), options),
                                      longestForGivenSubsteps(problem.stage(1), options)};
  return std::make_unique<ocp::MultiPhaseShooting>(
      problem.minTime({options.intervals, M[0]}, {options.intervals, M[1]}, longest));
}

/// The whole shift's grid on `N` uniform intervals from its samples: states linear between
/// samples, each interval's control the sample's at or before its midpoint.
ocp::GridTrajectory uniformGrid(const SampledTrajectory& tr, int N) {
  const double T = tr.t.back();
  ocp::GridTrajectory g;
  g.t_final = T;
  g.X.resize(tr.x.rows(), N + 1);
  g.U.resize(tr.u.rows(), N);
  auto before = [&](double t) {
    const auto it = std::upper_bound(tr.t.begin(), tr.t.end(), t);
    return std::clamp(static_cast<int>(it - tr.t.begin()) - 1, 0, static_cast<int>(tr.t.size()) - 2);
  };
  for (int j = 0; j <= N; ++j) {
    const double t = T * j / N;
    const int i = before(t);
    const double span = tr.t[i + 1] - tr.t[i];
    const double a = span > 0.0 ? std::clamp((t - tr.t[i]) / span, 0.0, 1.0) : 0.0;
    g.X.col(j) = (1.0 - a) * tr.x.col(i) + a * tr.x.col(i + 1);
  }
  for (int j = 0; j < N; ++j) g.U.col(j) = tr.u.col(before(T * (j + 0.5) / N));
  return g;
}

/// Metrics, samples and the replay of a solve (the header's "result" and "replay").
void evaluate(const StagedShiftProblem& problem, ocp::MultiPhaseShooting& nlp, ShiftSolution& s, bool with_replay) {
  const std::array<ocp::GridTrajectory, 2>& grids = s.stages.grids;
  const ShiftProblem& whole = problem.whole();
  const PowertrainDynamics& m = whole.model();
  const OutputLayout& out = m.outputs();
  const int S = m.state().s;
  s.dissipated_energy.assign(S, 0.0);
  s.peak_reaction.assign(out.L, 0.0);
  s.jerk_integral = s.settle_jerk_integral = 0.0;
  std::vector<double> t;
  std::vector<Eigen::VectorXd> xs, us, ys;
  PowertrainDynamicsData whole_data = m.createData();
  auto record = [&](int k, double time, const Eigen::VectorXd& x_k, const Eigen::VectorXd& u_k,
                    const Eigen::Ref<const Eigen::VectorXd>& y_k) {
    const Eigen::VectorXd x = problem.toWhole(k) * x_k, u = problem.wholeControl(k, u_k, y_k);
    m.calc(whole_data, x, u, TableBounds::Extend);
    Eigen::VectorXd y = whole_data.values.tail(m.ny());
    // The stage's jerk: the whole shift's would hold a locked element's reaction constant over
    // the step, while the stage's dynamics move it with the state.
    y[out.jerk()] = y_k[problem.stage(k).model().outputs().jerk()];
    for (int l = 0; l < out.L; ++l) s.peak_reaction[l] = std::max(s.peak_reaction[l], std::abs(y[out.reactionTorque(l)]));
    t.push_back(time);
    xs.push_back(x);
    us.push_back(u);
    ys.push_back(std::move(y));
  };
  double t0 = 0.0;
  for (int k = 0; k < 2; ++k) {
    const PowertrainDynamics& sm = problem.stage(k).model();
    const int nx = sm.nx(), jerk = nx + sm.outputs().jerk();
    const std::vector<int>& in_whole = problem.slippingInWhole(k);
    ocp::MultipleShooting& phase = nlp.phase(k);
    const Eigen::Ref<const Eigen::VectorXd> w = s.solver.primal.segment(nlp.variableOffset(k), phase.numVariables());
    Eigen::VectorXd u;
    phase.visitSteps(w, [&](const ocp::MultipleShooting::Step& step) {
      u = step.u;
      record(k, t0 + step.t, *step.x, u, step.h[0]->tail(sm.ny()));
      for (int i = 0; i < 4; ++i) {
        const Eigen::VectorXd& h = *step.h[i];
        const double weight = step.length * step.kWeights[i];
        s.jerk_integral += weight * h[jerk] * h[jerk];
        for (std::size_t j = 0; j < in_whole.size(); ++j)
          s.dissipated_energy[in_whole[j]] += weight * h[nx + sm.outputs().dissipatedPower(static_cast<int>(j))];
      }
    });
    t0 += grids[k].t_final;
    if (k == 1) {
      PowertrainDynamicsData data = sm.createData();
      const int N = static_cast<int>(grids[1].U.cols());
      sm.calc(data, grids[1].X.col(N), grids[1].U.col(N - 1), TableBounds::Extend);
      record(1, t0, grids[1].X.col(N), grids[1].U.col(N - 1), data.values.tail(sm.ny()));
    }
  }
  SampledTrajectory& tr = s.trajectory;
  tr.t = t;
  tr.x.resize(m.nx(), static_cast<Eigen::Index>(t.size()));
  tr.u.resize(m.nu(), tr.x.cols());
  tr.y.resize(m.ny(), tr.x.cols());
  for (std::size_t i = 0; i < t.size(); ++i) {
    tr.x.col(static_cast<Eigen::Index>(i)) = xs[i];
    tr.u.col(static_cast<Eigen::Index>(i)) = us[i];
    tr.y.col(static_cast<Eigen::Index>(i)) = ys[i];
  }
  s.duration = s.settling_time = t0;
  s.stages.through_gear = problem.throughGear();
  s.sync_time = ShiftOptimizer::synchronisationTime(tr, m, static_cast<int>(whole.shift().off_going.size()));
  s.loads = shiftLoads(m, tr);
  s.grid = uniformGrid(tr, static_cast<int>(grids[0].U.cols()));
  s.settle_grid = ocp::GridTrajectory{};
  // Each stage replayed in its own dynamics, the second from the switch state (not for a failed
  // solve, which is no result: its CPU is the budget's).
  s.replay_negative_dissipation.assign(S, 0.0);
  s.replay_state_error = 0.0;
  s.replay_message.clear();
  for (int k = 0; k < 2 && with_replay; ++k) {
    const ShiftProblem& stage = problem.stage(k);
    const Eigen::VectorXd start = grids[k].X.col(0);
    const GridReplay replay = replayAgainstNodes(stage, grids[k], k == 0 ? nullptr : &start);
    for (std::size_t j = 0; j < replay.negative_dissipation.size(); ++j)
      s.replay_negative_dissipation[problem.slippingInWhole(k)[j]] += replay.negative_dissipation[j];
    s.replay_state_error = std::isnan(replay.state_error) ? replay.state_error : std::max(s.replay_state_error, replay.state_error);
    if (!replay.message.empty()) s.replay_message += (s.replay_message.empty() ? "stage " : "; stage ") + stage.label() + ": " + replay.message;
  }
}

/// A stage's duration on one of its own bounds: the bound's answer (the message), or "".
std::string onABound(const StagedShiftProblem& problem, const ocp::MultiPhaseShooting& nlp,
                     const std::array<ocp::GridTrajectory, 2>& grids) {
  for (int k = 0; k < 2; ++k) {
    const ocp::OcpProblem& p = nlp.phase(k).problem();
    const double T = grids[k].t_final, tolerance = 1e-6;
    if (T <= p.t_final_lower * (1.0 + tolerance) || T >= p.t_final_upper * (1.0 - tolerance)) {
      char text[240];
      std::snprintf(text, sizeof text, "stage %s's duration %.6g s sits on a bound of [%.4g, %.4g] s",
                    problem.stage(k).label().c_str(), T, p.t_final_lower, p.t_final_upper);
      return text;
    }
  }
  return "";
}

}  // namespace

ShiftSolution minTimeInStages(const StagedShiftProblem& problem, const ShiftSolveOptions& options, double max_cpu_seconds) {
  const double started = threadCpuSeconds();
  const int N = options.intervals;
  std::array<double, 2> expected{problem.stage(0).timeScale(), problem.stage(1).timeScale()};
  std::array<int, 2> M{substepsFor(problem.stage(0), options, expected[0]), substepsFor(problem.stage(1), options, expected[1])};
  std::unique_ptr<ocp::MultiPhaseShooting> nlp = transcribe(problem, options, M);
  const std::array<ocp::GridTrajectory, 2> guess = problem.linearGuess(N, expected);
  Eigen::VectorXd w0 = nlp->pack({guess[0], guess[1]});
  ShiftSolution s;
  s.objective = ShiftObjective::MinTime;
  s.attempts = 0;
  auto run = [&](const Eigen::VectorXd& start, bool plain) {
    ocp::IpoptOptions ipopt = options.ipopt;
    if (!plain) {  // min T's restarts (ShiftOptimizer::minTimeFromLadder): no pivoting, the monotone barrier
      ipopt.mumps_pivot_tolerance = 0.0;
      ipopt.mu_strategy = "monotone";
    }
    if (max_cpu_seconds > 0.0) ipopt.max_cpu_time = std::min(ipopt.max_cpu_time, max_cpu_seconds - (threadCpuSeconds() - started));
    if (!(ipopt.max_cpu_time > 0.0)) return false;
    s.solver = ocp::solveWithIpopt(*nlp, start, ipopt);
    ++s.attempts;
    s.total_iterations += s.solver.iterations;
    s.total_solve_time += s.solver.wall_time;
    s.total_cpu_time += s.solver.cpu_time;
    return true;
  };
  if (run(w0, true) && !s.converged() && s.solver.status != ocp::SolveStatus::Interrupted) run(w0, false);
  if (s.attempts == 0) {  // the budget was spent before Ipopt could start: nothing to evaluate
    s.solver.status = ocp::SolveStatus::MaximumTime;
    s.message = "the time budget was spent before the stages could be solved";
    return s;
  }
  // The solution's own durations decide the RK4 steps (shift_problem.hpp's rule).
  for (int round = 0; round < 3 && s.converged() && options.substeps == 0; ++round) {
    const std::vector<ocp::GridTrajectory> grids = nlp->unpack(s.solver.primal);
    std::array<int, 2> needed{substepsFor(problem.stage(0), options, grids[0].t_final),
                              substepsFor(problem.stage(1), options, grids[1].t_final)};
    if (needed == M) break;
    const bool more = needed[0] > M[0] || needed[1] > M[1];
    for (int k = 0; k < 2; ++k)
      if (needed[k] > M[k]) needed[k] = substepsFor(problem.stage(k), options, 1.1 * grids[k].t_final);
    const ShiftSolution kept = s;
    const std::array<int, 2> kept_M = M;
    M = needed;
    std::unique_ptr<ocp::MultiPhaseShooting> finer = transcribe(problem, options, M);
    const Eigen::VectorXd start = finer->pack(grids);
    std::swap(nlp, finer);
    if (!run(start, true) || (!s.converged() && !more)) {  // fewer steps that fail: keep the converged solution
      ShiftSolution spent = std::move(s);  // its totals include the failed round's cost
      s = kept;
      s.attempts = spent.attempts;
      s.total_iterations = spent.total_iterations;
      s.total_solve_time = spent.total_solve_time;
      s.total_cpu_time = spent.total_cpu_time;
      M = kept_M;
      std::swap(nlp, finer);
      break;
    }
  }
  s.substeps = std::max(M[0], M[1]);
  const bool usable = s.converged();
  std::vector<ocp::GridTrajectory> grids = nlp->unpack(s.solver.primal);
  s.stages.grids = {std::move(grids[0]), std::move(grids[1])};
  evaluate(problem, *nlp, s, usable);
  if (usable) {
    // A pedal shift's end holds the fuel branch of its reference end (quasi_steady_end.hpp); an
    // end speed that takes it onto the other is no end of this problem (ShiftOptimizer::solve
    // solves the one phase again on the other branch; the stages do not yet).
    const ocp::GridTrajectory& second = s.stages.grids[1];
    const std::string fuel = problem.stage(1).endFuelProblem(second.X.col(second.X.cols() - 1));
    const std::string bound = onABound(problem, *nlp, s.stages.grids);
    if (!fuel.empty()) {
      s.solver.status = ocp::SolveStatus::NumericalFailure;
      s.message = fuel + " (the stages keep the branch of the reference end)";
    } else if (!bound.empty()) {
      s.solver.status = ocp::SolveStatus::AtArtificialBound;
      s.message = bound;
    }
  }
  if (s.converged() || s.solver.status == ocp::SolveStatus::AtArtificialBound) {
    const Gearbox& box = problem.whole().powertrain().gearbox();
    char text[400];
    std::snprintf(text, sizeof text,
                  "in stages through gear %s: %s (%s) synchronises at %.4g s, then %s (%s) reaches the end at %.4g s",
                  box.gears[problem.throughGear()].name.c_str(), problem.stage(0).label().c_str(),
                  swappedElements(box, problem.stage(0).shift()).c_str(), s.stages.switchTime(),
                  problem.stage(1).label().c_str(), swappedElements(box, problem.stage(1).shift()).c_str(), s.duration);
    s.message = text + (s.message.empty() ? std::string() : "; " + s.message);
  }
  // The grid's one-phase layout: what a neighbouring cell's solve starts from
  // (ShiftOptimizer::startFrom); the two phases' multipliers belong to no such layout.
  s.solver.primal = ocp::ShootingLayout{problem.whole().model().nx(), problem.whole().model().nu(), N}.pack(s.grid);
  s.solver.constraint_multipliers.resize(0);
  s.solver.lower_bound_multipliers.resize(0);
  s.solver.upper_bound_multipliers.resize(0);
  return s;
}

}  // namespace atshift
