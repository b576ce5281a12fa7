#include "tenax/io/tum_dataset_writer.h"

#include <cstdio>

#include <opencv2/imgcodecs.hpp>

#include "tenax/camera/calibration_io.h"
#include "tenax/common/atomic_file.h"
#include "tenax/io/list_frame_source.h"

namespace tenax {
namespace fs = std::filesystem;

Result<TumDatasetWriter> TumDatasetWriter::Create(const fs::path& dir, const PinholeCamera& camera, bool with_masks,
                                                  bool with_depth) {
  TumDatasetWriter w;
  w.dir_ = dir;
  w.with_masks_ = with_masks;
  w.with_depth_ = with_depth;
  for (const char* sub : {"rgb", "masks", "depth"}) {
    if (std::string(sub) == "masks" && !with_masks) continue;
    if (std::string(sub) == "depth" && !with_depth) continue;
    if (Status s = EnsureDirectory(dir / sub); !s) return s.error();
  }
  if (Status s = WriteRosCameraInfo(dir / "camera.yaml", camera, "tenax_sim"); !s) return s.error();
  const std::string header = "# timestamp filename\n";
  w.rgb_list_ = "# color images\n" + header;
  w.mask_list_ = "# ground masks (255 = ground)\n" + header;
  w.depth_list_ = "# depth images (16-bit, 5000 per metre)\n" + header;
  return w;
}

Status TumDatasetWriter::Add(double t, const cv::Mat& bgr, const cv::Mat& mask, const cv::Mat& depth_m,
                             const SE3& T_W_C) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", frames_);
  char stamp[32];
  std::snprintf(stamp, sizeof(stamp), "%.6f", t);
  const std::vector<int> fast_png = {cv::IMWRITE_PNG_COMPRESSION, 1};
  auto write = [&](const std::string& sub, const cv::Mat& image, std::string* list) -> Status {
    const fs::path path = dir_ / sub / name;
    if (!cv::imwrite(path.string(), image, fast_png)) return Error{path.string() + ": cannot write image"};
    *list += std::string(stamp) + " " + sub + "/" + name + "\n";
    return Status::Ok();
  };
  if (Status s = write("rgb", bgr, &rgb_list_); !s) return s;
  if (with_masks_) {
    if (mask.empty()) return Error{"TumDatasetWriter: a mask is required for every frame"};
    if (Status s = write("masks", mask, &mask_list_); !s) return s;
  }
  if (with_depth_) {
    if (depth_m.empty()) return Error{"TumDatasetWriter: a depth image is required for every frame"};
    cv::Mat depth16;
    depth_m.convertTo(depth16, CV_16U, ListFrameSource::kDepthFactor);
    if (Status s = write("depth", depth16, &depth_list_); !s) return s;
  }
  // The timestamp as written, so that the reader's association matches exactly.
  gt_.push_back({std::stod(stamp), T_W_C});
  ++frames_;
  return Status::Ok();
}

Status TumDatasetWriter::Finish() {
  if (Status s = WriteFileAtomically(dir_ / "rgb.txt", rgb_list_); !s) return s;
  if (with_masks_) {
    if (Status s = WriteFileAtomically(dir_ / "masks.txt", mask_list_); !s) return s;
  }
  if (with_depth_) {
    if (Status s = WriteFileAtomically(dir_ / "depth.txt", depth_list_); !s) return s;
  }
  return WriteTumTrajectory(dir_ / "groundtruth.txt", gt_);
}

}  // namespace tenax
