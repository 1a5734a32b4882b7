// Whether this test binary is built with AddressSanitizer (scripts/test.sh's second pass), for the
// tests of isolated runs: fork() of a multi-threaded process can deadlock the child inside the
// sanitizer's runtime (its allocator's lock held by another thread at the fork), so those tests
// run in the Release pass only, where they are the isolation's proof.
#pragma once

#include <gtest/gtest.h>

#if defined(__SANITIZE_ADDRESS__)
#define CRANEBENCH_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CRANEBENCH_UNDER_ASAN 1
#endif
#endif

namespace cranebench::test_support {
#ifdef CRANEBENCH_UNDER_ASAN
inline constexpr bool kUnderAsan = true;
#else
inline constexpr bool kUnderAsan = false;
#endif
}  // namespace cranebench::test_support

// Skips the running test in an AddressSanitizer build: it forks worker processes.
#define SKIP_FORKING_TEST_UNDER_ASAN()                                                         \
  do {                                                                                         \
    if (::cranebench::test_support::kUnderAsan) {                                              \
      GTEST_SKIP() << "forks workers of a multi-threaded process: under AddressSanitizer the " \
                      "child can deadlock in the sanitizer's runtime (tests/support/"          \
                      "sanitizers.hpp); run in the Release pass";                              \
    }                                                                                          \
  } while (0)
