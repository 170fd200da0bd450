#pragma once
// Shared helpers for the test suite: seeds and counts overridable from the environment, so that a failing
// randomised check can be replayed (DISHLOAD_TEST_SEED=7 DISHLOAD_TEST_COUNT=20000).

#include <cstdint>
#include <cstdlib>
#include <string>

#include "dishload/core/random.h"

namespace dishload::test {

/// Seed for randomised cross-checks: DISHLOAD_TEST_SEED if set, else `fallback`.
inline std::uint64_t TestSeed(std::uint64_t fallback = 20261212) {
  if (const char* s = std::getenv("DISHLOAD_TEST_SEED")) return std::strtoull(s, nullptr, 10);
  return fallback;
}

/// Number of random cases: DISHLOAD_TEST_COUNT if set, else `fallback`.
inline int TestCount(int fallback) {
  if (const char* s = std::getenv("DISHLOAD_TEST_COUNT")) return std::atoi(s);
  return fallback;
}

/// Path of a file in the source tree.
inline std::string SourcePath(const std::string& relative) { return std::string(DISHLOAD_SOURCE_DIR) + "/" + relative; }

/// A scratch directory for outputs of this test binary (created on demand).
std::string ScratchDir();

}  // namespace dishload::test
