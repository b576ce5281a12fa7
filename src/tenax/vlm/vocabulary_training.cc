#include "tenax/vlm/vocabulary_training.h"

#include <algorithm>
#include <chrono>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tenax/io/frame_source.h"

namespace fs = std::filesystem;

namespace tenax {
namespace {

cv::Mat Gray(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat g;
  cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  return g;
}

}  // namespace

Result<Vocabulary> TrainVocabulary(const std::vector<std::string>& datasets, const std::vector<fs::path>& image_dirs,
                                   const VocabularyTraining& o, VocabularyTrainingReport* report) {
  const auto start = std::chrono::steady_clock::now();
  const int every = std::max(1, o.every);
  std::vector<cv::Mat> descriptors;
  auto add = [&](const cv::Mat& image) {
    Features f = DetectGridOrb(Gray(image), o.features);
    if (!f.descriptors.empty()) descriptors.push_back(f.descriptors);
  };
  for (const std::string& spec : datasets) {
    auto source = OpenDataset(spec, std::nullopt);
    if (!source) return source.error();
    for (int i = 0;; ++i) {
      auto next = (*source)->Next();
      if (!next) return next.error();
      if (!*next) break;
      if (i % every == 0) add((*next)->image);
    }
  }
  for (const fs::path& dir : image_dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return Error{dir.string() + ": not a folder of images"};
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") files.push_back(e.path());
    }
    if (files.empty()) return Error{dir.string() + ": no .png or .jpg images"};
    std::sort(files.begin(), files.end());
    for (size_t i = 0; i < files.size(); i += every) {
      const cv::Mat image = cv::imread(files[i].string(), cv::IMREAD_GRAYSCALE);
      if (image.empty()) return Error{files[i].string() + ": cannot read the image"};
      add(image);
    }
  }
  if (descriptors.empty()) return Error{"vocabulary: no features found in the given images"};
  auto v = Vocabulary::Build(descriptors, o.vocabulary);
  if (report) {
    report->images = static_cast<int>(descriptors.size());
    report->descriptors = 0;
    for (const cv::Mat& d : descriptors) report->descriptors += d.rows;
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return v;
}

}  // namespace tenax
