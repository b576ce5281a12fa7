#include "tenax/common/text_lines.h"

#include <fstream>

namespace tenax {

Status ForEachDataLine(const std::filesystem::path& path,
                       const std::function<Status(const std::string& line, const std::string& where)>& visit) {
  std::ifstream in(path);
  if (!in) return Error{path.string() + ": cannot open file"};
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // files written on Windows
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    if (Status s = visit(line, path.string() + ":" + std::to_string(number)); !s) return s;
  }
  return Status::Ok();
}

}  // namespace tenax
