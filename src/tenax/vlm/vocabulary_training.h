#pragma once
// Training a vocabulary (vocabulary.h) from images: every n-th frame of datasets, or every n-th
// image file of a folder, through the same grid ORB the front-end's keyframes use.
//
//   VocabularyTraining t;  t.every = 5;
//   auto v = TrainVocabulary({"tum:out/sim_default"}, {}, t, &report);

#include <filesystem>
#include <string>
#include <vector>

#include "tenax/common/result.h"
#include "tenax/vlm/features.h"
#include "tenax/vlm/vocabulary.h"

namespace tenax {

struct VocabularyTraining {
  int every = 5;  // use every n-th frame / image
  FeatureOptions features;
  VocabularyOptions vocabulary;
};

struct VocabularyTrainingReport {
  int images = 0;
  long descriptors = 0;
  double seconds = 0.0;
};

// `datasets`: OpenDataset specs (tum:DIR ...); `image_dirs`: folders of .png/.jpg files (sorted by
// name, no calibration needed). Errors name the dataset or file.
Result<Vocabulary> TrainVocabulary(const std::vector<std::string>& datasets,
                                   const std::vector<std::filesystem::path>& image_dirs,
                                   const VocabularyTraining& options, VocabularyTrainingReport* report);

}  // namespace tenax
