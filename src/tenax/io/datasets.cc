#include "tenax/io/datasets.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "tenax/camera/calibration_io.h"
#include "tenax/common/text_lines.h"
#include "tenax/io/list_frame_source.h"

namespace tenax {
namespace fs = std::filesystem;

namespace {

std::string Where(const fs::path& file, int line) { return file.string() + ":" + std::to_string(line); }

// Reads "t path" lines (TUM's rgb.txt, depth.txt, masks.txt).
Result<std::vector<ImageEntry>> ReadTimedList(const fs::path& list, const fs::path& dir) {
  std::vector<ImageEntry> out;
  const Status status = ForEachDataLine(list, [&](const std::string& line, const std::string& where) -> Status {
    std::istringstream s(line);
    ImageEntry e;
    std::string name, rest;
    if (!(s >> e.t >> name) || (s >> rest) || !std::isfinite(e.t)) {
      return Error{where + ": expected 'timestamp filename', got '" + line + "'"};
    }
    e.image = dir / name;
    e.where = where;
    out.push_back(std::move(e));
    return Status::Ok();
  });
  if (!status) return status.error();
  if (Status s = CheckMonotonic(out); !s) return s.error();
  return out;
}

// Reads one number a line (KITTI times.txt, an image folder's times file).
Result<std::vector<double>> ReadTimes(const fs::path& file) {
  std::vector<double> out;
  const Status status = ForEachDataLine(file, [&](const std::string& line, const std::string& where) -> Status {
    std::istringstream s(line);
    double t;
    std::string rest;
    if (!(s >> t) || (s >> rest) || !std::isfinite(t)) return Error{where + ": expected one timestamp, got '" + line + "'"};
    if (!out.empty() && t <= out.back()) {
      return Error{where + ": timestamp " + std::to_string(t) + " is not after the previous one (" +
                   std::to_string(out.back()) + ")"};
    }
    out.push_back(t);
    return Status::Ok();
  });
  if (!status) return status.error();
  return out;
}

// Splits a CSV line into fields, trimming spaces.
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string field;
  while (std::getline(s, field, ',')) {
    const auto a = field.find_first_not_of(" \t\r");
    const auto b = field.find_last_not_of(" \t\r");
    out.push_back(a == std::string::npos ? "" : field.substr(a, b - a + 1));
  }
  return out;
}

Result<double> ParseNumber(const std::string& text, const std::string& where) {
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
    return v;
  } catch (const std::exception&) {
    return Error{where + ": '" + text + "' is not a number"};
  }
}

// EuRoC timestamps are integer nanoseconds.
Result<double> ParseNanoseconds(const std::string& text, const std::string& where) {
  try {
    size_t used = 0;
    const long long ns = std::stoll(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
    return static_cast<double>(ns / 1000000000LL) + static_cast<double>(ns % 1000000000LL) * 1e-9;
  } catch (const std::exception&) {
    return Error{where + ": '" + text + "' is not a timestamp in integer nanoseconds"};
  }
}

Result<Trajectory> ReadEurocGroundTruth(const fs::path& file, const std::optional<SE3>& T_B_C, bool position_only) {
  Trajectory out;
  const size_t needed = position_only ? 4 : 8;
  const Status status = ForEachDataLine(file, [&](const std::string& line, const std::string& where) -> Status {
    const auto f = SplitCsv(line);
    if (f.size() < needed) {
      return Error{where + ": expected at least " + std::to_string(needed) + " comma-separated values, got " +
                   std::to_string(f.size())};
    }
    auto t = ParseNanoseconds(f[0], where);
    if (!t) return t.error();
    double v[7] = {0, 0, 0, 1, 0, 0, 0};
    for (size_t i = 1; i < needed; ++i) {
      auto x = ParseNumber(f[i], where);
      if (!x) return x.error();
      v[i - 1] = *x;
    }
    if (!out.empty() && *t <= out.back().t) return Error{where + ": timestamp " + f[0] + " is not after the previous one"};
    const Eigen::Quaterniond q_W_B(v[3], v[4], v[5], v[6]);
    if (std::abs(q_W_B.norm() - 1.0) > 0.1) return Error{where + ": quaternion is not unit-norm"};
    const SE3 T_W_B(q_W_B, Eigen::Vector3d(v[0], v[1], v[2]));
    // Position-only ground truth: the camera is placed at the measured point, rotation unknown.
    out.push_back({*t, position_only ? T_W_B : (T_B_C ? T_W_B * *T_B_C : T_W_B)});
    return Status::Ok();
  });
  if (!status) return status.error();
  return out;
}

Result<Trajectory> ReadKittiPoses(const fs::path& file, const std::vector<double>& times) {
  Trajectory out;
  const Status status = ForEachDataLine(file, [&](const std::string& line, const std::string& where) -> Status {
    std::istringstream s(line);
    std::vector<double> p;
    double v;
    while (s >> v) p.push_back(v);
    s.clear();
    std::string rest;
    if (p.size() != 12 || (s >> rest)) {
      return Error{where + ": expected 12 numbers (a 3x4 pose, row-major), got '" + line + "'"};
    }
    if (out.size() >= times.size()) {
      return Error{where + ": more poses than timestamps (" + std::to_string(times.size()) + ")"};
    }
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 12; ++i) T(i / 4, i % 4) = p[i];
    out.push_back({times[out.size()], SE3::FromMatrix(T)});
    return Status::Ok();
  });
  if (!status) return status.error();
  return out;
}

