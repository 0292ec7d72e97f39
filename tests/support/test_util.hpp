#pragma once
// Shared helpers for the GoogleTest suite.
#include <cstdlib>
#include <string>

namespace ccplan::test {

/** Size of a randomised test: the default unless CCPLAN_TEST_SCALE (a factor, e.g. 100 for a
 *  developer's long run, 0.1 for a quick one) is set. Seeds are fixed, so runs repeat. */
inline int randomCount(int defaultCount) {
  const char* s = std::getenv("CCPLAN_TEST_SCALE");
  if (!s) return defaultCount;
  const double f = std::atof(s);
  if (!(f > 0.0)) return defaultCount;
  const double n = defaultCount * f;
  return n < 1.0 ? 1 : static_cast<int>(n);
}

inline std::string sourcePath(const std::string& rel) { return std::string(CCPLAN_SOURCE_DIR) + "/" + rel; }

}  // namespace ccplan::test
