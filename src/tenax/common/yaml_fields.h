#pragma once
// Filling Options structs from YAML with errors a user can act on: unknown keys are refused (a
// typo must not silently fall back to a default) and every error names the file, the line and
// the key's full path.

#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "tenax/common/result.h"

namespace tenax {

// Parses a YAML file. The error names the file and the line of a syntax error.
Result<YAML::Node> LoadYamlFile(const std::filesystem::path& path);

// A view of one YAML mapping that records which keys were read. Usage:
//   YamlFields f(root, "sim.yaml");
//   f.Get("seconds", &options.seconds);
//   YamlFields cam = f.Child("camera");
//   cam.Get("width", &options.camera.width);
//   if (Status s = f.Finish(); !s) return s;   // reports unknown keys and bad values, all levels
class YamlFields {
 public:
  // `node` may be null (nothing to read) or a mapping; anything else is an error at Finish().
  YamlFields(const YAML::Node& node, std::string file, std::string path = "");

  // When `key` is present, converts it into *out; a conversion failure is recorded.
  template <typename T>
  void Get(const std::string& key, T* out) {
    const YAML::Node value = Lookup(key);
    if (!value) return;
    try {
      *out = value.as<T>();
    } catch (const YAML::Exception&) {
      RecordError(value, FullKey(key) + ": cannot read '" + YAML::Dump(value) + "' as " + TypeName<T>());
    }
  }

  // The nested mapping under `key` (an empty view when absent), owned by this object and valid as
  // long as it lives. Its unknown keys are reported by this object's Finish().
  YamlFields& Child(const std::string& key);

  // Records an error about `key`'s value that the caller found (a range check, say).
  void Fail(const std::string& key, const std::string& why);

  // All errors of this view and of its children, unknown keys included; ok when there were none.
  Status Finish();

 private:
  struct Shared {
    std::vector<std::string> errors;
  };
  YamlFields(const YAML::Node& node, std::string file, std::string path, std::shared_ptr<Shared> shared);
  YAML::Node Lookup(const std::string& key);
  std::string FullKey(const std::string& key) const;
  void RecordError(const YAML::Node& at, const std::string& what);
  void CollectUnknownKeys();
  template <typename T>
  static const char* TypeName();

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> used_;
  std::vector<std::unique_ptr<YamlFields>> children_;
  std::shared_ptr<Shared> shared_;
};

template <typename T>
const char* YamlFields::TypeName() {
  if constexpr (std::is_same_v<T, bool>) return "a boolean";
  else if constexpr (std::is_integral_v<T>) return "an integer";
  else if constexpr (std::is_floating_point_v<T>) return "a number";
  else if constexpr (std::is_same_v<T, std::string>) return "a string";
  else return "the expected type";
}

}  // namespace tenax
