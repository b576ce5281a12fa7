#include "tenax/common/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace tenax {
namespace {

std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, ReplacesContentsAndLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "tenax_atomic_test";
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(EnsureDirectory(dir));
  const auto file = dir / "a.json";
  ASSERT_TRUE(WriteFileAtomically(file, "first"));
  ASSERT_TRUE(WriteFileAtomically(file, "second"));
  EXPECT_EQ(ReadAll(file), "second");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(AtomicFile, MissingFolderIsAnErrorNamingTheFile) {
  const Status s = WriteFileAtomically("/nonexistent_tenax_dir/x.json", "x");
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("/nonexistent_tenax_dir/x.json"), std::string::npos);
}

}  // namespace
}  // namespace tenax
