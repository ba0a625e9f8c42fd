// NLP and whole solves (issue 5, part 3): the time in atshift's callbacks per Ipopt iteration,
// the 1-2 min-T solve on the reference powertrain for N = 25 … 800 (wall time, iterations,
// callback share, peak memory), the 8-point trade-off front, and the 1-2 under pressure control
// (issue 13).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <memory>
#include <string>

#include "atshift/core/allocator_policy.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/actuated_shift_optimizer.hpp"
#include "atshift/optimization/shift_optimizer.hpp"

namespace atshift {
namespace {

const std::string kPowertrain = std::string(ATSHIFT_GEARBOX_DIR) + "/a40g-hauler.yaml";

struct Reference {
  Reference()
      : powertrain(loadPowertrain(kPowertrain)),
        table(powertrain.gearTable()),
        one_two(powertrain, *table.findUpshift(powertrain.gearbox(), "1", "2"), 6.0) {}
  Powertrain powertrain;
  GearTable table;
  ShiftProblem one_two;
};

Reference& reference() {
  static Reference r;
  return r;
}

double peakResidentMegabytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

/// A solve's Ipopt iterations, its wall and callback times, the callbacks' share and their time
/// per iteration.
void solverCounters(benchmark::State& state, const ocp::SolverResult& solver) {
  state.counters["iterations"] = solver.iterations;
  state.counters["solve_s"] = solver.wall_time;
  state.counters["callback_s"] = solver.callback_time;
  state.counters["callback_share"] = solver.callback_time / solver.wall_time;
  state.counters["callback_ms_per_iteration"] = 1e3 * solver.callback_time / std::max(1, solver.iterations);
  // Ipopt's own work (its linear algebra above all) per iteration: the solve less the callbacks.
  state.counters["ipopt_ms_per_iteration"] = 1e3 * (solver.wall_time - solver.callback_time) / std::max(1, solver.iterations);
}

// One Ipopt iteration's worth of callbacks at a new point: f, ∇f, g, J, ∇²L.
void BM_CallbacksPerIteration(benchmark::State& state) {
  const ShiftProblem& problem = reference().one_two;
  const int N = static_cast<int>(state.range(0));
  ocp::MultipleShooting nlp(problem.ocp(ShiftObjective::MinTime), {N, 4});
  Eigen::VectorXd w = nlp.pack(problem.linearGuess(N, 0.25));
  Eigen::VectorXd grad(nlp.numVariables()), g(nlp.numConstraints()), jac(nlp.jacobianRows().size()),
      hess(nlp.hessianRows().size()), lambda = Eigen::VectorXd::Ones(nlp.numConstraints());
  double sink = 0.0;
  for (auto _ : state) {
    w[nlp.timeIndex()] += 1e-9;  // defeat the cache: a new point every iteration
    sink += nlp.objective(w);
    nlp.objectiveGradient(w, grad);
    nlp.constraints(w, g);
    nlp.jacobianValues(w, jac);
    nlp.hessianValues(w, 1.0, lambda, hess);
    benchmark::DoNotOptimize(sink);
  }
  state.counters["variables"] = nlp.numVariables();
  state.counters["constraints"] = nlp.numConstraints();
}
BENCHMARK(BM_CallbacksPerIteration)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

// Args: N, and the KKT factorisation (0 MUMPS, 1 the LDL' of ocp/ldl_kkt_solver.hpp).
void BM_MinTimeSolve(benchmark::State& state) {
  const ShiftProblem& problem = reference().one_two;
  ShiftSolveOptions options;
  options.intervals = static_cast<int>(state.range(0));
  options.ipopt.linear_solver = state.range(1) ? ocp::LinearSolver::Ldl : ocp::LinearSolver::Mumps;
  ShiftOptimizer optimizer(problem, options);
  ShiftSolution solution;
  for (auto _ : state) solution = optimizer.minTime();
  if (!solution.converged()) state.SkipWithError("min-T solve did not converge");
  solverCounters(state, solution.solver);
  state.counters["duration_s"] = solution.duration;
  state.counters["peak_rss_MB"] = peakResidentMegabytes();
}
BENCHMARK(BM_MinTimeSolve)
    ->ArgsProduct({{25, 50, 100, 200, 400, 800}, {0, 1}})
    ->ArgNames({"N", "ldl"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_TradeOffFront(benchmark::State& state) {
  const ShiftProblem& problem = reference().one_two;
  ShiftOptimizer optimizer(problem, {});
  TradeOffFront front;
  for (auto _ : state) front = optimizer.tradeOff(8);
  if (!front.complete) state.SkipWithError("front incomplete");
  int iterations = 0;
  for (const ShiftSolution& s : front.points) iterations += s.solver.iterations;
  state.counters["points"] = static_cast<double>(front.points.size());
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_TradeOffFront)->Unit(benchmark::kMillisecond)->Iterations(1);

// The 1-2 under pressure control (issue 13): min T over fill (10 intervals), torque (20) and inertia
// (50) phases on the actuated reference powertrain, from the torque-controlled min T (whose
// solve is counted in the wall time but not in the Ipopt figures, which are the actuated solve's).
void BM_ActuatedMinTimeSolve(benchmark::State& state) {
  static const Powertrain actuated = loadPowertrain(std::string(ATSHIFT_GEARBOX_DIR) + "/a40g-hauler-actuated.yaml");
  const ShiftProblem shift(actuated, *actuated.gearTable().findUpshift(actuated.gearbox(), "1", "2"), 6.0);
  const ActuatedShiftProblem problem(shift);
  const ActuatedShiftOptimizer optimizer(problem, ActuatedShiftSolveOptions{});
  ActuatedShiftSolution solution;
  for (auto _ : state) solution = optimizer.minTime();
  if (!solution.converged()) state.SkipWithError("actuated min-T solve did not converge");
  solverCounters(state, solution.solver);
  state.counters["attempts"] = solution.attempts;
  state.counters["total_iterations"] = solution.total_iterations;
  state.counters["total_solve_s"] = solution.total_solve_time;
  state.counters["duration_s"] = solution.duration;
  state.counters["intervals"] = 0.0;
  for (const ocp::GridTrajectory& phase : solution.phases) state.counters["intervals"] += static_cast<double>(phase.U.cols());
}
BENCHMARK(BM_ActuatedMinTimeSolve)->Unit(benchmark::kMillisecond)->Iterations(1);

// Min T under pressure control over eight shifts of the actuated hauler at road load, up and
// down (ActuatedShiftOptimizer::minTime's two attempts, docs/model.md §19). Arg: index into the
// table below.
void BM_ActuatedMinTimeShifts(benchmark::State& state) {
  struct Case {
    const char *from, *to;
    double speed_kmh;
  };
  static const Case cases[] = {{"1", "2", 6.0}, {"2", "3", 8.0},  {"3", "4", 10.0}, {"4", "5", 15.0},
                               {"5", "6", 20.0}, {"2", "1", 6.0}, {"3", "2", 8.0},  {"6", "5", 15.0}};
  static const Powertrain actuated = loadPowertrain(std::string(ATSHIFT_GEARBOX_DIR) + "/a40g-hauler-actuated.yaml");
  const Case& c = cases[state.range(0)];
  const ShiftProblem shift(actuated, *actuated.gearTable().findShift(actuated.gearbox(), c.from, c.to), c.speed_kmh);
  const ActuatedShiftProblem problem(shift);
  ActuatedShiftSolution solution;
  for (auto _ : state) solution = ActuatedShiftOptimizer(problem, ActuatedShiftSolveOptions{}).minTime();
  state.SetLabel(std::string(c.from) + "-" + c.to + " at " + std::to_string(c.speed_kmh).substr(0, 4) + " km/h");
  state.counters["converged"] = solution.converged() ? 1.0 : 0.0;
  state.counters["attempts"] = solution.attempts;
  state.counters["total_iterations"] = solution.total_iterations;
  state.counters["total_solve_s"] = solution.total_solve_time;
  state.counters["duration_s"] = solution.duration;
  state.counters["torque_controlled_s"] = solution.torque_controlled_duration;
}
BENCHMARK(BM_ActuatedMinTimeShifts)->DenseRange(0, 7)->Unit(benchmark::kMillisecond)->Iterations(1);

// The sweep's hardest min-T cases from nothing (issue 10): converter near stall, where min T's
// ladder needs more than its first attempt (7-8 at 1.8 and 8.7 km/h, 6-7 at 1.6 km/h; their
// attempts: benchmarks/RESULTS.md, "Cost of the stage-point constraints"). Arg: index into the
// table below.
void BM_HardMinTime(benchmark::State& state) {
  struct Case {
    const char *from, *to;
    double speed_kmh;
  };
  static const Case cases[] = {{"7", "8", 1.8}, {"7", "8", 8.7}, {"6", "7", 1.6}};
  const Case& c = cases[state.range(0)];
  const Reference& r = reference();
  const ShiftProblem problem(r.powertrain, *r.table.findUpshift(r.powertrain.gearbox(), c.from, c.to), c.speed_kmh);
  ShiftSolution solution;
  for (auto _ : state) solution = ShiftOptimizer(problem, {}).minTime();
  if (!solution.converged()) state.SkipWithError("min-T solve did not converge");
  state.SetLabel(std::string(c.from) + "-" + c.to + " at " + std::to_string(c.speed_kmh).substr(0, 3) + " km/h");
  state.counters["attempts"] = solution.attempts;
  state.counters["last_iterations"] = solution.solver.iterations;
  state.counters["duration_s"] = solution.duration;
  state.counters["time_scales"] = solution.duration / problem.timeScale();
}
BENCHMARK(BM_HardMinTime)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace atshift

// As in the CLI (apps/main.cpp): freed memory stays in the process, so that MUMPS's workspace is
// not page-faulted in again at every factorisation.
int main(int argc, char** argv) {
  atshift::keepFreedMemoryInProcess();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
