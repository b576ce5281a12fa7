#include "tenax/common/yaml_fields.h"

#include <gtest/gtest.h>

#include <fstream>

namespace tenax {
namespace {

TEST(YamlFields, ReadsKnownKeysAndNestedMappings) {
  const YAML::Node root = YAML::Load("seconds: 12.5\ncamera:\n  width: 320\n");
  double seconds = 0;
  int width = 0;
  YamlFields f(root, "cfg.yaml");
  f.Get("seconds", &seconds);
  f.Child("camera").Get("width", &width);
  ASSERT_TRUE(f.Finish());
  EXPECT_DOUBLE_EQ(seconds, 12.5);
  EXPECT_EQ(width, 320);
}

TEST(YamlFields, UnknownKeyIsAnErrorWithFileLineAndPath) {
  const YAML::Node root = YAML::Load("seconds: 1\ncamera:\n  widht: 320\n");
  double seconds = 0;
  int width = 0;
  YamlFields f(root, "cfg.yaml");
  f.Get("seconds", &seconds);
  f.Child("camera").Get("width", &width);
  const Status s = f.Finish();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("cfg.yaml:3"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("camera.widht"), std::string::npos) << s.error().message;
}

TEST(YamlFields, WrongTypeIsAnError) {
  const YAML::Node root = YAML::Load("width: abc\n");
  int width = 7;
  YamlFields f(root, "cfg.yaml");
  f.Get("width", &width);
  const Status s = f.Finish();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("cfg.yaml:1: width: cannot read 'abc' as an integer"), std::string::npos)
      << s.error().message;
  EXPECT_EQ(width, 7);
}

TEST(YamlFields, SyntaxErrorNamesTheLine) {
  const auto path = std::filesystem::temp_directory_path() / "tenax_bad.yaml";
  {
    std::ofstream out(path);
    out << "a: 1\nb: [1, 2\n";
  }
  const auto node = LoadYamlFile(path);
  ASSERT_FALSE(node);
  EXPECT_NE(node.error().message.find("tenax_bad.yaml:"), std::string::npos) << node.error().message;
}

}  // namespace
}  // namespace tenax
