#include "support/allocation_counter.hpp"

#include "support/address_sanitizer.hpp"  // under ASan, count through its allocation hook

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {
// Plain (constant-initialised) atomics: the dynamic loader may call malloc before any
// constructor of this file has run.
std::atomic<long> g_mallocs{0};
std::atomic<long> g_news{0};
void count() { g_mallocs.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

namespace atshift::testing {
long heapAllocations() { return g_mallocs.load(std::memory_order_relaxed); }
long operatorNewCalls() { return g_news.load(std::memory_order_relaxed); }

bool allocationCounterWorks() {
  static void* volatile sink = nullptr;  // volatile: the compiler may not elide the pairs
  const long mallocs = heapAllocations();
  const long news = operatorNewCalls();
  sink = std::malloc(64);
  std::free(sink);
  const bool malloc_seen = heapAllocations() == mallocs + 1;
  sink = new double[8];
  delete[] static_cast<double*>(sink);
  // Under AddressSanitizer every allocation, malloc included, is also counted as an operator new.
  return malloc_seen && operatorNewCalls() > news && heapAllocations() == mallocs + 2;
}
}  // namespace atshift::testing

#if defined(ATSHIFT_UNDER_ADDRESS_SANITIZER)
// Under AddressSanitizer the runtime owns malloc and operator new; it reports every
// allocation to an installed hook instead (operator new is then counted as the malloc it is).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void mallocHook(const volatile void*, std::size_t) {
  count();
  g_news.fetch_add(1, std::memory_order_relaxed);
}
void freeHook(const volatile void*) {}
const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(mallocHook, freeHook);
}  // namespace
#else
// glibc supports replacing its allocator by defining these in the executable; forwarding to
// the __libc_ entry points keeps glibc's allocator underneath, so every free matches.
extern "C" {
void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t count_, std::size_t size) {
  count();
  return __libc_calloc(count_, size);
}
void* realloc(void* p, std::size_t size) {
  count();
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}

void* operator new(std::size_t size) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  g_news.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#endif  // ATSHIFT_UNDER_ADDRESS_SANITIZER
