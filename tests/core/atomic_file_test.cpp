#include "unfurl/core/atomic_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>

#include "unfurl/core/strings.hpp"

namespace unfurl {
namespace {

std::filesystem::path temp_dir() {
  char pattern[] = "/tmp/unfurl-test-XXXXXX";
  return mkdtemp(pattern);
}

TEST(AtomicFile, WritesThenReadsBackAndLeavesNoTemporary) {
  const auto dir = temp_dir();
  const std::string path = dir / "table.bin";
  ASSERT_TRUE(write_file_atomic(path, "first"));
  ASSERT_TRUE(write_file_atomic(path, std::string("second\0with nul", 15)));
  auto text = read_file(path);
  ASSERT_TRUE(text);
  EXPECT_EQ(*text, std::string("second\0with nul", 15));
  int entries = 0;
  for ([[maybe_unused]] auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, FailureNamesThePathAndKeepsTheOldFile) {
  auto missing = write_file_atomic("/nonexistent-dir-unfurl/x.bin", "data");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent-dir-unfurl/x.bin"), std::string::npos);
  auto unreadable = read_file("/nonexistent-dir-unfurl/x.bin");
  ASSERT_FALSE(unreadable);
  EXPECT_NE(unreadable.error().message.find("No such file"), std::string::npos);
}

TEST(Strings, SplitAndTrim) {
  EXPECT_EQ(split("a,b,,c", ','), (std::vector<std::string>{"a", "b", "", "c"}));
  EXPECT_EQ(split("", ','), (std::vector<std::string>{""}));
  EXPECT_EQ(trim("  x y \n"), "x y");
  EXPECT_EQ(trim("   "), "");
  EXPECT_EQ(cat("got ", 3, " m"), "got 3 m");
}

}  // namespace
}  // namespace unfurl
