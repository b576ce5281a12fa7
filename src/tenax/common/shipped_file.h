#pragma once
// Files that ship with tenax (models/, worlds/ ...) are found by a relative path from, in order:
// the working folder, the executable's ../share/tenax and .. (an installed or build-tree tenax),
// and the source tree the program was built from.
//
//   std::filesystem::path p = FindShippedFile("models/ground_unet.onnx");

#include <filesystem>
#include <string>

namespace tenax {

// The first existing place for `relative`; an absolute path, or one found nowhere, comes back as
// given (so that the caller's "cannot open" error names it).
std::filesystem::path FindShippedFile(const std::string& relative);

}  // namespace tenax
