#pragma once
// events.jsonl: one JSON object per line, one line per fault, recovery or notable moment of a
// run. Every object has "t" (seconds of the run's own clock: simulated or dataset time) and
// "type" (a stable name such as "collision", "fault_start", "frame_dropped").

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "tenax/common/result.h"

namespace tenax {

// Appends events to a file as they happen; each line is flushed so that a crash loses at most the
// line being written. Not thread-safe: one owner per file.
//   EventLog log;
//   if (auto s = log.Open(out / "events.jsonl"); !s) return s;
//   log.Write(12.5, "collision", {{"x", 1.0}});
class EventLog {
 public:
  EventLog() = default;
  // Creates (truncates) the file.
  Status Open(const std::filesystem::path& path);
  // Writes {"t": t, "type": type, ...fields}. Without an open file it only counts.
  void Write(double t, const std::string& type, const nlohmann::json& fields = nlohmann::json::object());
  // How many events of each type were written.
  const std::map<std::string, int>& counts() const { return counts_; }

 private:
  std::ofstream out_;
  std::map<std::string, int> counts_;
};

// Writes `metrics` (a flat JSON object) to `path` atomically, pretty-printed.
Status WriteJsonAtomically(const std::filesystem::path& path, const nlohmann::json& metrics);

}  // namespace tenax
