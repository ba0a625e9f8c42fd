#include "atshift/optimization/front_end_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <optional>

#include "atshift/optimization/min_time_ladder.hpp"
#include "atshift/optimization/objective_solves.hpp"

namespace atshift {
namespace {

/// The jerk-bounded min T and the jerk floor: at most this many iterations each, and the jerk may
/// exceed the bound by this fraction (the row is normalised by the bound, so Ipopt's absolute
/// constraint tolerance is a relative one here).
constexpr int kBoundedEndIterations = 300;
constexpr double kBoundedEndSlack = 1e-4;
/// A jerk floor this close (relative) to either end of the durations is on that end, not inside.
constexpr double kFloorInside = 1e-3;
/// Golden-section steps of the search for a jerk floor: the bracket shrinks to 0.618^6 = 6 % of
/// the widening step around the lowest point.
constexpr int kFloorSearchSteps = 6;
/// Failed widening steps (each halving the step) after which the widening stops.
constexpr int kWideningFailures = 2;

/// One search for the end of the front from a min T (see the header), its steps as methods.
class EndSearch {
 public:
  EndSearch(ShiftSolver& solver, const ShiftSolution& min_time, const std::function<void(const std::string&)>& progress)
      : solver(solver),
        options(solver.options()),
        min_time(min_time),
        progress(progress),
        T0(min_time.shiftDuration()) {
    // The shift's own jerk decides (shiftJerkIntegral): with the sync end the settle phase keeps
    // the jerk of the target gear settling on its own, which no longer shift removes, so the
    // front ends where the jerk up to synchronisation is below the tolerance (the settle phase's
    // jerk still counts in every point's objective and value).
    tolerance = options.jerk_tolerance_relative * std::max(min_time.shiftJerkIntegral(), 1e-12);
    whose = options.end == ShiftEnd::Sync ? " up to synchronisation" : "";
    // A given M resolves the fastest mode up to a duration, a chosen one affords
    // kAffordableSubsteps: the widening stays below both, its first step included, and its last
    // step is cut to the limit rather than skipped (a floor can lie between the last doubling and
    // the limit).
    const ShiftProblem& problem = solver.problem();
    const double affordable_limit =
        options.substeps > 0 ? solver.longestForGivenSubsteps()
                             : problem.longestResolvedDuration(options.intervals * ShiftSolver::kAffordableSubsteps);
    longest = (1.0 - 1e-9) *
              std::min(std::max(solver.findings().duration_upper, ShiftProblem::kDurationRange * T0), affordable_limit);
  }

  ShiftSolution run(FrontEndFirst look_first) {
    if (options.jerk_bounded_end && !options.zero_jerk_end)
      if (std::optional<ShiftSolution> end = inOneSolve(look_first)) return std::move(*end);
    widen();
    // The paper's zero-jerk problem only where asked for (ShiftSolveOptions::zero_jerk_end), and
    // never with the shift ending at synchronisation (the settle phase has the fuel alone to hold
    // a = 0, which it cannot in general): the end is otherwise found by bisection.
    try_zero = options.zero_jerk_end && options.end == ShiftEnd::Steady;
    ShiftSolution zero;
    if (try_zero)
      zero = zeroJerkFrom(solver, upper.converged() ? &upper : nearest(hi));
    else
      zero.solver.status = ocp::SolveStatus::InvalidProblem;
    zero_word = try_zero                        ? ocp::toString(zero.solver.status)
                : options.end == ShiftEnd::Sync ? "not tried with the sync end"
                                                : "not tried";
    if (try_zero && smooth(zero) && zero.duration <= hi * (1.0 + 1e-9)) {
      definition = "zero-jerk";
      return zero;
    }
    refineFloor();
    return bisect();
  }

  std::string definition;

