#include "tenax/control/ground_segmenter.h"

#include <algorithm>
#include <filesystem>

#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "tenax/common/shipped_file.h"

namespace tenax {
namespace {
namespace fs = std::filesystem;

class OracleSegmenter : public GroundSegmenter {
 public:
  Result<cv::Mat> Segment(const SegmenterInput& in) override {
    if (in.true_mask.empty()) return Error{"oracle segmenter: no true ground mask with this frame (simulator only)"};
    return in.true_mask;
  }
  std::string name() const override { return "oracle"; }
};

// A training-free segmenter: the bottom-centre band of the image is assumed to be ground (the
// camera is pitched to see the floor just ahead), a Gaussian colour model in Lab is fitted to it,
// pixels within a Mahalanobis distance are ground candidates, and only the candidates connected
// to the seed band are kept (region growing by connected components). Hand-written because no
// library offers this paper-specific bootstrap; each step is an OpenCV primitive.
class ClassicalSegmenter : public GroundSegmenter {
 public:
  explicit ClassicalSegmenter(ClassicalSegmenterOptions o) : o_(o) {}

  Result<cv::Mat> Segment(const SegmenterInput& in) override {
    if (in.bgr.empty()) return Error{"classical segmenter: empty image"};
    const int ww = std::min(o_.work_width, in.bgr.cols);
    const int wh = std::max(8, static_cast<int>(std::lround(static_cast<double>(in.bgr.rows) * ww / in.bgr.cols)));
    cv::Mat small, bgr;
    cv::resize(in.bgr, small, cv::Size(ww, wh), 0, 0, cv::INTER_AREA);
    if (small.channels() == 1) cv::cvtColor(small, bgr, cv::COLOR_GRAY2BGR); else bgr = small;
    cv::GaussianBlur(bgr, bgr, cv::Size(5, 5), 0);
    cv::Mat lab;  // 8-bit Lab: L scaled to 0..255, a and b offset by 128
    cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
    const int sh = std::max(2, static_cast<int>(wh * o_.seed_height));
    const int sw = std::max(4, static_cast<int>(ww * o_.seed_width));
    const cv::Rect seed((ww - sw) / 2, wh - sh, sw, sh);
    // Colour model of the seed: mean and covariance (regularised: a uniform floor has none).
    cv::Mat samples;
    lab(seed).clone().reshape(1, seed.area()).convertTo(samples, CV_64F);
    cv::Mat cov, mean;
    cv::calcCovarMatrix(samples, cov, mean, cv::COVAR_NORMAL | cv::COVAR_ROWS | cv::COVAR_SCALE, CV_64F);
    cov += cv::Mat::diag(cv::Mat(cv::Vec3d(9.0, 2.0, 2.0)));
    const cv::Mat icov = cov.inv(cv::DECOMP_CHOLESKY);
    // The quadratic form's coefficients, once, as floats for the per-pixel loop.
    const float q00 = static_cast<float>(icov.at<double>(0, 0)), q11 = static_cast<float>(icov.at<double>(1, 1));
    const float q22 = static_cast<float>(icov.at<double>(2, 2)), q01 = static_cast<float>(2 * icov.at<double>(0, 1));
    const float q02 = static_cast<float>(2 * icov.at<double>(0, 2)), q12 = static_cast<float>(2 * icov.at<double>(1, 2));
    const float m0 = static_cast<float>(mean.at<double>(0)), m1 = static_cast<float>(mean.at<double>(1));
    const float m2 = static_cast<float>(mean.at<double>(2));
    const float limit = static_cast<float>(o_.max_mahalanobis * o_.max_mahalanobis);
    cv::Mat candidate(wh, ww, CV_8UC1);
    for (int y = 0; y < wh; ++y) {
      const cv::Vec3b* row = lab.ptr<cv::Vec3b>(y);
      uint8_t* out = candidate.ptr<uint8_t>(y);
      for (int x = 0; x < ww; ++x) {
        const float d0 = row[x][0] - m0, d1 = row[x][1] - m1, d2 = row[x][2] - m2;
        const float q = d0 * (q00 * d0 + q01 * d1 + q02 * d2) + d1 * (q11 * d1 + q12 * d2) + q22 * d2 * d2;
        out[x] = q < limit ? 255 : 0;
      }
    }
    if (o_.close_px > 0) {
      const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * o_.close_px + 1, 2 * o_.close_px + 1));
      cv::morphologyEx(candidate, candidate, cv::MORPH_CLOSE, k);
    }
    // Keep the candidate regions that touch the seed band.
    cv::Mat labels;
    const int n = cv::connectedComponents(candidate, labels, 4, CV_32S);
    std::vector<uint8_t> keep(n, 0);
    for (int y = seed.y; y < seed.y + seed.height; ++y) {
      for (int x = seed.x; x < seed.x + seed.width; ++x) {
        const int l = labels.at<int>(y, x);
        if (l > 0) keep[l] = 1;
      }
    }
    cv::Mat grown(wh, ww, CV_8UC1);
    for (int y = 0; y < wh; ++y) {
      const int* l = labels.ptr<int>(y);
      uint8_t* out = grown.ptr<uint8_t>(y);
      for (int x = 0; x < ww; ++x) out[x] = keep[l[x]] ? 255 : 0;
    }
    cv::Mat full;
    cv::resize(grown, full, in.bgr.size(), 0, 0, cv::INTER_NEAREST);
    return full;
  }
  std::string name() const override { return "classical"; }

