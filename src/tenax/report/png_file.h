#pragma once
// A picture written as a PNG file, atomically (common/atomic_file.h): a crash leaves the old
// file or the new one.
//
//   if (auto s = WritePng(out / "plots" / "top_view.png", image); !s) return s.error();

#include <filesystem>

#include <opencv2/core.hpp>

#include "tenax/common/result.h"

namespace tenax {

// An image OpenCV cannot encode (empty, or of a depth PNG does not hold) is an error naming the file.
Status WritePng(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace tenax
