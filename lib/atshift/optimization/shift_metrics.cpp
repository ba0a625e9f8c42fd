#include "atshift/optimization/shift_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "atshift/optimization/grid_replay.hpp"

namespace atshift {

void evaluateShift(const ShiftProblem& problem, ShiftSolution& solution, ShiftTranscription& transcription) {
  const PowertrainDynamics& m = problem.model();
  const ocp::GridTrajectory& g = solution.grid;
  const bool settles = solution.settle_grid.U.cols() > 0;
  const int s = m.state().s;
  const OutputLayout& out = m.outputs();
  solution.duration = g.t_final;
  solution.jerk_integral = solution.settle_jerk_integral = 0.0;
  solution.dissipated_energy.assign(s, 0.0);
  solution.peak_reaction.assign(out.L, 0.0);
  solution.settle_peak_reaction.assign(settles ? problem.targetModel().outputs().L : 0, 0.0);
  SampledTrajectory& tr = solution.trajectory;
  const int N0 = static_cast<int>(g.U.cols()), M0 = solution.substeps;
  const int N1 = static_cast<int>(solution.settle_grid.U.cols()), M1 = solution.settle_substeps;
  const int samples = N0 * M0 + (settles ? N1 * M1 : 0) + 1;
  tr.t.assign(samples, 0.0);
  tr.x.resize(m.nx(), samples);
  tr.u.resize(m.nu(), samples);
  tr.y.resize(m.ny(), samples);
  PowertrainDynamicsData data = m.createData();
  int sample = 0;
  // The NLP's own RK4 steps, phase by phase (MultipleShooting::visitSteps), with quadratures
  // of jerk² and of each element's power by the steps' weights; `record` stores a sample in the
  // inertia phase's layout.
  auto integrate = [&](ocp::MultipleShooting& phase, const Eigen::Ref<const Eigen::VectorXd>& w,
                       const PowertrainDynamics& model, const ocp::GridTrajectory& grid, double t0,
                       const std::function<void(double, const Eigen::VectorXd&, const Eigen::VectorXd&)>& record,
                       bool last) {
    const int nx = model.nx(), N = static_cast<int>(grid.U.cols());
    const int jerk = nx + model.outputs().jerk();
    const bool powers = &model == &m;  // the settle phase has no slipping element
    double jerk_integral = 0.0;
    Eigen::VectorXd u(model.nu());
    phase.visitSteps(w, [&](const ocp::MultipleShooting::Step& step) {
      u = step.u;
      record(t0 + step.t, *step.x, u);
      for (int i = 0; i < 4; ++i) {
        const Eigen::VectorXd& h = *step.h[i];
        const double weight = step.length * step.kWeights[i];
        jerk_integral += weight * h[jerk] * h[jerk];
        if (powers)
          for (int k = 0; k < s; ++k) solution.dissipated_energy[k] += weight * h[nx + model.outputs().dissipatedPower(k)];
      }
    });
    if (last) record(t0 + grid.t_final, grid.X.col(N), grid.U.col(N - 1));
    solution.jerk_integral += jerk_integral;
    if (!powers) solution.settle_jerk_integral += jerk_integral;
  };
  auto store = [&](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
    m.calc(data, x, u, TableBounds::Extend);
    tr.t[sample] = t;
    tr.x.col(sample) = x;
    tr.u.col(sample) = u;
    tr.y.col(sample) = data.values.tail(m.ny());
    for (int l = 0; l < out.L; ++l)
      solution.peak_reaction[l] = std::max(solution.peak_reaction[l], std::abs(tr.y(out.reactionTorque(l), sample)));
    ++sample;
  };
  const Eigen::VectorXd& w = solution.solver.primal;
  if (transcription.single) {
    integrate(*transcription.single, w, m, g, 0.0, store, true);
  } else {
    ocp::MultiPhaseShooting& multi = *transcription.multi;
    integrate(multi.phase(0), w.segment(multi.stateIndex(0, 0), multi.phase(0).numVariables()), m, g, 0.0, store,
              !settles);
  }
  if (settles) {
    // The target gear's samples in the inertia phase's layout: its state from the body speeds,
    // the off-going torques zero (released) and the on-coming ones their holding torques.
    const PowertrainDynamics& target = problem.targetModel();
    PowertrainDynamicsData gear = target.createData();
    const int n_off = static_cast<int>(problem.shift().off_going.size());
    auto store_settle = [&](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
      target.calc(gear, x, u, TableBounds::Extend);
      Eigen::VectorXd us = Eigen::VectorXd::Zero(m.nu());
      us[0] = u[0];
      for (int l = 0; l < target.outputs().L; ++l) {
        const double reaction = gear.values[target.nx() + target.outputs().reactionTorque(l)];
        solution.settle_peak_reaction[l] = std::max(solution.settle_peak_reaction[l], std::abs(reaction));
        for (int k = n_off; k < s; ++k)
          if (target.locked()[l] == m.slipping()[k]) us[1 + k] = reaction;
      }
      store(t, problem.shiftState(x), us);
    };
    ocp::MultiPhaseShooting& multi = *transcription.multi;
    integrate(multi.phase(1), w.segment(multi.stateIndex(1, 0), multi.phase(1).numVariables()), target,
              solution.settle_grid, g.t_final, store_settle, true);
  }
  solution.loads = shiftLoads(m, tr);
  solution.settling_time = g.t_final + (settles ? solution.settle_grid.t_final : 0.0);
  solution.sync_time = settles ? g.t_final : synchronisationTime(tr, m, static_cast<int>(problem.shift().off_going.size()));
  replayShift(problem, solution);
}

void replayShift(const ShiftProblem& problem, ShiftSolution& solution) {
  GridReplay replay = replayAgainstNodes(problem, solution.grid);
  solution.replay_negative_dissipation = std::move(replay.negative_dissipation);
  solution.replay_state_error = replay.state_error;
  solution.replay_message = std::move(replay.message);
}

double synchronisationTime(const SampledTrajectory& tr, const PowertrainDynamics& m, int off_going) {
  const OutputLayout& out = m.outputs();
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