 private:
  ClassicalSegmenterOptions o_;
};

class CnnSegmenter : public GroundSegmenter {
 public:
  CnnSegmenter(cv::dnn::Net net, CnnSegmenterOptions o, std::string name)
      : net_(std::move(net)), o_(std::move(o)), name_(std::move(name)) {}

  Result<cv::Mat> Segment(const SegmenterInput& in) override {
    if (in.bgr.empty()) return Error{name_ + ": empty image"};
    cv::Mat bgr = in.bgr;
    if (bgr.channels() == 1) cv::cvtColor(bgr, bgr, cv::COLOR_GRAY2BGR);
    const cv::Mat blob = cv::dnn::blobFromImage(bgr, o_.scale, cv::Size(o_.input_width, o_.input_height),
                                                cv::Scalar(), o_.swap_rb, false, CV_32F);
    cv::Mat out;
    try {
      net_.setInput(blob);
      out = net_.forward();
    } catch (const cv::Exception& e) {
      return Error{name_ + ": inference failed: " + e.msg};
    }
    if (out.dims != 4 || out.size[0] != 1) return Error{name_ + ": expected a 1 x C x H x W output"};
    const int channels = out.size[1], h = out.size[2], w = out.size[3];
    for (int c : o_.ground_classes) {
      if (c < 0 || c >= channels) {
        return Error{name_ + ": ground class " + std::to_string(c) + " is not among the model's " +
                     std::to_string(channels) + " output channels"};
      }
    }
    cv::Mat mask(h, w, CV_8UC1);
    const float* data = out.ptr<float>();
    const size_t plane = static_cast<size_t>(h) * w;
    std::vector<char> is_ground(channels, 0);
    for (int c : o_.ground_classes) is_ground[c] = 1;
    for (int i = 0; i < h * w; ++i) {
      int best = 0;
      float best_v = data[i];
      for (int c = 1; c < channels; ++c) {
        const float v = data[c * plane + i];
        if (v > best_v) best_v = v, best = c;
      }
      mask.data[i] = is_ground[best] ? 255 : 0;
    }
    cv::Mat full;
    cv::resize(mask, full, in.bgr.size(), 0, 0, cv::INTER_NEAREST);
    return full;
  }
  std::string name() const override { return name_; }

 private:
  cv::dnn::Net net_;
  CnnSegmenterOptions o_;
  std::string name_;
};

}  // namespace

void ReadSegmenterOptions(YamlFields& f, SegmenterOptions* o) {
  YamlFields& c = f.Child("classical");
  c.Get("work_width", &o->classical.work_width);
  c.Get("seed_height", &o->classical.seed_height);
  c.Get("seed_width", &o->classical.seed_width);
  c.Get("max_mahalanobis", &o->classical.max_mahalanobis);
  c.Get("close_px", &o->classical.close_px);
  YamlFields& n = f.Child("cnn");
  n.Get("model", &o->cnn.model);
  n.Get("input_width", &o->cnn.input_width);
  n.Get("input_height", &o->cnn.input_height);
  n.Get("ground_classes", &o->cnn.ground_classes);
  n.Get("scale", &o->cnn.scale);
  n.Get("swap_rb", &o->cnn.swap_rb);
}

Result<std::unique_ptr<GroundSegmenter>> MakeGroundSegmenter(const std::string& kind, const SegmenterOptions& o) {
  if (kind == "oracle") return std::unique_ptr<GroundSegmenter>(std::make_unique<OracleSegmenter>());
  if (kind == "classical") return std::unique_ptr<GroundSegmenter>(std::make_unique<ClassicalSegmenter>(o.classical));
  if (kind == "cnn" || kind.rfind("onnx:", 0) == 0) {
    CnnSegmenterOptions cnn = o.cnn;
    if (kind != "cnn") cnn.model = kind.substr(5);
    const fs::path path = FindShippedFile(cnn.model);
    if (!fs::exists(path)) return Error{cnn.model + ": ONNX model file does not exist"};
    cv::dnn::Net net;
    try {
      net = cv::dnn::readNetFromONNX(path.string());
    } catch (const cv::Exception& e) {
      return Error{path.string() + ": OpenCV cannot load the ONNX model: " + e.msg};
    }
    if (net.empty()) return Error{path.string() + ": OpenCV loaded an empty network"};
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    return std::unique_ptr<GroundSegmenter>(std::make_unique<CnnSegmenter>(std::move(net), cnn, kind));
  }
  return Error{"unknown segmenter '" + kind + "' (oracle, classical, cnn, onnx:FILE)"};
}

}  // namespace tenax
