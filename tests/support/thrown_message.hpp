#pragma once
// The message of what a call throws, for tests that check what an error says.
#include <string>

namespace atshift::testing {

/// what() of the E that `f` throws, or "(nothing thrown)"; an exception of another type passes
/// through (and fails the test).
template <class E, class F>
std::string messageOf(F&& f) {
  try {
    f();
  } catch (const E& error) {
    return error.what();
  }
  return "(nothing thrown)";
}

}  // namespace atshift::testing