// A TUM trajectory when the file exists, else an empty one.
Result<Trajectory> ReadOptionalTumTrajectory(const fs::path& file) {
  if (!fs::exists(file)) return Trajectory{};
  return ReadTumTrajectory(file);
}

bool IsImageFile(const fs::path& p) {
  static const std::set<std::string> kExt = {".png", ".jpg", ".jpeg", ".bmp", ".pgm", ".ppm", ".tif", ".tiff"};
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return kExt.count(ext) > 0;
}

Status RequireDir(const fs::path& dir, const std::string& what) {
  if (!fs::is_directory(dir)) return Error{dir.string() + ": " + what + " folder does not exist"};
  return Status::Ok();
}

// A video file through cv::VideoCapture.
class VideoFrameSource : public FrameSource {
 public:
  VideoFrameSource(fs::path file, PinholeCamera camera, std::string calibration_name, double fps)
      : file_(std::move(file)), camera_(camera), calibration_name_(std::move(calibration_name)), fps_(fps) {}

  Status Open() {
    if (!fs::exists(file_)) return Error{file_.string() + ": video file does not exist"};
    if (!capture_.open(file_.string(), cv::CAP_ANY)) return Error{file_.string() + ": OpenCV cannot open the video"};
    const double container_fps = capture_.get(cv::CAP_PROP_FPS);
    if (container_fps > 0 && std::isfinite(container_fps)) fps_ = container_fps;
    frames_ = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_COUNT));
    return Status::Ok();
  }

  Result<std::optional<Frame>> Next() override {
    if (failed_) return *failed_;
    Frame f;
    if (!capture_.read(f.image) || f.image.empty()) return std::optional<Frame>();
    f.index = index_++;
    // Container timestamps can be missing or repeat; the frame index at the stream's rate cannot.
    f.t = f.index / fps_;
    f.source_name = file_.string() + "#" + std::to_string(f.index);
    if (camera_.width == 0 && camera_.height == 0) {
      camera_.width = f.image.cols;
      camera_.height = f.image.rows;
    }
    if (f.image.cols != camera_.width || f.image.rows != camera_.height) {
      failed_ = Error{file_.string() + ": frames are " + std::to_string(f.image.cols) + "x" +
                      std::to_string(f.image.rows) + " but the calibration (" + calibration_name_ + ") is for " +
                      std::to_string(camera_.width) + "x" + std::to_string(camera_.height)};
      return *failed_;
    }
    return std::optional<Frame>(std::move(f));
  }
  const PinholeCamera& camera() const override { return camera_; }
  int size() const override { return frames_ > 0 ? frames_ : -1; }
  std::string Describe() const override {
    return "video: " + file_.string() + " (" + std::to_string(frames_) + " frames at " + std::to_string(fps_) + " fps)";
  }

 private:
  fs::path file_;
  PinholeCamera camera_;
  std::string calibration_name_;
  double fps_;
  cv::VideoCapture capture_;
  int frames_ = -1;
  int index_ = 0;
  std::optional<Error> failed_;
};

}  // namespace

Result<std::unique_ptr<FrameSource>> OpenTumDataset(const fs::path& dir, const PinholeCamera& camera,
                                                    const std::string& calibration_name,
                                                    const DatasetOptions& options) {
  if (Status s = RequireDir(dir, "TUM dataset"); !s) return s.error();
  auto entries = ReadTimedList(dir / "rgb.txt", dir);
  if (!entries) return entries.error();
  // Simulator datasets list masks and depth with the same timestamps as the images.
  auto attach = [&](const std::string& list, fs::path ImageEntry::*member) -> Status {
    if (!fs::exists(dir / list)) return Status::Ok();
    auto extra = ReadTimedList(dir / list, dir);
    if (!extra) return extra.error();
    size_t j = 0;
    for (auto& e : *entries) {
      while (j < extra->size() && (*extra)[j].t < e.t - 1e-6) ++j;
      if (j < extra->size() && std::abs((*extra)[j].t - e.t) <= 1e-6) e.*member = (*extra)[j].image;
    }
    return Status::Ok();
  };
  if (Status s = attach("masks.txt", &ImageEntry::mask); !s) return s.error();
  if (Status s = attach("depth.txt", &ImageEntry::depth); !s) return s.error();
  auto gt = ReadOptionalTumTrajectory(dir / "groundtruth.txt");
  if (!gt) return gt.error();
  return std::unique_ptr<FrameSource>(std::make_unique<ListFrameSource>(
      "tum", dir.string(), std::move(*entries), camera, calibration_name, std::move(*gt), false, options));
}

