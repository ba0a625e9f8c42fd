#include "atshift/maps/map_cell_status.hpp"

namespace atshift {

MapCellStatus mapCellStatus(ocp::SolveStatus status) {
  using S = ocp::SolveStatus;
  switch (status) {
    case S::Optimal: return MapCellStatus::Optimal;
    case S::AcceptableLevel: return MapCellStatus::AcceptableLevel;
    case S::LocalInfeasibility: return MapCellStatus::LocalInfeasibility;
    case S::Infeasible: return MapCellStatus::Infeasible;
    case S::MaximumIterations: return MapCellStatus::MaximumIterations;
    case S::MaximumTime: return MapCellStatus::MaximumTime;
    case S::Interrupted: return MapCellStatus::Interrupted;
    case S::NumericalFailure: return MapCellStatus::NumericalFailure;
    case S::InvalidProblem: return MapCellStatus::InvalidProblem;
    case S::AtArtificialBound: return MapCellStatus::AtArtificialBound;
  }
  return MapCellStatus::InvalidProblem;
}

const char* toString(MapCellStatus status) {
  using S = ocp::SolveStatus;
  switch (status) {
    case MapCellStatus::Optimal: return ocp::toString(S::Optimal);
    case MapCellStatus::AcceptableLevel: return ocp::toString(S::AcceptableLevel);
    case MapCellStatus::LocalInfeasibility: return ocp::toString(S::LocalInfeasibility);
    case MapCellStatus::Infeasible: return ocp::toString(S::Infeasible);
    case MapCellStatus::MaximumIterations: return ocp::toString(S::MaximumIterations);
    case MapCellStatus::MaximumTime: return ocp::toString(S::MaximumTime);
    case MapCellStatus::Interrupted: return ocp::toString(S::Interrupted);
    case MapCellStatus::NumericalFailure: return ocp::toString(S::NumericalFailure);
    case MapCellStatus::InvalidProblem: return ocp::toString(S::InvalidProblem);
    case MapCellStatus::AtArtificialBound: return ocp::toString(S::AtArtificialBound);
    case MapCellStatus::NotRepresentable: return "not_representable";
    case MapCellStatus::NoOperatingPoint: return "no_operating_point";
    case MapCellStatus::LoadLimitBelowEnd: return "load_limit_below_end";
  }
  return "?";
}

std::optional<MapCellStatus> parseMapCellStatus(const std::string& text) {
  for (MapCellStatus s : kMapCellStatuses)
    if (text == toString(s)) return s;
  return std::nullopt;
}

namespace {
constexpr const char* kNoEndPoints = "no end points: ";
}  // namespace

MapCellType mapCellType(ShiftType type) {
  return {type, type == ShiftType::PowerOnUpshift || type == ShiftType::PowerOffUpshift};
}

MapCellType mapCellTypeWithoutEndPoints(bool upshift) { return {std::nullopt, upshift}; }

std::vector<MapCellType> mapCellTypes() {
  std::vector<MapCellType> types;
  for (ShiftType t : {ShiftType::PowerOnUpshift, ShiftType::PowerOnDownshift, ShiftType::PowerOffUpshift,
                      ShiftType::PowerOffDownshift})
    types.push_back(mapCellType(t));
  for (bool upshift : {true, false}) types.push_back(mapCellTypeWithoutEndPoints(upshift));
  return types;
}

std::string toString(const MapCellType& type) {
  if (type.type) return toString(*type.type);
  return std::string(kNoEndPoints) + (type.upshift ? "upshift" : "downshift");
}

std::optional<MapCellType> parseMapCellType(const std::string& text) {
  for (const MapCellType& type : mapCellTypes())
    if (text == toString(type)) return type;
  return std::nullopt;
}

}  // namespace atshift
