#pragma once
// The common part of the file-based readers: a list of (time, image file) entries read lazily,
// with ground truth and validation (readable image, size matching the calibration).

#include <string>
#include <vector>

#include "tenax/geometry/trajectory.h"
#include "tenax/io/frame_source.h"

namespace tenax {

struct ImageEntry {
  double t = 0.0;
  std::filesystem::path image;
  std::filesystem::path mask;   // optional
  std::filesystem::path depth;  // optional, 16-bit PNG
  std::string where;            // "rgb.txt:12", for messages
};

class ListFrameSource : public FrameSource {
 public:
  // `calibration_name` names the calibration file in size-mismatch errors. `gt` holds T_W_C.
  ListFrameSource(std::string kind, std::string root, std::vector<ImageEntry> entries, PinholeCamera camera,
                  std::string calibration_name, Trajectory gt, bool gt_position_only, DatasetOptions options);

  Result<std::optional<Frame>> Next() override;
  const PinholeCamera& camera() const override { return camera_; }
  int size() const override { return static_cast<int>(entries_.size()); }
  std::string Describe() const override;

  // Depth PNGs store depth * this factor (TUM's convention: 5000 per metre).
  static constexpr double kDepthFactor = 5000.0;

 private:
  std::string kind_;
  std::string root_;
  std::vector<ImageEntry> entries_;
  PinholeCamera camera_;
  std::string calibration_name_;
  Trajectory gt_;
  bool gt_position_only_;
  DatasetOptions options_;
  size_t next_ = 0;
  std::optional<Error> failed_;
};

// Checks that the entries' timestamps increase strictly; the error names the entry's place.
Status CheckMonotonic(const std::vector<ImageEntry>& entries);

}  // namespace tenax
