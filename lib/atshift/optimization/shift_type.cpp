#include "atshift/optimization/shift_type.hpp"

namespace atshift {

const char* toString(ShiftType type) {
  switch (type) {
    case ShiftType::PowerOnUpshift: return "power-on upshift";
    case ShiftType::PowerOnDownshift: return "power-on downshift";
    case ShiftType::PowerOffUpshift: return "power-off upshift";
    case ShiftType::PowerOffDownshift: return "power-off downshift";
  }
  return "?";
}

}  // namespace atshift
