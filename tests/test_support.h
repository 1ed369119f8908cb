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

// A fixture with a fresh, empty folder per test (`dir_`, removed afterwards), for tests of writers.
class ScratchDirTest : public testing::Test {
 protected:
  void SetUp() override {
    const testing::TestInfo* info = testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(testing::TempDir()) /
           (std::string("mib_") + info->test_suite_name() + "_" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // How many files and folders `dir_` holds (a writer must leave no temporary file behind).
  int entries() const {
    int n = 0;
    for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir_)) ++n;
    return n;
  }

  std::filesystem::path dir_;
};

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