 private:
  double jerk(const ShiftSolution& s) const {
    return s.converged() ? s.shiftJerkIntegral() : std::numeric_limits<double>::infinity();
  }
  bool smooth(const ShiftSolution& s) const { return jerk(s) <= tolerance; }
  /// The converged min-A solve nearest in duration to T (or min T): the start of a solve at T.
  const ShiftSolution* nearest(double T) const {
    const ShiftSolution* best = &min_time;
    for (const ShiftSolution& s : tried)
      if (std::abs(s.shiftDuration() - T) < std::abs(best->shiftDuration() - T)) best = &s;
    return best;
  }
  /// Min A at T from the nearest shift tried. The bracket's and the bisection's solves are
  /// warm-started and need tens of iterations; one that needs more than kFirstAttemptIterations
  /// counts as not smooth (a failed trial only moves a bracket) rather than run for minutes.
  ShiftSolution solveAt(double T) {
    ShiftSolution s = minJerkAt(solver, T, nearest(T), kFirstAttemptIterations);
    if (progress && s.solver.status != ocp::SolveStatus::Interrupted) {
      char line[200];
      std::snprintf(line, sizeof line, "end search T = %.6g s  A = %-10.4g  %s, %d iterations, %.2f s", T,
                    s.shiftJerkIntegral(), ocp::toString(s.solver.status), s.solver.iterations, s.solver.wall_time);
      progress(line);
    }
    if (s.converged()) {
      auto at = std::lower_bound(tried.begin(), tried.end(), T,
                                 [](const ShiftSolution& a, double d) { return a.duration < d; });
      tried.insert(at, s);
    }
    return s;
  }
  void tell(const char* what, const ShiftSolution& s, bool kept) const {
    if (!progress) return;
    char line[240];
    std::snprintf(line, sizeof line, "end: %s T = %.6g s  A = %-10.4g  %s, %d iterations, %.2f s%s", what,
                  s.shiftDuration(), s.shiftJerkIntegral(), s.statusName().c_str(), s.total_iterations,
                  s.total_solve_time, kept ? "" : "; the search follows");
    progress(line);
  }
  static bool within(const ShiftSolution& s, double level) {
    return s.converged() && s.shiftJerkIntegral() <= level * (1.0 + kBoundedEndSlack);
  }
  /// The definition of an end bounded at the tolerance, found `how`.
  std::string atTolerance(const char* how) const {
    char text[300];
    std::snprintf(text, sizeof text,
                  "the shortest shift with its jerk%s at most the tolerance (%.3g, %.0e of the min-T jerk), in one "
                  "jerk-bounded min T%s",
                  whose, tolerance, options.jerk_tolerance_relative, how);
    return std::string(text);
  }

