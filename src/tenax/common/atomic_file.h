#pragma once
// Writes that never leave a half-written file behind: write to a temporary file in the same
// folder, fsync it, then rename it over the target (rename is atomic on POSIX file systems).

#include <filesystem>
#include <string_view>

#include "tenax/common/result.h"

namespace tenax {

// Replaces `path` with `contents` atomically. On failure `path` is untouched and the error names
// the file and the system's reason.
Status WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

// Creates `dir` and its parents if needed; the error names the folder.
Status EnsureDirectory(const std::filesystem::path& dir);

}  // namespace tenax
