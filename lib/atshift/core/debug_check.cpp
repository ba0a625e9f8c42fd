#include "atshift/core/debug_check.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>

namespace atshift {

void debugCheckFailed(const char* condition, const char* message, const char* file, int line) {
  std::fprintf(stderr, "atshift debug check failed: %s (%s) at %s:%d\n", message, condition, file, line);
  std::abort();
}

namespace {
std::atomic<std::uint64_t> next_tag{1};
}

ModelTag::ModelTag() : value_(next_tag.fetch_add(1, std::memory_order_relaxed)) {}

}  // namespace atshift
