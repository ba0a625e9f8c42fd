#pragma once
// A request to solve a shift that cannot be met as asked (solve_shift.hpp): an objective, a
// duration, a control or an end that this shift does not admit. It names the item of the request
// (an option's name: "objective", "duration", "actuators", "end", "points", "substeps"), so that the command
// line can name its option and Python its argument.
#include <stdexcept>
#include <string>
#include <utility>

namespace atshift {

struct ShiftRequestError : std::invalid_argument {
  ShiftRequestError(std::string item, const std::string& what) : std::invalid_argument(what), item(std::move(item)) {}
  std::string item;
};

}  // namespace atshift
