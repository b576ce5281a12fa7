// tenax vocabulary build: trains the bag-of-words vocabulary for place recognition.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "tenax/vlm/vocabulary_training.h"

namespace tenax::app {

void AddVocabularyCommand(CLI::App& app, Action* action) {
  struct Args {
    std::vector<std::string> datasets, images;
    std::string out;
    VocabularyTraining training;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("vocabulary", "Bag-of-words vocabulary for place recognition");
  cmd->require_subcommand(1);
  CLI::App* build = cmd->add_subcommand("build", "Train a vocabulary tree (hierarchical k-majority over ORB)");
  build->add_option("--dataset", a->datasets, "dataset spec (tum:DIR, euroc:DIR, ...); repeatable");
  build->add_option("--images", a->images, "folder of .png/.jpg images; repeatable");
  build->add_option("--every", a->training.every, "use every n-th frame")->capture_default_str()->check(CLI::PositiveNumber);
  build->add_option("--branching", a->training.vocabulary.branching, "k, children per node")
      ->capture_default_str()
      ->check(CLI::Range(2, 64));
  build->add_option("--levels", a->training.vocabulary.levels, "L, depth of the tree")
      ->capture_default_str()
      ->check(CLI::Range(1, 8));
  build->add_option("--seed", a->training.vocabulary.seed, "k-means++ seed")->capture_default_str();
  build->add_option("--out", a->out, "vocabulary file to write")->required();
  build->callback([=] {
    *action = [=]() -> int {
      if (a->datasets.empty() && a->images.empty()) return Fail("vocabulary build: give --dataset or --images");
      std::vector<std::filesystem::path> dirs(a->images.begin(), a->images.end());
      VocabularyTrainingReport report;
      auto v = TrainVocabulary(a->datasets, dirs, a->training, &report);
      if (!v) return Fail(v.error().message);
      if (Status s = v->Save(a->out); !s) return Fail(s.error().message);
      std::printf("vocabulary: %d words (k %d, L %d) from %d images, %ld descriptors, %.1f s -> %s (crc %08x)\n",
                  v->words(), v->branching(), v->levels(), report.images, report.descriptors, report.seconds,
                  a->out.c_str(), v->checksum());
      return 0;
    };
  });
}

}  // namespace tenax::app