Result<std::unique_ptr<FrameSource>> OpenEurocDataset(const fs::path& dir, const PinholeCamera& camera,
                                                      const std::optional<SE3>& T_B_C,
                                                      const std::string& calibration_name,
                                                      const DatasetOptions& options) {
  const fs::path cam_dir = dir / "mav0" / "cam0";
  if (Status s = RequireDir(cam_dir, "EuRoC mav0/cam0"); !s) return s.error();
  const fs::path csv = cam_dir / "data.csv";
  std::vector<ImageEntry> entries;
  const Status listed = ForEachDataLine(csv, [&](const std::string& line, const std::string& where) -> Status {
    const auto f = SplitCsv(line);
    if (f.size() != 2) return Error{where + ": expected 'timestamp [ns],filename', got '" + line + "'"};
    auto t = ParseNanoseconds(f[0], where);
    if (!t) return t.error();
    entries.push_back({*t, cam_dir / "data" / f[1], {}, {}, where});
    return Status::Ok();
  });
  if (!listed) return listed.error();
  if (Status s = CheckMonotonic(entries); !s) return s.error();
  Trajectory gt;
  bool position_only = false;
  const fs::path state = dir / "mav0" / "state_groundtruth_estimate0" / "data.csv";
  const fs::path leica = dir / "mav0" / "leica0" / "data.csv";
  if (fs::exists(state)) {
    auto r = ReadEurocGroundTruth(state, T_B_C, false);
    if (!r) return r.error();
    gt = std::move(*r);
  } else if (fs::exists(leica)) {
    auto r = ReadEurocGroundTruth(leica, std::nullopt, true);
    if (!r) return r.error();
    gt = std::move(*r);
    position_only = true;
  }
  return std::unique_ptr<FrameSource>(std::make_unique<ListFrameSource>(
      "euroc", dir.string(), std::move(entries), camera, calibration_name, std::move(gt), position_only, options));
}

Result<std::unique_ptr<FrameSource>> OpenKittiDataset(const fs::path& dir, const PinholeCamera& camera,
                                                      const std::string& calibration_name,
                                                      const DatasetOptions& options) {
  if (Status s = RequireDir(dir / "image_0", "KITTI image_0"); !s) return s.error();
  auto times = ReadTimes(dir / "times.txt");
  if (!times) return times.error();
  std::vector<ImageEntry> entries;
  for (size_t i = 0; i < times->size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06zu.png", i);
    entries.push_back({(*times)[i], dir / "image_0" / name, {}, {}, Where(dir / "times.txt", static_cast<int>(i + 1))});
  }
  Trajectory gt;
  fs::path poses = dir / "poses.txt";
  if (!fs::exists(poses)) poses = dir.parent_path().parent_path() / "poses" / (dir.filename().string() + ".txt");
  if (fs::exists(poses)) {
    auto r = ReadKittiPoses(poses, *times);
    if (!r) return r.error();
    gt = std::move(*r);
  }
  return std::unique_ptr<FrameSource>(std::make_unique<ListFrameSource>(
      "kitti", dir.string(), std::move(entries), camera, calibration_name, std::move(gt), false, options));
}

Result<std::unique_ptr<FrameSource>> OpenImageFolder(const fs::path& dir, const PinholeCamera& camera,
                                                     const std::string& calibration_name,
                                                     const DatasetOptions& options) {
  if (Status s = RequireDir(dir, "image"); !s) return s.error();
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && IsImageFile(e.path())) images.push_back(e.path());
  }
  std::sort(images.begin(), images.end());
  if (images.empty()) return Error{dir.string() + ": no image files (png, jpg, bmp, pgm, ppm, tif) in the folder"};
  std::vector<double> times;
  fs::path times_file;
  for (const char* name : {"times.txt", "timestamps.txt"}) {
    if (fs::exists(dir / name)) {
      times_file = dir / name;
      break;
    }
  }
  if (!times_file.empty()) {
    auto r = ReadTimes(times_file);
    if (!r) return r.error();
    if (r->size() != images.size()) {
      return Error{times_file.string() + ": " + std::to_string(r->size()) + " timestamps for " +
                   std::to_string(images.size()) + " images"};
    }
    times = std::move(*r);
  } else {
    for (size_t i = 0; i < images.size(); ++i) times.push_back(static_cast<double>(i) / options.default_fps);
  }
  std::vector<ImageEntry> entries;
  for (size_t i = 0; i < images.size(); ++i) {
    entries.push_back({times[i], images[i], {}, {},
                       times_file.empty() ? images[i].string() : Where(times_file, static_cast<int>(i + 1))});
  }
  auto gt = ReadOptionalTumTrajectory(dir / "groundtruth.txt");
  if (!gt) return gt.error();
  return std::unique_ptr<FrameSource>(std::make_unique<ListFrameSource>(
      "images", dir.string(), std::move(entries), camera, calibration_name, std::move(*gt), false, options));
}

