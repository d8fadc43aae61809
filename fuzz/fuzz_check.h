// What both libFuzzer harnesses share: a check that aborts (libFuzzer records the input as a
// crash) with the harness's name and a message, and the IWANDER_FUZZ_VERBOSE switch.
#pragma once

#include <cstdio>
#include <cstdlib>

#ifndef IWANDER_FUZZ_HARNESS
#error "define IWANDER_FUZZ_HARNESS (the harness name) before including fuzz_check.h"
#endif

#define FUZZ_CHECK(cond, ...)                                                       \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      std::fprintf(stderr, IWANDER_FUZZ_HARNESS ": check failed: %s: ", #cond);     \
      std::fprintf(stderr, __VA_ARGS__);                                            \
      std::fprintf(stderr, "\n");                                                   \
      std::abort();                                                                 \
    }                                                                               \
  } while (0)

namespace iwander_cbmpc {
namespace fuzz {

/// IWANDER_FUZZ_VERBOSE=1 prints each call (for reproducing and for checking the seeds).
inline bool verbose() {
  static const bool on = std::getenv("IWANDER_FUZZ_VERBOSE") != nullptr;
  return on;
}

}  // namespace fuzz
}  // namespace iwander_cbmpc
