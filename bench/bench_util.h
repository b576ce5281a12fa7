#pragma once
// Small helpers the episode benchmarks share: comma-separated lists from the command line and
// numbers read from a run's metrics (-1 when absent or null, printed as "not measured").

#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tenax::bench {

inline std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

inline double Num(const nlohmann::json& m, const char* k) {
  return m.contains(k) && m[k].is_number() ? m[k].get<double>() : -1.0;
}

}  // namespace tenax::bench
