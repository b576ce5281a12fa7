#include "tenax/io/list_frame_source.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace tenax {

ListFrameSource::ListFrameSource(std::string kind, std::string root, std::vector<ImageEntry> entries,
                                 PinholeCamera camera, std::string calibration_name, Trajectory gt,
                                 bool gt_position_only, DatasetOptions options)
    : kind_(std::move(kind)),
      root_(std::move(root)),
      entries_(std::move(entries)),
      camera_(camera),
      calibration_name_(std::move(calibration_name)),
      gt_(std::move(gt)),
      gt_position_only_(gt_position_only),
      options_(options) {}

Status CheckMonotonic(const std::vector<ImageEntry>& entries) {
  for (size_t i = 1; i < entries.size(); ++i) {
    if (!(entries[i].t > entries[i - 1].t)) {
      return Error{entries[i].where + ": timestamp " + std::to_string(entries[i].t) +
                   " is not after the previous one (" + std::to_string(entries[i - 1].t) + ")"};
    }
  }
  return Status::Ok();
}

Result<std::optional<Frame>> ListFrameSource::Next() {
  if (failed_) return *failed_;
  if (next_ >= entries_.size()) return std::optional<Frame>();
  const ImageEntry& e = entries_[next_];
  auto fail = [&](const std::string& why) -> Result<std::optional<Frame>> {
    failed_ = Error{why};
    return *failed_;
  };
  if (!std::filesystem::exists(e.image)) return fail(e.where + ": image file " + e.image.string() + " does not exist");
  Frame f;
  f.index = static_cast<int>(next_);
  f.t = e.t;
  f.source_name = e.image.string();
  f.image = cv::imread(e.image.string(), cv::IMREAD_UNCHANGED);
  if (f.image.empty()) return fail(e.where + ": cannot read image " + e.image.string());
  if (f.image.depth() != CV_8U) {
    // 16-bit greyscale (some datasets) is scaled down to 8 bits.
    double lo = 0, hi = 0;
    cv::minMaxLoc(f.image, &lo, &hi);
    f.image.convertTo(f.image, CV_8U, f.image.depth() == CV_16U ? 1.0 / 256.0 : 255.0 / std::max(hi, 1e-9));
  }
  if (f.image.channels() == 4) cv::cvtColor(f.image, f.image, cv::COLOR_BGRA2BGR);
  if (camera_.width == 0 && camera_.height == 0) {
    camera_.width = f.image.cols;
    camera_.height = f.image.rows;
  }
  if (f.image.cols != camera_.width || f.image.rows != camera_.height) {
    return fail(e.image.string() + ": image is " + std::to_string(f.image.cols) + "x" + std::to_string(f.image.rows) +
                " but the calibration (" + calibration_name_ + ") is for " + std::to_string(camera_.width) + "x" +
                std::to_string(camera_.height));
  }
  if (options_.read_masks && !e.mask.empty()) {
    f.ground_mask = cv::imread(e.mask.string(), cv::IMREAD_GRAYSCALE);
    if (f.ground_mask.empty()) return fail(e.where + ": cannot read mask " + e.mask.string());
    if (f.ground_mask.size() != f.image.size()) return fail(e.mask.string() + ": mask size differs from the image's");
  }
  if (options_.read_depth && !e.depth.empty()) {
    const cv::Mat raw = cv::imread(e.depth.string(), cv::IMREAD_UNCHANGED);
    if (raw.empty() || raw.type() != CV_16UC1) return fail(e.where + ": cannot read 16-bit depth " + e.depth.string());
    raw.convertTo(f.depth_m, CV_32F, 1.0 / kDepthFactor);
  }
  if (auto T = PoseAt(gt_, e.t, options_.gt_max_gap_s)) {
    f.T_W_C = *T;
    f.gt_position_only = gt_position_only_;
  }
  ++next_;
  return std::optional<Frame>(std::move(f));
}

std::string ListFrameSource::Describe() const {
  return kind_ + ": " + root_ + " (" + std::to_string(entries_.size()) + " frames, " +
         (gt_.empty() ? std::string("no ground truth") : std::to_string(gt_.size()) + " ground-truth poses") + ")";
}

}  // namespace tenax
