#pragma once
// A skip shift that swaps two or more element pairs at once (g→h: off-going a, b, ...,
// on-coming c, d, ...), made in stages through an intermediate gear i as a controller makes it
// (docs/model.md §17, "Skip shifts in stages"): first g→i, which releases some of the off-going
// elements and engages some of the on-coming ones while the rest of g's stay held, then i→h.
//
// The intermediate gear: a forward gear of the table, neither g nor h, whose engaged elements
// all belong to g or to h and include every element that both hold, whose |ratio| lies strictly
// between theirs (the engine speed moves one way through the shift), with g→i and i→h direct
// shifts (gear_table.hpp). Among several, the one whose larger stage swaps the fewest pairs, then
// the one whose ratio is nearest the geometric mean of g's and h's (the speed change split evenly).
//
// The problem: two inertia phases of min T (multi_phase_problem.hpp), each the inertia phase of
// its own stage's ShiftProblem (shift_problem.hpp, the paper's (26)) with its own dynamics,
// elements, capacities, slip directions, load limits and RK4 steps:
//   phase 0   g→i from g's start point (steady or quasi-steady, the whole shift's own), its end
//             free: x_0(T_0) is wherever the first stage synchronises;
//   junction  every on-coming slip of g→i zero at T_0 (the first pair locks), and
//                 x_1(0) = L·P·x_0(T_0)
//             with P the map into gear i's state at synchronisation (ShiftProblem::toTarget)
//             and L gear i's state lifted into i→h's coordinates (its off-going slips zero):
//             both linear maps of body speeds (w = G·q), so the switch is exact kinematics;
//   phase 1   i→h from the junction to h's end, the whole shift's (its steady point, or the
//             quasi-steady end at a free speed with a pedal).
//   objective min T_0 + T_1, the switch time free.
// Between the stages the elements held through the first stage's inertia phase hold with
// reactions within capacity (path rows of the stage), so an element that one phase would have
// had to slip in its friction direction to the end here holds, with a reaction of either sign.
//
// Lifted into the whole shift's coordinates (toWhole), a stage's state is a state of g→h's
// inertia phase whose elements locked in that stage do not slip; its control is the whole
// shift's with those elements at their reactions and the elements not acting in it at zero
// (wholeControl): the whole shift's dynamics then give the stage's (a test checks it), so a
// staged shift is reported, plotted and replayed as any shift g→h.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "atshift/ocp/multi_phase_problem.hpp"
#include "atshift/optimization/shift_problem.hpp"

namespace atshift {

/// Every gear that qualifies as `shift`'s intermediate gear, best first by the rule of the
/// header; none where the shift swaps one pair.
std::vector<int> intermediateGears(const Powertrain& powertrain, const Shift& shift);
/// The first of intermediateGears, or -1.
int intermediateGear(const Powertrain& powertrain, const Shift& shift);

/// "B3 B5 for K3 B4": the off-going elements and the on-coming ones a shift swaps.
std::string swappedElements(const Gearbox& gearbox, const Shift& shift);

class StagedShiftProblem {
 public:
  /// The stages of `whole` through gear `through` (intermediateGear, or any gear whose stages
  /// are direct shifts). Throws DomainError when they are not, when gear i has no steady (or
  /// quasi-steady) point at the scenario speed, or when the second stage's engine would end
  /// otherwise than the whole shift's (a power-off pedal shift through a power-on gear).
  StagedShiftProblem(const ShiftProblem& whole, int through);

  const ShiftProblem& whole() const { return whole_; }
  /// Stage 0 (g→i) and 1 (i→h).
  const ShiftProblem& stage(int k) const { return stages_[static_cast<std::size_t>(k)]; }
  int throughGear() const { return through_; }
  /// "7-6-3" by gear names.
  std::string label() const;
  /// The whole shift's inertia-phase state of stage k's state: x = toWhole(k)·x_k.
  const Eigen::MatrixXd& toWhole(int k) const { return to_whole_[static_cast<std::size_t>(k)]; }
  /// x_1(0) = switchMap()·x_0(T_0) at the switch (L·P of the header).
  const Eigen::MatrixXd& switchMap() const { return switch_map_; }
  /// The junction's rows: the first stage's on-coming slips zero, and the switch map.
  ocp::LinearJunction junction() const;
  /// The two phases of min T_0 + T_1. `longest` bounds each phase's duration from above where
  /// the caller's RK4 steps resolve no longer phases (infinite: the stage's durationUpper()).
  ocp::MultiPhaseProblem minTime(const ocp::MultipleShootingOptions& first, const ocp::MultipleShootingOptions& second,
                                 const std::array<double, 2>& longest) const;
  /// Linear guesses of the two phases, T_0 and T_1 long: g's start to gear i's point, gear i's
  /// point to h's end (consistent at the switch).
  std::array<ocp::GridTrajectory, 2> linearGuess(int intervals, const std::array<double, 2>& durations) const;
  /// The whole shift's control of stage k's control u_k at its state x_k: the fuel, the stage's
  /// slipping elements' torques, its locked elements that slip in the whole shift at their
  /// reactions (from `y_k`, stage k's outputs at (x_k, u_k)), the others zero.
  Eigen::VectorXd wholeControl(int k, const Eigen::VectorXd& u_k, const Eigen::Ref<const Eigen::VectorXd>& y_k) const;
  /// Per slipping element of stage k (its slipping() order), its index among the whole shift's.
  const std::vector<int>& slippingInWhole(int k) const { return slipping_in_whole_[static_cast<std::size_t>(k)]; }

 private:
  ShiftProblem whole_;
  std::array<ShiftProblem, 2> stages_;
  int through_ = -1;
  std::array<Eigen::MatrixXd, 2> to_whole_;
  Eigen::MatrixXd switch_map_;
  std::array<std::vector<int>, 2> slipping_in_whole_;
  /// Per whole slipping element, stage k's locked() index where the stage holds it, or -1.
  std::array<std::vector<int>, 2> locked_in_stage_;
};

}  // namespace atshift
