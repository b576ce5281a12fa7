#include "tenax/vlm/vocabulary.h"

#include <filesystem>
#include <fstream>
#include <random>

#include <map>

#include <gtest/gtest.h>

#include "tenax/vlm/keyframe_database.h"

namespace tenax {
namespace {

namespace fs = std::filesystem;

// Descriptors drawn around `centres` with a few flipped bits: "images" that each show a few of
// the "objects".
cv::Mat NoisyCopies(const std::vector<cv::Mat>& centres, const std::vector<int>& which, int per, std::mt19937_64* rng) {
  std::uniform_int_distribution<int> bit(0, 255);
  cv::Mat out(0, 32, CV_8U);
  for (int c : which) {
    for (int i = 0; i < per; ++i) {
      cv::Mat d = centres[c].clone();
      for (int f = 0; f < 8; ++f) {
        const int b = bit(*rng);
        d.at<uint8_t>(0, b / 8) ^= static_cast<uint8_t>(1u << (b % 8));
      }
      out.push_back(d);
    }
  }
  return out;
}

struct Fixture {
  std::vector<cv::Mat> centres;
  std::vector<cv::Mat> images;
  std::mt19937_64 rng{7};
  Fixture() {
    cv::RNG cv_rng(7);  // its own generator: OpenCV's global one depends on what ran before
    for (int c = 0; c < 60; ++c) {
      cv::Mat d(1, 32, CV_8U);
      cv_rng.fill(d, cv::RNG::UNIFORM, 0, 256);
      centres.push_back(d);
    }
    for (int i = 0; i < 30; ++i) {
      std::vector<int> which;
      for (int k = 0; k < 6; ++k) which.push_back((i * 2 + k) % 60);
      images.push_back(NoisyCopies(centres, which, 10, &rng));
    }
  }
};

fs::path TempFile(const std::string& name) { return fs::temp_directory_path() / ("tenax_vocabulary_test_" + name); }

TEST(Vocabulary, SimilarImagesScoreHighAndDifferentOnesLow) {
  Fixture fx;
  VocabularyOptions o;
  o.branching = 6;
  o.levels = 3;
  auto v = Vocabulary::Build(fx.images, o);
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_GT(v->words(), 30);
  EXPECT_LE(v->words(), 216);
  // A new view of image 4's objects against image 4 and against an image of other objects.
  const cv::Mat again = NoisyCopies(fx.centres, {8, 9, 10, 11, 12, 13}, 10, &fx.rng);
  const cv::Mat other = NoisyCopies(fx.centres, {40, 41, 42, 43, 44, 45}, 10, &fx.rng);
  const BowVector a = v->Transform(fx.images[4]), b = v->Transform(again), c = v->Transform(other);
  EXPECT_NEAR(Vocabulary::Score(a, a), 1.0, 1e-12);
  EXPECT_GT(Vocabulary::Score(a, b), 0.5);
  EXPECT_LT(Vocabulary::Score(a, c), 0.05);
  double sum = 0.0;
  for (const auto& [w, x] : a) sum += x;
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

TEST(Vocabulary, SaveAndLoadGiveTheSameWordsAndIdentity) {
  Fixture fx;
  auto v = Vocabulary::Build(fx.images, VocabularyOptions{});
  ASSERT_TRUE(v);
  const fs::path file = TempFile("roundtrip.tnxv");
  ASSERT_TRUE(v->Save(file));
  auto w = Vocabulary::Load(file);
  ASSERT_TRUE(w) << w.error().message;
  EXPECT_EQ(w->words(), v->words());
  EXPECT_EQ(w->checksum(), v->checksum());
  for (const cv::Mat& img : fx.images) {
    const BowVector a = v->Transform(img), b = w->Transform(img);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].first, b[i].first);
      EXPECT_DOUBLE_EQ(a[i].second, b[i].second);
    }
  }
  fs::remove(file);
}

TEST(Vocabulary, BadFilesAreClearErrorsNamingTheFile) {
  Fixture fx;
  auto v = Vocabulary::Build(fx.images, VocabularyOptions{});
  ASSERT_TRUE(v);
  const fs::path file = TempFile("bad.tnxv");
  ASSERT_TRUE(v->Save(file));
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& b) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << b;
  };
  auto expect_error = [&](const std::string& what) {
    auto r = Vocabulary::Load(file);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find(file.string()), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
  };
  write(bytes.substr(0, bytes.size() / 2));
  expect_error("truncated");
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  write(flipped);
  expect_error("checksum");
  std::string newer = bytes;
  newer[8] = 9;  // the version field
  write(newer);
  expect_error("newer");
  write("hello, not a vocabulary at all");
  expect_error("not a tenax vocabulary");
  fs::remove(file);
  expect_error("cannot open");
}

TEST(KeyframeDatabase, AnswersTheMostSimilarKeyframesThatTheFilterAccepts) {
  Fixture fx;
  auto v = Vocabulary::Build(fx.images, VocabularyOptions{});
  ASSERT_TRUE(v);
  KeyframeDatabase db;
  for (int i = 0; i < 30; ++i) db.Add(i, v->Transform(fx.images[i]));
  const BowVector q = v->Transform(NoisyCopies(fx.centres, {20, 21, 22, 23, 24, 25}, 10, &fx.rng));  // image 10
  auto hits = db.Query(q, 3);
  ASSERT_EQ(hits.size(), 3u);
  EXPECT_EQ(hits[0].keyframe, 10);
  EXPECT_GE(hits[0].score, hits[1].score);
  EXPECT_GE(hits[1].score, hits[2].score);
  // Neighbouring images share objects: 9 and 11 (4 of 6 with image 10) outscore every image
  // that shares none (|i - 10| >= 3).
  std::map<int, double> score;
  for (const PlaceMatch& h : db.Query(q, 30)) score[h.keyframe] = h.score;
  double unrelated = 0.0;
  for (const auto& [k, sc] : score) {
    if (std::abs(k - 10) >= 3) unrelated = std::max(unrelated, sc);
  }
  EXPECT_GT(score[9], unrelated);
  EXPECT_GT(score[11], unrelated);
  hits = db.Query(q, 3, [](int k) { return k != 10; });
  EXPECT_NE(hits[0].keyframe, 10);
  db.Remove(10);
  EXPECT_EQ(db.size(), 29);
  EXPECT_NE(db.Query(q, 1)[0].keyframe, 10);
}

}  // namespace
}  // namespace tenax
