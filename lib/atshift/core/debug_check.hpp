#pragma once
// Debug checks of the library's contracts, in the manner of Pinocchio's model.check(data):
// vector sizes at the entry points, and data objects used with the model that made them.
//
//   ATSHIFT_DEBUG_CHECK(condition, message)
//
// With ATSHIFT_DEBUG_CHECKS defined (CMake option ATSHIFT_DEBUG_CHECKS: on in Debug builds
// and in the sanitizer build of scripts/test.sh) a false condition prints the condition, the
// message and the place on stderr and aborts: a broken contract is a programming error, not
// an input error, and nothing after it can be trusted. Without it the check compiles to
// nothing, so the hot paths stay as they are in Release. Input errors are never checked this
// way: they are reported with InputError (core/input_error.hpp) in every build.

#include <cstdint>

namespace atshift {

/// Prints "atshift debug check failed: ..." and aborts.
[[noreturn]] void debugCheckFailed(const char* condition, const char* message, const char* file, int line);

/// Whether this build has the debug checks (tests of the checks themselves skip without them).
constexpr bool debugChecksEnabled() {
#ifdef ATSHIFT_DEBUG_CHECKS
  return true;
#else
  return false;
#endif
}

/// A tag that ties a data object to the model that made it: each model gets a new one when it
/// is built, copies and moves keep it (a copy is the same model, so its data fit), and the
/// model's createData() stamps it on the data.
class ModelTag {
 public:
  ModelTag();
  std::uint64_t value() const { return value_; }
  bool operator==(const ModelTag& other) const { return value_ == other.value_; }
  bool operator!=(const ModelTag& other) const { return value_ != other.value_; }

 private:
  std::uint64_t value_;
};

}  // namespace atshift

#ifdef ATSHIFT_DEBUG_CHECKS
#define ATSHIFT_DEBUG_CHECK(condition, message) \
  ((condition) ? static_cast<void>(0) : ::atshift::debugCheckFailed(#condition, message, __FILE__, __LINE__))
#else
#define ATSHIFT_DEBUG_CHECK(condition, message) static_cast<void>(0)
#endif