  /// Step 0, the end in one solve: min T with the jerk bounded by the tolerance (the ε-constraint
  /// form), from min T. Where it converges it is the shortest shift with the jerk at most the
  /// tolerance, to the solver's tolerance rather than to a bracket's width, in a tenth of the
  /// search's iterations. Where a jerk floor lies above the tolerance the bounded problem is
  /// infeasible: then min A with the duration free finds the floor in one solve, and min T
  /// bounded at the floor plus the tolerance is the end. The search remains for where these do
  /// not converge. Where the floor is expected (FrontEndFirst::AtFloor: a map's neighbouring cell
  /// had one) the floor is solved first, and the bound at the tolerance only where no floor is
  /// found inside the durations: a floor above the tolerance makes that solve infeasible, and
  /// Ipopt needs hundreds of iterations to say so. Where no floor lies above the tolerance, both
  /// orders end with the same bounded solve from min T. The end, or nothing (the search follows).
  std::optional<ShiftSolution> inOneSolve(FrontEndFirst look_first) {
    // The free durations reach as far as the search's (an end with a floor lies far out, beyond
    // min T's own upper bound).
    const double reach = std::max(solver.findings().duration_upper, longest);
    // The end bounded at the tolerance, from min T: true where it is the end (or was interrupted).
    ShiftSolution bounded;
    auto boundedAtTolerance = [&] {
      bounded = jerkBoundedMinTime(solver, tolerance, min_time, kBoundedEndIterations, reach);
      if (bounded.solver.status == ocp::SolveStatus::Interrupted) return true;
      const bool kept = within(bounded, tolerance);
      tell("jerk-bounded min T", bounded, kept);
      if (kept) definition = atTolerance("");
      return kept;
    };
    // The min-A solves from here on settle as after min T (sync end) in either order.
    solver.settleMinJerkAfter(&min_time);
    if (look_first == FrontEndFirst::AtTolerance && boundedAtTolerance()) return bounded;
    // No room for a floor above min T within the affordable durations: the search says so.
    ShiftSolution floor;
    if (longest > T0 * (1.0 + 2.0 * kFloorInside))
      floor = jerkFloorFrom(solver, min_time, longest, kBoundedEndIterations);
    else
      floor.solver.status = ocp::SolveStatus::InvalidProblem;
    if (floor.solver.status == ocp::SolveStatus::Interrupted) return floor;
    // A floor inside the durations: at the upper bound (to within the barrier's distance from
    // it, up to 4e-6 measured) min A is still falling there; at min T it rises from the start.
    const bool inside = floor.converged() && floor.shiftDuration() < longest * (1.0 - kFloorInside) &&
                        floor.shiftDuration() > T0 * (1.0 + kFloorInside);
    if (inside) {
      // The first bounded solve can also fail for want of iterations: a floor at or below the
      // tolerance is no floor, and the end is then bounded at the tolerance, from the floor's
      // solution (feasible for it).
      const bool above = floor.shiftJerkIntegral() > tolerance;
      // Looking at the floor first, a floor at or below the tolerance is none: the end is then
      // the bounded solve at the tolerance from min T, as in the other order.
      if (!above && look_first == FrontEndFirst::AtFloor && boundedAtTolerance()) return bounded;
      const double level = above ? floor.shiftJerkIntegral() + tolerance : tolerance;
      ShiftSolution end = jerkBoundedMinTime(solver, level, floor, kBoundedEndIterations, reach);
      if (end.solver.status == ocp::SolveStatus::Interrupted) return end;
      const char* from = "jerk-bounded min T at the floor, from the floor";
      // (At the tolerance, the bounded solve from min T has already failed, in either order.)
      if (!within(end, level) && above) {
        tell(from, end, false);
        end = jerkBoundedMinTime(solver, level, min_time, kBoundedEndIterations, reach);
        if (end.solver.status == ocp::SolveStatus::Interrupted) return end;
        from = "jerk-bounded min T at the floor, from min T";
      }
      if (within(end, level)) {
        tell(from, end, true);
        if (above) {
          end.at_jerk_floor = true;
          char text[400];
          std::snprintf(text, sizeof text,
                        "min-jerk%s within tolerance of its floor (floor %.3g, the lowest min-jerk value over the "
                        "duration, at %.4g s: more time gains less than the tolerance %.3g, %.0e of the min-T jerk; "
                        "the floor in one min-jerk solve with the duration free, the end in one jerk-bounded min T)",
                        whose, floor.shiftJerkIntegral(), floor.shiftDuration(), tolerance,
                        options.jerk_tolerance_relative);
          definition = text;
        } else {
          definition = atTolerance(" from the min-jerk shift with the duration free");
        }
        return end;
      }
      tell(from, end, false);
    } else {
      tell("min-jerk with the duration free", floor, false);
      if (look_first == FrontEndFirst::AtFloor && boundedAtTolerance()) return bounded;
    }
    return std::nullopt;
  }

