#pragma once
// A bag of binary words over ORB descriptors (Gálvez-López and Tardós, DBoW2): a vocabulary tree
// built by hierarchical k-majority clustering (k-means with Hamming distance and bitwise-majority
// centres, k-means++ seeding), leaves as words with idf weights, and tf-idf bag-of-words vectors
// compared by the L1 score. Written here because DBoW2/DBoW3/FBoW are not packaged by Debian; the
// clustering itself is a few dozen lines.
//
//   Vocabulary v = Vocabulary::Build(descriptors_per_image, VocabularyOptions{});
//   BowVector a = v.Transform(features.descriptors);
//   double s = Vocabulary::Score(a, b);  // 1: same words in the same proportions, 0: none shared
//
// File format (little-endian): "TNXVOC\0\0", uint32 version, uint32 branching, uint32 levels,
// uint32 node count, then per node int32 parent, int32 word (-1 inside the tree), float64 idf,
// 32 descriptor bytes; then a CRC-32 of everything before it. Written atomically.

#include <array>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "tenax/common/result.h"

namespace tenax {

struct VocabularyOptions {
  int branching = 10;  // k
  int levels = 4;      // L: up to k^L words
  int kmeans_iterations = 12;
  std::uint64_t seed = 1;
};

// Sparse tf-idf vector, sorted by word, L1-normalised.
using BowVector = std::vector<std::pair<int, double>>;

class Vocabulary {
 public:
  static constexpr std::uint32_t kVersion = 1;
  using Descriptor = std::array<std::uint8_t, 32>;

  // `descriptors_per_image`: one CV_8U matrix of 32-byte rows per training image (idf counts
  // images). Needs at least one descriptor.
  static Result<Vocabulary> Build(const std::vector<cv::Mat>& descriptors_per_image, const VocabularyOptions& options);
  // Errors name the file and what is wrong: missing, truncated, not a vocabulary, a newer
  // version, a checksum mismatch, an inconsistent tree.
  static Result<Vocabulary> Load(const std::filesystem::path& path);
  Status Save(const std::filesystem::path& path) const;

  int words() const { return static_cast<int>(word_nodes_.size()); }
  int branching() const { return branching_; }
  int levels() const { return levels_; }
  // The CRC-32 of the saved form: the vocabulary's identity (a saved map records it).
  std::uint32_t checksum() const { return checksum_; }

  int WordOf(const std::uint8_t* descriptor) const;
  BowVector Transform(const cv::Mat& descriptors) const;
  // L1 score 1 - |a - b|_1 / 2 of two L1-normalised vectors, in [0, 1].
  static double Score(const BowVector& a, const BowVector& b);

 private:
  struct Node {
    int parent = -1;
    int word = -1;
    double idf = 0.0;
    Descriptor centre{};
    std::vector<int> children;
  };
  std::string Serialize() const;
  static Result<Vocabulary> Deserialize(const std::string& bytes, const std::string& name);
  void Cluster(int node, const std::vector<const std::uint8_t*>& set, int depth, std::mt19937_64* rng,
               const VocabularyOptions& options);

  int branching_ = 0, levels_ = 0;
  std::vector<Node> nodes_;     // nodes_[0] is the root
  std::vector<int> word_nodes_; // word id -> node
  std::uint32_t checksum_ = 0;
};

int HammingDistance(const std::uint8_t* a, const std::uint8_t* b);

}  // namespace tenax
