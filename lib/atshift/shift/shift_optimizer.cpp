#include "atshift/shift/shift_optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace atshift {

ShiftOptimizer::ShiftOptimizer(const ShiftProblem& problem, ShiftSolveOptions options)
    : problem_(problem), options_(std::move(options)) {}

ocp::GridTrajectory ShiftOptimizer::resample(const ocp::GridTrajectory& coarse, int intervals) {
  const int Nc = static_cast<int>(coarse.U.cols());
  ocp::GridTrajectory fine;
  fine.t_final = coarse.t_final;
  fine.X.resize(coarse.X.rows(), intervals + 1);
  fine.U.resize(coarse.U.rows(), intervals);
  for (int k = 0; k <= intervals; ++k) {
    const double s = static_cast<double>(k) * Nc / intervals;  // position on the coarse grid
    const int i = std::min(static_cast<int>(s), Nc - 1);
    const double a = s - i;
    fine.X.col(k) = (1.0 - a) * coarse.X.col(i) + a * coarse.X.col(i + 1);
  }
  for (int k = 0; k < intervals; ++k)
    fine.U.col(k) = coarse.U.col(std::min(static_cast<int>((k + 0.5) * Nc / intervals), Nc - 1));
  return fine;
}

int ShiftOptimizer::substepsFor(double duration) const {
  if (options_.substeps > 0) return options_.substeps;
  const double steps = duration / (options_.intervals * problem_.largestSafeStep());
  return std::max(ShiftSolveOptions::kMinimumSubsteps, static_cast<int>(std::ceil(steps)));
}

Eigen::VectorXd ShiftOptimizer::startFrom(const ShiftSolution* warm, double duration) const {
  ocp::GridTrajectory guess = warm ? warm->grid : problem_.linearGuess(options_.intervals, problem_.timeScale());
  if (guess.U.cols() != options_.intervals) guess = resample(guess, options_.intervals);
  if (duration > 0.0) guess.t_final = duration;
  // The layout of w does not depend on M or on the objective.
  ocp::MultipleShooting layout(problem_.ocp(ShiftObjective::MinTime), {options_.intervals, 1});
  return layout.pack(guess);
}

Eigen::VectorXd ShiftOptimizer::linearStart(double duration) const {
  const ocp::MultipleShooting layout(problem_.ocp(ShiftObjective::MinTime), {options_.intervals, 1});
  return layout.pack(problem_.linearGuess(options_.intervals, duration));
}

ShiftSolution ShiftOptimizer::solveOnce(ShiftObjective objective, double duration, int substeps, const Eigen::VectorXd& w0,
                                        const ocp::SolverResult* warm, int max_iterations, double max_seconds,
                                        const std::string& mu_strategy) {
  const int N = options_.intervals;
  const double safe = problem_.largestSafeStep();
  // A given M caps a free duration where its step would stop resolving the fastest mode.
  const double longest = options_.substeps > 0 ? N * substeps * safe : ocp::kInfinity;
  ocp::MultipleShooting nlp(problem_.ocp(objective, duration, longest), {N, substeps});
  ocp::IpoptOptions ipopt = options_.ipopt;
  ipopt.max_iterations = std::min(ipopt.max_iterations, max_iterations);
  ipopt.max_wall_time = std::min(ipopt.max_wall_time, max_seconds);
  if (!mu_strategy.empty()) ipopt.mu_strategy = mu_strategy;
  const bool same_structure = warm && warm->constraint_multipliers.size() == nlp.numConstraints();
  ipopt.warm_start = same_structure;
  ShiftSolution solution;
  solution.objective = objective;
  solution.substeps = substeps;
  if (ipopt.stop_requested && ipopt.stop_requested()) {
    // A stop was asked for (Ctrl-C): every further solve of a sweep or front ends at once.
    solution.solver.status = ocp::SolveStatus::Interrupted;
    solution.solver.primal = w0;
    solution.grid = nlp.unpack(w0);
    return solution;
  }
  solution.solver = ocp::solveWithIpopt(nlp, w0, ipopt, same_structure ? warm : nullptr);
  solution.grid = nlp.unpack(solution.solver.primal);
  evaluate(solution);
  const ocp::OcpProblem& p = nlp.problem();
  if (!solution.converged() && p.freeFinalTime() && p.t_final_upper < problem_.durationUpper()) {
    char text[300];
    std::snprintf(text, sizeof text,
                  "the duration was capped at %.4g s so that %d RK4 steps per interval resolve the fastest mode "
                  "(%.4g 1/s, largest safe step %.4g s); more substeps may make the shift feasible",
                  p.t_final_upper, substeps, problem_.fastestMode(), safe);
    solution.message = text;
  }
  if (solution.converged() && p.freeFinalTime()) {
    // A duration on one of its bounds is the bound's answer, not the shift's.
    const double t = solution.duration, tolerance = 1e-6;
    const bool low = t <= p.t_final_lower * (1.0 + tolerance), high = t >= p.t_final_upper * (1.0 - tolerance);
    if (low || high) {
      char text[300];
      if (low)
        std::snprintf(text, sizeof text, "the duration %.6g s sits on its lower bound (the time scale %.4g s / %g)", t,
                      problem_.timeScale(), ShiftProblem::kDurationRange);
      else if (p.t_final_upper < problem_.durationUpper())
        std::snprintf(text, sizeof text,
                      "the duration %.6g s sits on the longest that %d RK4 steps per interval resolve (largest safe step "
                      "%.4g s for the fastest mode, %.4g 1/s): more substeps needed",
                      t, substeps, safe, problem_.fastestMode());
      else
        std::snprintf(text, sizeof text, "the duration %.6g s sits on its upper bound (the time scale %.4g s x %g)", t,
                      problem_.timeScale(), ShiftProblem::kDurationRange);
      solution.solver.status = ocp::SolveStatus::AtArtificialBound;
      solution.message = text;
    }
  }
  return solution;
}

