#pragma once
// ATSHIFT_UNDER_ADDRESS_SANITIZER is defined when this translation unit is built with
// AddressSanitizer (GCC defines __SANITIZE_ADDRESS__, clang answers __has_feature), which
// then owns malloc: code that talks to glibc's allocator directly must know.
#if defined(__SANITIZE_ADDRESS__)
#define ATSHIFT_UNDER_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ATSHIFT_UNDER_ADDRESS_SANITIZER 1
#endif
#endif
