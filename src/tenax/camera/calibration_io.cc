#include "tenax/camera/calibration_io.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "tenax/common/atomic_file.h"
#include "tenax/common/text_lines.h"

namespace tenax {
namespace {

Result<std::string> ReadText(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return Error{path.string() + ": cannot open calibration file"};
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// yaml-cpp follows YAML 1.2 and rejects OpenCV's "%YAML:1.0" directive; drop it (and the
// "!!opencv-matrix" tags do no harm).
std::string StripOpenCvDirective(const std::string& text) {
  if (text.rfind("%YAML:", 0) == 0) {
    const auto eol = text.find('\n');
    return eol == std::string::npos ? "" : text.substr(eol + 1);
  }
  return text;
}

Result<YAML::Node> ParseYaml(const std::filesystem::path& path, const std::string& text) {
  try {
    return YAML::Load(StripOpenCvDirective(text));
  } catch (const YAML::ParserException& e) {
    const int offset = text.rfind("%YAML:", 0) == 0 ? 1 : 0;
    return Error{path.string() + ":" + std::to_string(e.mark.line + 1 + offset) + ": YAML syntax error: " + e.msg};
  }
}

std::string LineOf(const std::filesystem::path& path, const YAML::Node& n, int offset = 0) {
  if (n && n.Mark().line >= 0) return path.string() + ":" + std::to_string(n.Mark().line + 1 + offset);
  return path.string();
}

Result<std::vector<double>> NumberList(const std::filesystem::path& path, const YAML::Node& parent,
                                       const std::string& key, size_t min_size, size_t max_size, int offset) {
  const YAML::Node n = parent[key];
  if (!n) return Error{path.string() + ": missing key '" + key + "'"};
  if (!n.IsSequence()) return Error{LineOf(path, n, offset) + ": '" + key + "' must be a list of numbers"};
  std::vector<double> out;
  try {
    for (const auto& x : n) out.push_back(x.as<double>());
  } catch (const YAML::Exception&) {
    return Error{LineOf(path, n, offset) + ": '" + key + "' holds a value that is not a number"};
  }
  if (out.size() < min_size || out.size() > max_size) {
    return Error{LineOf(path, n, offset) + ": '" + key + "' has " + std::to_string(out.size()) +
                 " numbers, expected " +
                 (min_size == max_size ? std::to_string(min_size)
                                       : std::to_string(min_size) + " to " + std::to_string(max_size))};
  }
  return out;
}

Result<Calibration> Finish(const std::filesystem::path& path, Calibration c) {
  std::string why;
  if (!c.camera.Check(&why)) return Error{path.string() + ": invalid camera: " + why};
  return c;
}

void SetDistortion(PinholeCamera* cam, const std::vector<double>& d) {
  for (size_t i = 0; i < d.size() && i < 5; ++i) cam->distortion[i] = d[i];
}

}  // namespace

Result<Calibration> ReadRosCameraInfo(const std::filesystem::path& path) {
  const auto text = ReadText(path);
  if (!text) return text.error();
  const auto root = ParseYaml(path, *text);
  if (!root) return root.error();
  const YAML::Node& y = *root;
  Calibration c;
  try {
    if (!y["image_width"] || !y["image_height"]) return Error{path.string() + ": missing image_width/image_height"};
    c.camera.width = y["image_width"].as<int>();
    c.camera.height = y["image_height"].as<int>();
  } catch (const YAML::Exception&) {
    return Error{LineOf(path, y["image_width"]) + ": image_width and image_height must be integers"};
  }
  if (!y["camera_matrix"]) return Error{path.string() + ": missing key 'camera_matrix'"};
  const auto k = NumberList(path, y["camera_matrix"], "data", 9, 9, 0);
  if (!k) return k.error();
  c.camera.fx = (*k)[0];
  c.camera.cx = (*k)[2];
  c.camera.fy = (*k)[4];
  c.camera.cy = (*k)[5];
  if (y["distortion_model"]) {
    const std::string model = y["distortion_model"].as<std::string>();
    if (model != "plumb_bob" && model != "radial-tangential" && model != "radtan") {
      return Error{LineOf(path, y["distortion_model"]) + ": distortion_model '" + model +
                   "' is not supported (plumb_bob only)"};
    }
  }
  if (y["distortion_coefficients"]) {
    const auto d = NumberList(path, y["distortion_coefficients"], "data", 0, 5, 0);
    if (!d) return d.error();
    SetDistortion(&c.camera, *d);
  }
  return Finish(path, c);
}

Result<Calibration> ReadOrbSlamSettings(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) return Error{path.string() + ": cannot open calibration file"};
  cv::FileStorage fs;
  try {
    if (!fs.open(path.string(), cv::FileStorage::READ)) return Error{path.string() + ": OpenCV cannot read the file"};
  } catch (const cv::Exception& e) {
    return Error{path.string() + ": OpenCV cannot parse the settings: " + e.msg};
  }
  const std::string prefix = fs["Camera1.fx"].empty() ? "Camera." : "Camera1.";
  auto num = [&](const std::string& key, double* out, bool required) -> Status {
    const cv::FileNode n = fs[prefix + key];
    if (n.empty()) {
      if (required) return Error{path.string() + ": missing key '" + prefix + key + "'"};
      return Status::Ok();
    }
    if (!n.isReal() && !n.isInt()) return Error{path.string() + ": '" + prefix + key + "' must be a number"};
    *out = static_cast<double>(n);
    return Status::Ok();
  };
  Calibration c;
  for (auto [key, out] : {std::pair{"fx", &c.camera.fx}, {"fy", &c.camera.fy}, {"cx", &c.camera.cx}, {"cy", &c.camera.cy}}) {
    if (Status s = num(key, out, true); !s) return s.error();
  }
  const char* dist_keys[5] = {"k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 5; ++i) {
    if (Status s = num(dist_keys[i], &c.camera.distortion[i], false); !s) return s.error();
  }
  // ORB-SLAM3 keeps the size in Camera.width/height; ORB-SLAM2 does not (then 0, unknown).
  double w = 0, h = 0;
  const std::string size_prefix = fs["Camera.width"].empty() ? prefix : "Camera.";
  if (!fs[size_prefix + "width"].empty()) w = static_cast<double>(fs[size_prefix + "width"]);
  if (!fs[size_prefix + "height"].empty()) h = static_cast<double>(fs[size_prefix + "height"]);
  c.camera.width = static_cast<int>(w);
  c.camera.height = static_cast<int>(h);
  return Finish(path, c);
}

Result<Calibration> ReadEurocSensorYaml(const std::filesystem::path& path) {
  const auto text = ReadText(path);
  if (!text) return text.error();
  const auto root = ParseYaml(path, *text);
  if (!root) return root.error();
  const int offset = text->rfind("%YAML:", 0) == 0 ? 1 : 0;
  const YAML::Node& y = *root;
  if (y["camera_model"] && y["camera_model"].as<std::string>() != "pinhole") {
    return Error{LineOf(path, y["camera_model"], offset) + ": camera_model '" + y["camera_model"].as<std::string>() +
                 "' is not supported (pinhole only)"};
  }
  if (y["distortion_model"] && y["distortion_model"].as<std::string>() != "radial-tangential") {
    return Error{LineOf(path, y["distortion_model"], offset) + ": distortion_model '" +
                 y["distortion_model"].as<std::string>() + "' is not supported (radial-tangential only)"};
  }
  const auto k = NumberList(path, y, "intrinsics", 4, 4, offset);
  if (!k) return k.error();
  const auto res = NumberList(path, y, "resolution", 2, 2, offset);
  if (!res) return res.error();
  Calibration c;
  c.camera.fx = (*k)[0];
  c.camera.fy = (*k)[1];
  c.camera.cx = (*k)[2];
  c.camera.cy = (*k)[3];
  c.camera.width = static_cast<int>((*res)[0]);
  c.camera.height = static_cast<int>((*res)[1]);
  if (y["distortion_coefficients"]) {
    const auto d = NumberList(path, y, "distortion_coefficients", 4, 5, offset);
    if (!d) return d.error();
    SetDistortion(&c.camera, *d);
  }
  if (y["T_BS"]) {
    const auto t = NumberList(path, y["T_BS"], "data", 16, 16, offset);
    if (!t) return t.error();
    Eigen::Matrix4d T;
    for (int i = 0; i < 16; ++i) T(i / 4, i % 4) = (*t)[i];
    c.T_B_C = SE3::FromMatrix(T);
  }
  return Finish(path, c);
}

Result<Calibration> ReadKittiCalib(const std::filesystem::path& path, int index) {
  std::ifstream in(path);
  if (!in) return Error{path.string() + ": cannot open calibration file"};
  const std::string key = "P" + std::to_string(index) + ":";
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind(key, 0) != 0) continue;
    std::istringstream s(line.substr(key.size()));
    std::vector<double> p;
    double v;
    while (s >> v) p.push_back(v);
    if (p.size() != 12) {
      return Error{path.string() + ":" + std::to_string(number) + ": " + key + " needs 12 numbers, got " +
                   std::to_string(p.size())};
    }
    Calibration c;
    c.camera.fx = p[0];
    c.camera.cx = p[2];
    c.camera.fy = p[5];
    c.camera.cy = p[6];
    return Finish(path, c);
  }
  return Error{path.string() + ": no line starting with '" + key + "'"};
}