ShiftSolution ShiftOptimizer::solve(ShiftObjective objective, double duration, const Eigen::VectorXd& w0,
                                    const ocp::SolverResult* warm, int max_iterations, double max_seconds,
                                    const std::string& mu_strategy) {
  const int N = options_.intervals;
  const double safe = problem_.largestSafeStep();
  const bool fixed = objective == ShiftObjective::MinJerk;
  const double expected = fixed ? duration : w0[ocp::MultipleShooting(problem_.ocp(objective, duration), {N, 1}).timeIndex()];
  const int M = substepsFor(expected);
  if (fixed && duration / (N * M) > safe * (1.0 + 1e-12)) {
    char text[300];
    std::snprintf(text, sizeof text,
                  "RK4 step %.4g s (duration %.4g s / (%d intervals x %d substeps)) exceeds the largest safe step %.4g s "
                  "for the fastest mode of the shift (%.4g 1/s): use at least %d substeps",
                  duration / (N * M), duration, N, M, safe, problem_.fastestMode(),
                  static_cast<int>(std::ceil(duration / (N * safe))));
    throw UnsafeStepError(text);
  }
  ShiftSolution s = solveOnce(objective, duration, M, w0, warm, max_iterations, max_seconds, mu_strategy);
  // With M chosen here, a free duration longer than expected may need more steps: solve again
  // from the solution until the step resolves the fastest mode.
  for (int round = 0; round < 3 && options_.substeps == 0 && s.converged() && s.duration / (N * s.substeps) > safe; ++round)
    s = solveOnce(objective, duration, substepsFor(1.1 * s.duration), s.solver.primal, nullptr, max_iterations, max_seconds,
                  mu_strategy);
  return s;
}

ShiftSolution ShiftOptimizer::minTime(const ShiftSolution* warm) {
  const int limit = options_.ipopt.max_iterations;
  ShiftSolution s = solve(ShiftObjective::MinTime, 0.0, startFrom(warm, 0.0), nullptr, limit);
  if (s.converged() || warm || s.solver.status == ocp::SolveStatus::AtArtificialBound) return s;
  int attempts = 1;
  const Eigen::VectorXd last_iterate = s.solver.primal;
  const double T = problem_.timeScale();
  const std::vector<std::pair<Eigen::VectorXd, std::string>> ladder{
      {linearStart(T), "monotone"}, {last_iterate, ""}, {linearStart(0.5 * T), ""}, {linearStart(2.0 * T), ""}};
  for (const auto& [start, mu] : ladder) {
    ++attempts;
    s = solve(ShiftObjective::MinTime, 0.0, start, nullptr, limit, 1e6, mu);
    if (s.converged()) break;
  }
  s.attempts = attempts;
  return s;
}

