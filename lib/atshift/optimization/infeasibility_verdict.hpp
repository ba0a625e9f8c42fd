#pragma once
// The evidence behind a verdict of infeasibility for a shift (docs/model.md §17, "Verdicts"):
// a closed-form condition checked before any solve, and the names of what a minimum-violation
// problem (ocp/elastic_nlp.hpp) finds must give.
//
// Ends that no gear holds: at a steady end every engaged element of the gear carries its reaction
// of the gear's statics (docs/model.md §7, §12), |R_e| <= C_e. Where the start's or the target's
// steady point needs more, no shift of any duration starts or ends there: the element would slip
// (the shift problem bounds the held elements' reactions by their capacities along the whole
// trajectory, and the target gear's holding after t_f is the same statics).
//
// The minimum-violation problem's items are rows and bounds of the shift's multiple-shooting
// transcription: named here in the powertrain's terms (the element, the state, the limit), with
// the time at which they hold on the minimum-violation point's clock.

#include <string>

#include "atshift/ocp/elastic_nlp.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/optimization/shift_problem.hpp"

namespace atshift {

/// "" when both end points hold within the capacities; otherwise which element, where, how much
/// and its capacity, for instance "K3 must hold 1265 N·m at gear 2's steady point at 6 km/h (the
/// shift's end), its capacity is 300 N·m". The end is checked with road load only: with a pedal
/// the end speed is free and the reference end (ShiftProblem::end) only an estimate of it.
std::string endsBeyondCapacity(const ShiftProblem& problem);

/// Entry `index` of the shift's stage function h = [f; y] (PowertrainDynamics's OutputLayout after
/// the nx state derivatives), with its unit: "K3's slip [rad/s]", "the engine's full-load margin [N·m]".
std::string shiftOutputName(const PowertrainDynamics& model, int index);
/// State i of x = [w_e, q, x_flex, w_w] and control i of u = [u_f, tau], with their units.
std::string shiftStateName(const PowertrainDynamics& model, int i);
std::string shiftControlName(const PowertrainDynamics& model, int i);

/// One violated item of the minimum-violation point, named: what it is, when, its value and the
/// range it must keep. `t_final` is that point's duration.
std::string describeViolation(const ShiftProblem& problem, const ocp::MultipleShooting& transcription,
                              const ocp::ElasticItem& item, double t_final);

}  // namespace atshift
