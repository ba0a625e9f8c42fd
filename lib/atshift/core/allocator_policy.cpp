#include "atshift/core/allocator_policy.hpp"

#include <cstdlib>  // defines __GLIBC__ where the C library is glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace atshift {

bool keepFreedMemoryInProcess() {
#if defined(__GLIBC__)
  // 32 MB is glibc's largest accepted mmap threshold on 64-bit systems; larger blocks are rare
  // here (the 800-interval KKT factor is a few MB) and still go to mmap.
  const bool mmap_threshold = mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) == 1;
  const bool trim_threshold = mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024) == 1;
  return mmap_threshold && trim_threshold;
#else
  return false;
#endif
}

}  // namespace atshift
