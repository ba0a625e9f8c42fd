#include "atshift/core/domain_error.hpp"

#include <utility>

namespace atshift {

DomainError::DomainError(std::string item, std::string detail)
    : std::invalid_argument(item + ": " + detail), item_(std::move(item)), detail_(std::move(detail)) {}

}  // namespace atshift