  /// Step 1, widen: a smooth shift a little longer than min T, then doubling the excess over min
  /// T up to kDurationRange times min T or the longest duration min T could have had (the
  /// jerk-free end can be far longer than min T: with the sync end, or where the converter's
  /// slow mode must be eased). The widening also stops where doubling the excess lowers min A by
  /// less than the tolerance: more time then buys no smoothness that counts (a jerk floor).
  void widen() {
    hi = std::min(T0 * 1.05, longest);
    if (hi > T0 && solver.affordable(hi))
      upper = solveAt(hi);
    else
      upper.solver.status = ocp::SolveStatus::InvalidProblem;  // no longer shift can be solved here
    double previous_jerk = min_time.shiftJerkIntegral();
    // A step that fails is a continuation step too long for its start (a long shift from one
    // half as long), not the end of the shifts: it is halved, from the last converged duration,
    // and the widening stops only after kWideningFailures of them. (Going on to double from a
    // failed step starts the next solve farther still from anything converged, where single
    // MUMPS factorisations can take minutes.)
    // The floor test compares a doubling with the shift before it. A halved step (after a failure)
    // gains less by being shorter, so there only a rise of min A counts as a floor.
    double increment = hi - T0;
    bool halved = false;
    for (int failures = 0; hi > T0;) {
      if (upper.converged()) {
        previous_jerk = jerk(upper);
        increment = hi - T0;
      } else {
        ++failures;
        increment *= 0.5;
      }
      // A failed step at the limit is retried halved, like any other; a converged one ends it.
      if (failures == kWideningFailures || smooth(upper) || floor_passed ||
          (upper.converged() && hi >= longest * (1.0 - 1e-6)))
        break;
      const double from = tried.empty() ? T0 : tried.back().duration;
      const double next = std::min(from + increment, longest);
      if (!solver.affordable(next) || next <= from) break;
      halved = !upper.converged();
      hi = next;
      upper = solveAt(hi);
      floor_passed = upper.converged() && jerk(upper) > previous_jerk - (halved ? 0.0 : tolerance);
    }
  }

  /// Step 2, a jerk floor (see the header).
  void refineFloor() {
    const auto smoother = [this](const ShiftSolution& a, const ShiftSolution& b) { return jerk(a) < jerk(b); };
    // 2. A jerk floor: no duration tried is smooth and min A has levelled off (or risen: on a
    // uniform grid a longer shift has longer intervals). A slipping element carries only a friction
    // torque, and the steady-end shift has no torque phase: where an element's holding reaction at
    // its end of the shift (the off-going's at t = 0, the on-coming's at t_f) has the sign of a
    // motor for its slip, its torque must jump there, and the jerk around that jump stays whatever
    // the duration (docs/model.md §16). The floor is the lowest min A over the
    // duration: the lowest point tried, refined by golden-section search where min A rose on
    // both sides of it; the end is the shortest shift within the tolerance of it.
    level = tolerance;
    has_floor = !smooth(upper) && floor_passed;
    if (has_floor) {
      const auto lowest = std::min_element(tried.begin(), tried.end(), smoother);
      const std::size_t i = static_cast<std::size_t>(lowest - tried.begin());
      double a = i > 0 ? tried[i - 1].duration : T0, b = tried[i].duration;
      const bool interior = i + 1 < tried.size();
      double c = interior ? tried[i + 1].duration : b;
      double fb = jerk(tried[i]);
      const double golden = 0.5 * (3.0 - std::sqrt(5.0));  // 0.382
      for (int step = 0; interior && step < kFloorSearchSteps; ++step) {
        // Probe the larger side of b, at the golden fraction of it.
        const bool right = c - b > b - a;
        const double x = right ? b + golden * (c - b) : b - golden * (b - a);
        const double fx = jerk(solveAt(x));
        if (fx < fb) {
          (right ? a : c) = b;
          b = x;
          fb = fx;
        } else {
          (right ? c : a) = x;
        }
      }
      floor_jerk = fb;
      floor_duration = b;
      level = floor_jerk + tolerance;
    }
  }