ShiftSolution ShiftOptimizer::minJerk(double duration, const ShiftSolution* warm) {
  const ocp::SolverResult* duals = warm && warm->objective == ShiftObjective::MinJerk ? &warm->solver : nullptr;
  return solve(ShiftObjective::MinJerk, duration, startFrom(warm, duration), duals, options_.ipopt.max_iterations);
}

ShiftSolution ShiftOptimizer::zeroJerk(const ShiftSolution* warm) {
  return solve(ShiftObjective::ZeroJerk, 0.0, startFrom(warm, 0.0), nullptr, options_.zero_jerk_max_iterations,
               options_.zero_jerk_max_seconds);
}

ShiftSolution ShiftOptimizer::endOfFront(const ShiftSolution& min_time, std::string* definition) {
  const double T0 = min_time.duration;
  const double tolerance = options_.jerk_tolerance_relative * std::max(min_time.jerk_integral, 1e-12);
  // A smooth shift a little longer than min T is the best start for zero-jerk.
  ShiftSolution upper = minJerk(T0 * 1.05, &min_time);
  double hi = T0 * 1.05;
  for (int grow = 0; grow < 6 && !(upper.converged() && upper.jerk_integral <= tolerance); ++grow) {
    hi = T0 + 2.0 * (hi - T0);
    upper = minJerk(hi, &upper);
  }
  ShiftSolution zero = zeroJerk(&upper);
  if (zero.converged() && zero.jerk_integral <= tolerance && zero.duration <= hi * (1.0 + 1e-9)) {
    *definition = "zero-jerk";
    return zero;
  }
  // Bisection over warm-started min-jerk solves for the shortest duration below the tolerance.
  double lo = T0;
  ShiftSolution best = upper;
  for (int step = 0; step < options_.bisection_steps; ++step) {
    const double mid = 0.5 * (lo + hi);
    ShiftSolution trial = minJerk(mid, &best);
    if (trial.converged() && trial.jerk_integral <= tolerance) {
      hi = mid;
      best = std::move(trial);
    } else {
      lo = mid;
    }
  }
  char text[160];
  std::snprintf(text, sizeof text, "min-jerk below tolerance (%.3g, %.0e of the min-T jerk; zero-jerk %s)", tolerance,
                options_.jerk_tolerance_relative, ocp::toString(zero.solver.status));
  *definition = text;
  return best;
}

TradeOffFront ShiftOptimizer::tradeOff(int points, const std::function<void(const std::string&)>& progress) {
  TradeOffFront front;
  auto tell = [&](const std::string& what, const ShiftSolution& s) {
    if (!progress || s.solver.status == ocp::SolveStatus::Interrupted) return;
    char line[200];
    std::snprintf(line, sizeof line, "%-10s T = %.5f s  sync %.5f s  A = %-10.4g  %s %s, %d iterations, %.2f s",
                  what.c_str(), s.duration, s.sync_time, s.jerk_integral, toString(s.objective),
                  ocp::toString(s.solver.status), s.solver.iterations, s.solver.wall_time);
    progress(line);
  };
  front.min_time = minTime();
  tell("min T", front.min_time);
  if (!front.min_time.converged()) return front;
  ShiftSolution end = endOfFront(front.min_time, &front.end_definition);
  tell("end", end);
  const double T0 = front.min_time.duration, T1 = end.duration;
  front.points.push_back(front.min_time);
  const ShiftSolution* previous = &front.min_time;
  for (int i = 1; i + 1 < points; ++i) {
    const double T = T0 + (T1 - T0) * i / (points - 1);
    front.points.push_back(minJerk(T, previous));
    previous = &front.points.back();
    tell("point " + std::to_string(i), front.points.back());
  }
  front.points.push_back(end);
  front.complete = std::all_of(front.points.begin(), front.points.end(), [](const ShiftSolution& s) { return s.converged(); });
  // Knee: farthest from the chord between the normalised end points.
  const double A0 = front.points.front().jerk_integral, A1 = front.points.back().jerk_integral;
  double best = -1.0;
  for (std::size_t i = 0; i < front.points.size(); ++i) {
    const double x = (front.points[i].duration - T0) / std::max(T1 - T0, 1e-12);
    const double y = (front.points[i].jerk_integral - A1) / std::max(A0 - A1, 1e-12);
    const double distance = (1.0 - x - y) / std::sqrt(2.0);  // below the chord from (0,1) to (1,0)
    if (distance > best) {
      best = distance;
      front.compromise = static_cast<int>(i);
    }
  }
  return front;
}