Result<std::unique_ptr<FrameSource>> OpenVideo(const fs::path& file, const PinholeCamera& camera,
                                               const std::string& calibration_name, const DatasetOptions& options) {
  auto source = std::make_unique<VideoFrameSource>(file, camera, calibration_name, options.default_fps);
  if (Status s = source->Open(); !s) return s.error();
  return std::unique_ptr<FrameSource>(std::move(source));
}

void ReadDatasetOptions(YamlFields& f, DatasetOptions* o) {
  f.Get("gt_max_gap_s", &o->gt_max_gap_s);
  f.Get("default_fps", &o->default_fps);
  f.Get("read_masks", &o->read_masks);
  f.Get("read_depth", &o->read_depth);
  if (!(o->gt_max_gap_s > 0)) f.Fail("gt_max_gap_s", "must be positive seconds");
  if (!(o->default_fps > 0)) f.Fail("default_fps", "must be positive");
}

namespace {

const std::set<std::string> kKinds = {"tum", "euroc", "kitti", "images", "video"};

// "kind:LOCATION" with a known kind, else ("", spec).
std::pair<std::string, std::string> SplitSpec(const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon != std::string::npos && kKinds.count(spec.substr(0, colon))) {
    return {spec.substr(0, colon), spec.substr(colon + 1)};
  }
  return {"", spec};
}

}  // namespace

fs::path DatasetLocation(const std::string& spec) { return SplitSpec(spec).second; }

Result<std::unique_ptr<FrameSource>> OpenDataset(const std::string& spec, const std::optional<fs::path>& camera_file,
                                                 const DatasetOptions& options) {
  auto [kind, location] = SplitSpec(spec);
  if (kind.empty()) {
    const fs::path format = fs::path(location) / "FORMAT";
    std::ifstream in(format);
    if (!(in >> kind) || !kKinds.count(kind)) {
      return Error{"dataset '" + spec +
                   "': give its kind as tum:DIR, euroc:DIR, kitti:DIR, images:DIR or video:FILE (no readable " +
                   format.string() + " names it)"};
    }
  }
  const fs::path where(location);
  if (!fs::exists(where)) return Error{where.string() + ": dataset does not exist"};
  // Calibration: given, or found in the dataset.
  fs::path calib_path;
  if (camera_file) {
    calib_path = *camera_file;
  } else {
    std::vector<fs::path> candidates;
    const fs::path dir = kind == "video" ? where.parent_path() : where;
    candidates.push_back(dir / "camera.yaml");
    if (kind == "kitti") candidates.push_back(dir / "calib.txt");
    if (kind == "euroc") candidates.push_back(dir / "mav0" / "cam0" / "sensor.yaml");
    for (const auto& c : candidates) {
      if (fs::exists(c)) {
        calib_path = c;
        break;
      }
    }
    if (calib_path.empty()) {
      std::string tried;
      for (const auto& c : candidates) tried += (tried.empty() ? "" : ", ") + c.string();
      return Error{"dataset " + where.string() + ": no calibration found (looked for " + tried +
                   "); give one with --camera FILE"};
    }
  }
  auto calibration = ReadCalibration(calib_path);
  if (!calibration) return calibration.error();
  // EuRoC's body-to-camera transform lives in sensor.yaml even when camera.yaml gives intrinsics.
  std::optional<SE3> T_B_C = calibration->T_B_C;
  if (kind == "euroc" && !T_B_C) {
    const fs::path sensor = where / "mav0" / "cam0" / "sensor.yaml";
    if (fs::exists(sensor)) {
      auto s = ReadEurocSensorYaml(sensor);
      if (!s) return s.error();
      T_B_C = s->T_B_C;
    }
  }
  const std::string name = calib_path.string();
  if (kind == "tum") return OpenTumDataset(where, calibration->camera, name, options);
  if (kind == "euroc") return OpenEurocDataset(where, calibration->camera, T_B_C, name, options);
  if (kind == "kitti") return OpenKittiDataset(where, calibration->camera, name, options);
  if (kind == "images") return OpenImageFolder(where, calibration->camera, name, options);
  return OpenVideo(where, calibration->camera, name, options);
}

}  // namespace tenax
