#include "tenax/common/yaml_fields.h"

#include <fstream>
#include <sstream>

namespace tenax {

Result<YAML::Node> LoadYamlFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return Error{path.string() + ": cannot open file"};
  std::stringstream text;
  text << in.rdbuf();
  try {
    return YAML::Load(text.str());
  } catch (const YAML::ParserException& e) {
    return Error{path.string() + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg};
  }
}

YamlFields::YamlFields(const YAML::Node& node, std::string file, std::string path)
    : YamlFields(node, std::move(file), std::move(path), std::make_shared<Shared>()) {}

YamlFields::YamlFields(const YAML::Node& node, std::string file, std::string path,
                       std::shared_ptr<Shared> shared)
    : node_(node), file_(std::move(file)), path_(std::move(path)), shared_(std::move(shared)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    RecordError(node_, (path_.empty() ? std::string("the document") : path_) + " must be a mapping of key: value");
    node_ = YAML::Node();
  }
}

YAML::Node YamlFields::Lookup(const std::string& key) {
  used_.insert(key);
  if (!node_ || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  return node_[key];
}

std::string YamlFields::FullKey(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void YamlFields::RecordError(const YAML::Node& at, const std::string& what) {
  std::string where = file_;
  if (at && at.Mark().line >= 0) {
    where += ':';
    where += std::to_string(at.Mark().line + 1);
  }
  shared_->errors.push_back(where + ": " + what);
}

YamlFields& YamlFields::Child(const std::string& key) {
  YAML::Node child = Lookup(key);
  children_.push_back(std::unique_ptr<YamlFields>(
      new YamlFields(child ? child : YAML::Node(), file_, FullKey(key), shared_)));
  return *children_.back();
}

void YamlFields::Fail(const std::string& key, const std::string& why) {
  const YAML::Node value = (node_ && node_.IsMap()) ? node_[key] : YAML::Node();
  RecordError(value ? value : node_, FullKey(key) + ": " + why);
}

void YamlFields::CollectUnknownKeys() {
  for (auto& child : children_) child->CollectUnknownKeys();
  if (!node_ || !node_.IsMap()) return;
  for (const auto& item : node_) {
    const std::string key = item.first.as<std::string>();
    if (used_.count(key) == 0) {
      std::string known;
      for (const auto& k : used_) {
        if (!known.empty()) known += ", ";
        known += k;
      }
      RecordError(item.first, "unknown key '" + FullKey(key) + "'" +
                                  (known.empty() ? "" : " (known keys here: " + known + ")"));
    }
  }
}

Status YamlFields::Finish() {
  CollectUnknownKeys();
  if (shared_->errors.empty()) return Status::Ok();
  std::string all;
  for (const auto& e : shared_->errors) {
    if (!all.empty()) all += '\n';
    all += e;
  }
  return Error{all};
}

}  // namespace tenax
