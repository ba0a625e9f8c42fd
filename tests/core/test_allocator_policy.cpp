// keepFreedMemoryInProcess (lib/atshift/core/allocator_policy.hpp): a large block comes from the
// heap, not from mmap, and stays in the process after it is freed.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#include "atshift/core/allocator_policy.hpp"
#include "support/address_sanitizer.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace {

TEST(AllocatorPolicy, LargeBlocksComeFromTheHeapAndStayInTheProcess) {
#if !defined(__GLIBC__) || defined(ATSHIFT_UNDER_ADDRESS_SANITIZER)
  GTEST_SKIP() << "glibc's allocator is not the one in use";
#else
  ASSERT_TRUE(atshift::keepFreedMemoryInProcess());
  const std::size_t size = 8u << 20;  // a MUMPS workspace of the N = 800 solve is of this order
  const struct mallinfo2 before = mallinfo2();
  char* block = static_cast<char*>(std::malloc(size));
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, size);
  const struct mallinfo2 during = mallinfo2();
  EXPECT_EQ(during.hblks, before.hblks) << "the block was mmapped";
  std::free(block);
  const struct mallinfo2 after = mallinfo2();
  EXPECT_GE(after.arena, size) << "the heap was trimmed after the free";
  EXPECT_GE(after.fordblks, size) << "the freed block is not kept for the next allocation";
#endif
}

}  // namespace
