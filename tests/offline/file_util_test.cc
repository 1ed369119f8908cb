// read_file, write_file_atomically and the ParseError message format.
#include "mib/offline/file_util.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "mib/offline/error.h"

namespace mib {
namespace {

class FileUtil : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(testing::TempDir()) /
           ("mib_file_util_" +
            std::string(testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path dir_;
};

TEST_F(FileUtil, WritesAndReadsBinaryContent) {
  const std::string path = (dir_ / "a.bin").string();
  std::string content = "line\r\n";
  content += '\0';
  content += std::string(200000, 'x');  // larger than one read buffer
  write_file_atomically(path, content);
  EXPECT_EQ(read_file(path), content);
  write_file_atomically(path, "");
  EXPECT_EQ(read_file(path), "");
}

TEST_F(FileUtil, ReportsUnreadableFiles) {
  const std::string missing = (dir_ / "missing").string();
  try {
    read_file(missing);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot open " + missing + ": No such file or directory");
  }
  try {
    read_file(dir_.string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot read " + dir_.string() + ": is a directory");
  }
}

TEST_F(FileUtil, FailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
  const std::string path = (dir_ / "sub").string();
  std::filesystem::create_directories(dir_ / "sub" / "child");
  EXPECT_THROW(write_file_atomically(path, "new"), Error);
  int entries = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir_)) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(ParseError, FormatsFileLineColumnMessage) {
  const ParseError error("clip.bvh", 12, 7, "expected a number, found \"abc\"");
  EXPECT_EQ(std::string(error.what()), "clip.bvh:12:7: expected a number, found \"abc\"");
  EXPECT_EQ(error.file(), "clip.bvh");
  EXPECT_EQ(error.line(), 12);
  EXPECT_EQ(error.column(), 7);
  EXPECT_EQ(error.message(), "expected a number, found \"abc\"");
  const Error& base = error;  // caught as the base class by the command-line tool
  EXPECT_EQ(std::string(base.what()), "clip.bvh:12:7: expected a number, found \"abc\"");
}

}  // namespace
}  // namespace mib
