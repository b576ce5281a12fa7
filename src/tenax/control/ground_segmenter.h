#pragma once
// Ground segmentation: camera image -> ground mask (8-bit, 255 = ground, at the image's size).
// Three implementations behind one interface: the simulator's true mask ("oracle"), a
// training-free colour model grown from the bottom of the image ("classical"), and a CNN run
// through OpenCV's dnn module from an ONNX file ("cnn", or any "onnx:FILE").
//
//   auto segmenter = MakeGroundSegmenter("cnn", SegmenterOptions{});
//   Result<cv::Mat> mask = (*segmenter)->Segment({frame.image, frame.ground_mask});

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tenax/common/result.h"
#include "tenax/common/yaml_fields.h"

namespace tenax {

struct SegmenterInput {
  cv::Mat bgr;        // CV_8UC3 (or CV_8UC1, treated as grey)
  cv::Mat true_mask;  // the simulator's mask; only the oracle reads it, and may be empty otherwise
};

class GroundSegmenter {
 public:
  virtual ~GroundSegmenter() = default;
  // The ground mask at the input's size, or an Error (no true mask for the oracle, a model that
  // fails on this input). Not thread-safe: one caller per instance.
  virtual Result<cv::Mat> Segment(const SegmenterInput& input) = 0;
  virtual std::string name() const = 0;
};

struct ClassicalSegmenterOptions {
  int work_width = 160;              // pixels; the image is resized to this width first
  double seed_height = 0.12;         // bottom band of the image assumed to be ground (fraction)
  double seed_width = 0.5;           // its width, centred (fraction)
  double max_mahalanobis = 3.5;      // colour distance to the seed model that still counts as ground
  int close_px = 2;                  // morphological closing radius at work size (fills grout lines)
};

struct CnnSegmenterOptions {
  std::string model = "models/ground_unet.onnx";  // ONNX file; relative paths are tried from the
                                                  // working folder, then from the executable's share
  int input_width = 160;                          // the model's input size
  int input_height = 120;
  std::vector<int> ground_classes = {1};          // output channels that mean ground
  double scale = 1.0 / 255.0;                     // pixel scaling before the model
  bool swap_rb = true;                            // feed RGB (true) or BGR (false)
};

struct SegmenterOptions {
  ClassicalSegmenterOptions classical;
  CnnSegmenterOptions cnn;
};

void ReadSegmenterOptions(YamlFields& fields, SegmenterOptions* options);

// "oracle", "classical", "cnn" (the shipped model) or "onnx:FILE". The error names the model file
// or lists the kinds.
Result<std::unique_ptr<GroundSegmenter>> MakeGroundSegmenter(const std::string& kind, const SegmenterOptions& options);

}  // namespace tenax
