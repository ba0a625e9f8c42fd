// The layout of a shift's transcription (shift_transcription.hpp's shiftLayout, ocp's
// ShootingLayout and MultiPhaseLayout): where each variable sits in w, without building the
// transcription. Checked against the transcriptions themselves, for both ends, at road load and
// with a pedal: the same size, the same phase offsets, and each index meaning what the
// transcription says it means (MultipleShooting::variableMeaning).
#include "atshift/ocp/shooting_layout.hpp"
#include "atshift/optimization/shift_transcription.hpp"
#include "support/reference_powertrain.hpp"

namespace atshift {
namespace {

using testing::ReferencePowertrainTest;
using Meaning = ocp::MultipleShooting::Meaning;

// Each index of the layout has the transcription's meaning: x_k's entries, u_k's, and t_k.
void expectSameMeanings(const ocp::ShootingLayout& layout, const ocp::MultipleShooting& shooting) {
  ASSERT_EQ(layout.size(), shooting.numVariables());
  for (int k = 0; k <= layout.intervals; ++k)
    for (int i = 0; i < layout.nx; ++i) {
      const Meaning m = shooting.variableMeaning(layout.stateIndex(k) + i);
      EXPECT_EQ(m.kind, Meaning::State);
      EXPECT_EQ(m.interval, k);
      EXPECT_EQ(m.entry, i);
    }
  for (int k = 0; k < layout.intervals; ++k) {
    for (int i = 0; i < layout.nu; ++i) {
      const Meaning m = shooting.variableMeaning(layout.controlIndex(k) + i);
      EXPECT_EQ(m.kind, Meaning::Control);
      EXPECT_EQ(m.interval, k);
      EXPECT_EQ(m.entry, i);
    }
    EXPECT_EQ(shooting.variableMeaning(layout.timeIndex(k)).kind, Meaning::Duration);
  }
}

class ShiftLayout : public ReferencePowertrainTest {};

TEST_F(ShiftLayout, IsTheTranscriptionsOwnAtBothEndsWithAndWithoutAPedal) {
  ShiftSolveOptions options;
  options.intervals = 7;  // small: the check visits every index
  options.settle_intervals = 5;
  for (const std::optional<double> pedal : {std::optional<double>{}, std::optional<double>{0.5}}) {
    const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0, 0.0, pedal);
    for (const ShiftEnd end : {ShiftEnd::Steady, ShiftEnd::Sync}) {
      SCOPED_TRACE(std::string(toString(end)) + (pedal ? " end, pedal" : " end, road load"));
      ShiftPosing posing;
      posing.end = end;
      posing.duration_upper = problem.durationUpper();
      ShiftTranscription t = transcribeShift(problem, options, posing, ShiftObjective::MinTime, 0.0,
                                             problem.durationUpper(), 4);
      const ocp::MultiPhaseLayout layout = shiftLayout(problem, options, end);
      EXPECT_EQ(layout.size(), t.nlp().numVariables());
      if (end == ShiftEnd::Steady) {
        ASSERT_EQ(layout.phaseCount(), 1);
        expectSameMeanings(layout.phase(0), *t.single);
        continue;
      }
      ASSERT_EQ(layout.phaseCount(), 2);
      for (int p = 0; p < 2; ++p) {
        EXPECT_EQ(layout.offset(p), t.multi->variableOffset(p));
        expectSameMeanings(layout.phase(p), t.multi->phase(p));
      }
    }
  }
}

TEST_F(ShiftLayout, PacksAndUnpacksAsTheTranscriptionDoes) {
  ShiftSolveOptions options;
  options.intervals = 6;
  options.settle_intervals = 4;
  const ShiftProblem problem(*powertrain, shift("4", "5"), 15.0);
  ShiftPosing posing;
  posing.end = ShiftEnd::Sync;
  posing.duration_upper = problem.durationUpper();
  ShiftTranscription t =
      transcribeShift(problem, options, posing, ShiftObjective::MinTime, 0.0, problem.durationUpper(), 4);
  const ocp::MultiPhaseLayout layout = shiftLayout(problem, options, ShiftEnd::Sync);
  ocp::GridTrajectory inertia = problem.linearGuess(options.intervals, 0.2);
  ocp::GridTrajectory settle = problem.settleGuess(options.settle_intervals);
  inertia.X.setRandom();
  inertia.U.setRandom();
  settle.X.setRandom();
  settle.U.setRandom();
  settle.t_final = 0.3;
  const Eigen::VectorXd w = layout.pack({inertia, settle});
  EXPECT_EQ(w, t.multi->pack({inertia, settle}));
  ShiftSolution s;
  unpackShift(layout, w, s);
  EXPECT_EQ(s.grid.X, inertia.X);
  EXPECT_EQ(s.grid.U, inertia.U);
  EXPECT_EQ(s.settle_grid.X, settle.X);
  EXPECT_EQ(s.settle_grid.t_final, 0.3);
  // A trajectory of another grid is refused, not packed out of place.
  EXPECT_THROW(layout.pack({inertia}), std::invalid_argument);
  EXPECT_THROW(layout.phase(0).pack(settle), std::invalid_argument);
}

}  // namespace
}  // namespace atshift
