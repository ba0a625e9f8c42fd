#pragma once
// The metrics of a solved shift (ShiftSolution), computed on the RK4 steps its NLP took
// (MultipleShooting::visitSteps), so that they are the transcription's own values:
//
//   duration        t_f (the inertia phase), settling_time = T_0 (+ T_1 with a settle phase)
//   jerk integral   ∫(da/dt)² dt by the RK4 weights of each step's stages, per phase
//   dissipation     E_k = ∫ −tau_k·slip_k dt per slipping element (the dissipated-power output)
//   peak reactions  max |reaction| per locked element, per phase
//   loads           shift_loads.hpp, from the samples
//   synchronisation synchronisationTime below
// and the replay of its controls by the simulator (grid_replay.hpp): the friction law between
// the nodes, where the NLP imposes it only at its RK4 points.

#include "atshift/optimization/shift_solution.hpp"
#include "atshift/optimization/shift_transcription.hpp"

namespace atshift {

/// Fills `solution`'s metrics and samples from its primal point and grids (any objective).
void evaluateShift(const ShiftProblem& problem, ShiftSolution& solution, ShiftTranscription& transcription);

/// ShiftSolution::replay_negative_dissipation, replay_state_error and replay_message.
void replayShift(const ShiftProblem& problem, ShiftSolution& solution);

/// The synchronisation time of a sampled trajectory (ShiftSolution::sync_time): the last time an
/// on-coming slip (the model's slipping elements after the first `off_going`) enters the band of
/// kSyncSlipFraction of its start for good, linear between samples.
double synchronisationTime(const SampledTrajectory& trajectory, const PowertrainDynamics& model, int off_going);

}  // namespace atshift
