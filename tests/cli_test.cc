// The tenax command line: exit codes (0 ok, 1 failure, 2 usage) and config validation.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace {
namespace fs = std::filesystem;

int RunTenax(const std::string& args) {
  const std::string cmd = std::string(TENAX_BINARY) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Cli, HelpIsOkAndUsageErrorsAreTwo) {
  EXPECT_EQ(RunTenax("--help"), 0);
  EXPECT_EQ(RunTenax("simulate --help"), 0);
  EXPECT_EQ(RunTenax(""), 2);
  EXPECT_EQ(RunTenax("simulate"), 2);                          // --out missing
  EXPECT_EQ(RunTenax("simulate --out /tmp/x --lighting dusk"), 2);
  EXPECT_EQ(RunTenax("frobnicate"), 2);
}

TEST(Cli, FailuresAreOne) {
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_test";
  fs::create_directories(dir);
  EXPECT_EQ(RunTenax("simulate --world no_such_world --seconds 1 --out " + dir.string()), 1);
  std::ofstream(dir / "typo.yaml") << "camera:\n  widht: 320\n";
  EXPECT_EQ(RunTenax("simulate --config " + (dir / "typo.yaml").string() + " --seconds 1 --out " + dir.string()), 1);
  EXPECT_EQ(RunTenax("dataset check --dataset tum:/nonexistent --out " + dir.string()), 1);
}

TEST(Cli, ConfigFileSetsOptionsAndShortRunSucceeds) {
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_cfg";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "cfg.yaml") << "seconds: 0.5\ncamera:\n  width: 96\n  height: 72\n";
  ASSERT_EQ(RunTenax("simulate --config " + (dir / "cfg.yaml").string() + " --out " + (dir / "out").string()), 0);
  std::ifstream metrics(dir / "out" / "metrics.json");
  std::string text((std::istreambuf_iterator<char>(metrics)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"width\": 96"), std::string::npos) << text;
  EXPECT_NE(text.find("\"frames\": 8"), std::string::npos) << text;
  EXPECT_EQ(RunTenax("world generate --seed 4 --out " + (dir / "w.xml").string()), 0);
  EXPECT_EQ(RunTenax("simulate --world " + (dir / "w.xml").string() + " --seconds 0.3 --width 64 --height 48 --out " +
                (dir / "gen").string()),
            0);
}

TEST(Cli, DatasetCheckReadsSharedSequences) {
  const fs::path data = fs::path(TENAX_SOURCE_DIR) / ".." / "shared" / "data";
  if (!fs::exists(data)) GTEST_SKIP() << "../shared/data not present";
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_dataset";
  fs::remove_all(dir);
  ASSERT_EQ(RunTenax("dataset check --dataset " + (data / "tum_fr3_cabinet58").string() + " --out " + dir.string()), 0);
  std::ifstream metrics(dir / "metrics.json");
  std::string text((std::istreambuf_iterator<char>(metrics)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"frames\": 58"), std::string::npos) << text;
  std::ofstream(dir / "bad.yaml") << "gt_max_gap: 1\n";
  EXPECT_EQ(RunTenax("dataset check --dataset " + (data / "tum_fr3_cabinet58").string() + " --config " +
                     (dir / "bad.yaml").string() + " --out " + dir.string()),
            1);
}

}  // namespace
