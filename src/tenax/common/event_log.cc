#include "tenax/common/event_log.h"

#include "tenax/common/atomic_file.h"

namespace tenax {

Status EventLog::Open(const std::filesystem::path& path) {
  out_.open(path, std::ios::out | std::ios::trunc);
  if (!out_) return Error{path.string() + ": cannot open for writing"};
  return Status::Ok();
}

void EventLog::Write(double t, const std::string& type, const nlohmann::json& fields) {
  ++counts_[type];
  if (!out_.is_open()) return;
  nlohmann::json line = {{"t", t}, {"type", type}};
  for (const auto& [key, value] : fields.items()) line[key] = value;
  out_ << line.dump() << '\n';
  out_.flush();
}

Status WriteJsonAtomically(const std::filesystem::path& path, const nlohmann::json& metrics) {
  return WriteFileAtomically(path, metrics.dump(2) + "\n");
}

}  // namespace tenax