Result<Calibration> ReadPlainCalib(const std::filesystem::path& path) {
  std::optional<Calibration> found;
  const Status status = ForEachDataLine(path, [&](const std::string& line, const std::string& where) -> Status {
    if (found) return Status::Ok();  // the first data line is the calibration
    std::istringstream s(line);
    std::vector<double> v;
    double x;
    while (s >> x) v.push_back(x);
    std::string rest;
    s.clear();
    if ((s >> rest) || !(v.size() == 4 || v.size() == 8 || v.size() == 9)) {
      return Error{where + ": expected 'fx fy cx cy [k1 k2 p1 p2 [k3]]' (4, 8 or 9 numbers), got '" + line + "'"};
    }
    Calibration c;
    c.camera.fx = v[0];
    c.camera.fy = v[1];
    c.camera.cx = v[2];
    c.camera.cy = v[3];
    for (size_t i = 4; i < v.size(); ++i) c.camera.distortion[i - 4] = v[i];
    found = c;
    return Status::Ok();
  });
  if (!status) return status.error();
  if (!found) return Error{path.string() + ": no calibration line"};
  return Finish(path, *found);
}

Result<Calibration> ReadCalibration(const std::filesystem::path& path) {
  const auto text = ReadText(path);
  if (!text) return text.error();
  const std::string& t = *text;
  if (t.find("camera_matrix") != std::string::npos) return ReadRosCameraInfo(path);
  if (t.find("Camera.fx") != std::string::npos || t.find("Camera1.fx") != std::string::npos) {
    return ReadOrbSlamSettings(path);
  }
  if (t.find("intrinsics") != std::string::npos) return ReadEurocSensorYaml(path);
  if (t.find("P0:") != std::string::npos) return ReadKittiCalib(path, 0);
  std::istringstream s(t);
  double x;
  if (s >> x) return ReadPlainCalib(path);
  return Error{path.string() +
               ": not a calibration format tenax knows (tried ROS camera_info, ORB-SLAM settings, EuRoC "
               "sensor.yaml, KITTI calib.txt, plain 'fx fy cx cy ...')"};
}

Status WriteRosCameraInfo(const std::filesystem::path& path, const PinholeCamera& c, const std::string& name) {
  std::ostringstream s;
  s.precision(17);  // max_digits10: the file reads back to the same doubles (a recording replays exactly)
  s << "# ROS camera_info format\n"
    << "image_width: " << c.width << "\nimage_height: " << c.height << "\ncamera_name: " << name << "\n"
    << "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << c.fx << ", 0, " << c.cx << ", 0, " << c.fy << ", "
    << c.cy << ", 0, 0, 1]\n"
    << "distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [";
  for (int i = 0; i < 5; ++i) s << (i ? ", " : "") << c.distortion[i];
  s << "]\n"
    << "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
    << "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [" << c.fx << ", 0, " << c.cx << ", 0, 0, " << c.fy
    << ", " << c.cy << ", 0, 0, 0, 1, 0]\n";
  return WriteFileAtomically(path, s.str());
}

}  // namespace tenax
