#include "tenax/report/png_file.h"

#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "tenax/common/atomic_file.h"

namespace tenax {

Status WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<uchar> png;
  if (image.empty() || !cv::imencode(".png", image, png)) return Error{path.string() + ": cannot encode the PNG"};
  return WriteFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace tenax
