#pragma once
// --stages of optimize, pareto, map and sweep: whether min T makes a shift that swaps two or more
// element pairs in stages through an intermediate gear (StagePolicy, shift_optimizer.hpp).

#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/optimization/shift_optimizer.hpp"

namespace atshift::cli {

inline constexpr const char* kStagesHelp =
    "auto (default): a shift that swaps two or more element pairs is made in stages through an intermediate gear "
    "where one inertia phase fails from its first two starts; never: not through an intermediate gear (the paper's one "
    "inertia phase, with min T's other rungs); always: in stages wherever a gear between shares the held elements "
    "(min T from nothing: a continued map cell starts from its neighbour)";

/// The policy of a --stages value; an InputError for anything else.
inline StagePolicy stagePolicyOption(const std::string& value) {
  if (value == "auto") return StagePolicy::Auto;
  if (value == "never") return StagePolicy::Never;
  if (value == "always") return StagePolicy::Always;
  throw InputError("command line", 0, "--stages", "expected auto, never or always, got '" + value + "'");
}

}  // namespace atshift::cli
