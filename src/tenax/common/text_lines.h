#pragma once
// Line-oriented text files (trajectories, listings, CSV): the reading loop every reader shares.

#include <filesystem>
#include <functional>
#include <string>

#include "tenax/common/result.h"

namespace tenax {

// Calls `visit(line, where)` for each line of `path` that is neither blank nor a comment (first
// non-blank character '#'); `where` is "path:N" with N counted from 1, for error messages.
// Returns the first error `visit` returns, or an error naming the file when it cannot be opened.
Status ForEachDataLine(const std::filesystem::path& path,
                       const std::function<Status(const std::string& line, const std::string& where)>& visit);

}  // namespace tenax
