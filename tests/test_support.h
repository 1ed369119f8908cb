// Helpers shared by the tests: where the fixtures and the motion-capture data root are.
#ifndef MIB_TESTS_TEST_SUPPORT_H_
#define MIB_TESTS_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace mib::test {

// A committed fixture under tests/data.
inline std::string fixture_path(const std::string& relative) {
  return std::string(MIB_SOURCE_DIR) + "/tests/data/" + relative;
}

// The data root: $MIB_DATA, else .data/ in the checkout (where scripts/setup.sh unpacks it).
inline std::string data_root() {
  const char* env = std::getenv("MIB_DATA");
  if (env != nullptr && *env != '\0') return env;
  return std::string(MIB_SOURCE_DIR) + "/.data";
}

inline std::string data_path(const std::string& relative) { return data_root() + "/" + relative; }

}  // namespace mib::test

// Skips the current test, saying plainly why, when a folder or file of the data root is missing.
#define MIB_REQUIRE_DATA(relative)                                                            \
  do {                                                                                        \
    if (!std::filesystem::exists(::mib::test::data_path(relative))) {                         \
      GTEST_SKIP() << "motion-capture data not found at " << ::mib::test::data_path(relative) \
                   << " (run scripts/setup.sh to unpack ../shared/data into $MIB_DATA)";      \
    }                                                                                         \
  } while (0)

#endif  // MIB_TESTS_TEST_SUPPORT_H_