  /// Step 3, bisection over warm-started min-jerk solves for the shortest duration at or below
  /// the level, between the longest shift tried above it and the shortest one at or below it;
  /// the definition of the end found.
  ShiftSolution bisect() {
    const auto smoother = [this](const ShiftSolution& a, const ShiftSolution& b) { return jerk(a) < jerk(b); };
    const double widest = hi;
    const auto first =
        std::find_if(tried.begin(), tried.end(), [&](const ShiftSolution& s) { return jerk(s) <= level; });
    const bool found = first != tried.end();
    double lo = found && first != tried.begin() ? std::prev(first)->duration : T0;
    hi = found ? first->duration : 0.0;
    ShiftSolution best;
    if (found) {
      best = *first;
    } else {
      const auto lowest = std::min_element(tried.begin(), tried.end(), smoother);
      best = lowest != tried.end() ? *lowest : min_time;  // the smoothest converged shift tried
    }
    for (int step = 0; found && step < options.bisection_steps; ++step) {
      const double mid = 0.5 * (lo + hi);
      ShiftSolution trial = solveAt(mid);
      if (jerk(trial) <= level) {
        hi = mid;
        best = std::move(trial);
      } else {
        lo = mid;
      }
    }
    char text[400];
    if (found && has_floor) {
      std::snprintf(
          text, sizeof text,
          "min-jerk%s within tolerance of its floor (floor %.3g, the lowest min-jerk value found, at %.4g s: more "
          "time gains less than the tolerance %.3g, %.0e of the min-T jerk; zero-jerk %s)",
          whose, floor_jerk, floor_duration, tolerance, options.jerk_tolerance_relative, zero_word);
    } else if (found) {
      std::snprintf(text, sizeof text, "min-jerk%s below tolerance (%.3g, %.0e of the min-T jerk; zero-jerk %s)", whose,
                    tolerance, options.jerk_tolerance_relative, zero_word);
    } else {
      // No duration tried brought the jerk below the tolerance, and min A was still falling at
      // the longest one: the front ends at the smoothest shift found, and says so.
      std::snprintf(text, sizeof text,
                    "end not found: the smoothest converged shift of those tried up to %.4g s lasts %.4g s, its jerk%s "
                    "%.3g above the tolerance %.3g (zero-jerk %s)",
                    widest, best.shiftDuration(), whose, best.shiftJerkIntegral(), tolerance, zero_word);
      // The end was not found: this duration is the search's limit, not the shift's.
      if (best.converged()) {
        best.solver.status = ocp::SolveStatus::AtArtificialBound;
        best.message = text;
      }
    }
    definition = text;
    best.at_jerk_floor = found && has_floor && floor_jerk > tolerance;
    return best;
  }

  ShiftSolver& solver;
  const ShiftSolveOptions& options;
  const ShiftSolution& min_time;
  const std::function<void(const std::string&)>& progress;
  const double T0;
  double tolerance = 0.0, longest = 0.0;
  const char* whose = "";
  /// Every converged min-A solve, by duration: the starts of later solves (the nearest one) and
  /// the brackets of the floor and of the end.
  std::vector<ShiftSolution> tried;
  /// The widening's last duration and solve, and whether min A stopped falling there.
  double hi = 0.0;
  ShiftSolution upper;
  bool floor_passed = false;
  bool try_zero = false;
  const char* zero_word = "";
  /// The floor (step 2) and the level the end is bisected to: the tolerance, or the floor plus it.
  bool has_floor = false;
  double level = 0.0, floor_jerk = 0.0, floor_duration = 0.0;
};

}  // namespace

ShiftSolution endOfFrontFrom(ShiftSolver& solver, const ShiftSolution& min_time, std::string* definition,
                             const std::function<void(const std::string&)>& progress, FrontEndFirst first) {
  // Its totals are the end search's own solves (not min T's, which is a result of its own).
  const int before = solver.spent().solves;
  EndSearch search(solver, min_time, progress);
  ShiftSolution end = solver.asResult([&] { return search.run(first); });
  *definition = search.definition;
  end.attempts = solver.spent().solves - before;
  return end;
}

}  // namespace atshift