void ShiftOptimizer::evaluate(ShiftSolution& solution) const {
  const PowertrainPhaseModel& m = problem_.model();
  const ocp::GridTrajectory& g = solution.grid;
  const int N = static_cast<int>(g.U.cols()), M = solution.substeps;
  const int nx = m.nx(), s = m.state().s;
  const PhaseOutputs& out = m.outputs();
  solution.duration = g.t_final;
  solution.jerk_integral = 0.0;
  solution.dissipated_energy.assign(s, 0.0);
  solution.peak_reaction.assign(out.L, 0.0);
  SampledTrajectory& tr = solution.trajectory;
  const int samples = N * M + 1;
  tr.t.assign(samples, 0.0);
  tr.x.resize(nx, samples);
  tr.u.resize(m.nu(), samples);
  tr.y.resize(m.ny(), samples);
  PhaseModelData data = m.createData();
  const double h = g.t_final / (N * M);
  // The same RK4 steps as the NLP, with quadratures of jerk² and of each element's power.
  const int nq = 1 + s;
  auto rhs = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& dx, Eigen::VectorXd& dq) {
    m.calc(data, x, u, TableBounds::Extend);
    dx = data.values.head(nx);
    dq[0] = std::pow(data.values[nx + out.jerk()], 2);
    for (int k = 0; k < s; ++k) dq[1 + k] = data.values[nx + out.dissipatedPower(k)];
    for (int l = 0; l < out.L; ++l)
      solution.peak_reaction[l] = std::max(solution.peak_reaction[l], std::abs(data.values[nx + out.reactionTorque(l)]));
  };
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq), k1(nx), k2(nx), k3(nx), k4(nx), q1(nq), q2(nq), q3(nq), q4(nq);
  int sample = 0;
  for (int k = 0; k < N; ++k) {
    Eigen::VectorXd x = g.X.col(k);
    const Eigen::VectorXd u = g.U.col(k);
    for (int step = 0; step < M; ++step) {
      m.calc(data, x, u, TableBounds::Extend);
      tr.t[sample] = (k * M + step) * h;
      tr.x.col(sample) = x;
      tr.u.col(sample) = u;
      tr.y.col(sample) = data.values.tail(m.ny());
      ++sample;
      rhs(x, u, k1, q1);
      rhs(x + 0.5 * h * k1, u, k2, q2);
      rhs(x + 0.5 * h * k2, u, k3, q3);
      rhs(x + h * k3, u, k4, q4);
      x += (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4);
      q += (h / 6.0) * (q1 + 2 * q2 + 2 * q3 + q4);
    }
  }
  const Eigen::VectorXd x_end = g.X.col(N), u_end = g.U.col(N - 1);
  m.calc(data, x_end, u_end, TableBounds::Extend);
  tr.t[sample] = g.t_final;
  tr.x.col(sample) = x_end;
  tr.u.col(sample) = u_end;
  tr.y.col(sample) = data.values.tail(m.ny());
  solution.jerk_integral = q[0];
  for (int k = 0; k < s; ++k) solution.dissipated_energy[k] = q[1 + k];
  solution.settling_time = g.t_final;
  solution.sync_time = synchronisationTime(tr, m, static_cast<int>(problem_.shift().off_going.size()));
}

double ShiftOptimizer::synchronisationTime(const SampledTrajectory& tr, const PowertrainPhaseModel& m, int off_going) {
  const PhaseOutputs& out = m.outputs();
  const int samples = static_cast<int>(tr.t.size());
  double sync = 0.0;
  for (int k = off_going; k < m.state().s; ++k) {
    const auto slip = tr.y.row(out.slip(k));
    const double band = ShiftSolution::kSyncSlipFraction * std::abs(slip[0]);
    // The last sample outside the band; the slip enters it for good between that sample and the next.
    int last = -1;
    for (int i = samples - 1; i >= 0; --i)
      if (std::abs(slip[i]) > band) {
        last = i;
        break;
      }
    double t = 0.0;
    if (last >= 0 && last + 1 < samples) {
      const double a = std::abs(slip[last]) - band, b = std::abs(slip[last + 1]) - band;  // a > 0 >= b
      t = tr.t[last] + (tr.t[last + 1] - tr.t[last]) * a / (a - b);
    } else if (last + 1 >= samples) {
      t = tr.t.back();
    }
    sync = std::max(sync, t);
  }
  return sync;
}

}  // namespace atshift
