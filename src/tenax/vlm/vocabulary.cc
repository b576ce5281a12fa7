#include "tenax/vlm/vocabulary.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "tenax/common/atomic_file.h"
#include "tenax/common/byte_io.h"

namespace tenax {
namespace {

constexpr char kMagic[8] = {'T', 'N', 'X', 'V', 'O', 'C', '\0', '\0'};
constexpr size_t kNodeBytes = 4 + 4 + 8 + 32;
constexpr size_t kHeaderBytes = 8 + 4 * 4;

// Reads a value the caller has bounds-checked already (the node count fixes the file's size).
template <typename T>
T Get(const std::string& in, size_t* at) {
  T v;
  std::memcpy(&v, in.data() + *at, sizeof(T));
  *at += sizeof(T);
  return v;
}

// Bitwise majority of a set of 256-bit descriptors (the k-majority "mean").
Vocabulary::Descriptor Majority(const std::vector<const std::uint8_t*>& members) {
  std::array<int, 256> ones{};
  for (const std::uint8_t* d : members) {
    for (int bit = 0; bit < 256; ++bit) ones[bit] += (d[bit >> 3] >> (bit & 7)) & 1;
  }
  Vocabulary::Descriptor c{};
  for (int bit = 0; bit < 256; ++bit) {
    if (2 * ones[bit] > static_cast<int>(members.size())) c[bit >> 3] |= static_cast<std::uint8_t>(1u << (bit & 7));
  }
  return c;
}

Vocabulary::Descriptor Copy(const std::uint8_t* d) {
  Vocabulary::Descriptor c;
  std::memcpy(c.data(), d, 32);
  return c;
}

}  // namespace

int HammingDistance(const std::uint8_t* a, const std::uint8_t* b) {
  int d = 0;
  for (int i = 0; i < 32; i += 8) {
    std::uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    d += std::popcount(x ^ y);
  }
  return d;
}

void Vocabulary::Cluster(int node, const std::vector<const std::uint8_t*>& set, int depth, std::mt19937_64* rng,
                         const VocabularyOptions& o) {
  if (depth == o.levels || set.size() <= 1) {
    nodes_[node].word = static_cast<int>(word_nodes_.size());
    word_nodes_.push_back(node);
    return;
  }
  const int k = o.branching;
  std::vector<Descriptor> centres;
  std::vector<std::vector<const std::uint8_t*>> groups;
  if (static_cast<int>(set.size()) <= k) {
    // As DBoW2: too few descriptors to cluster, each becomes its own child.
    for (const std::uint8_t* d : set) {
      centres.push_back(Copy(d));
      groups.push_back({d});
    }
  } else {
    // k-means++ seeding: the next centre is drawn with probability proportional to the squared
    // distance to the nearest centre so far.
    std::uniform_int_distribution<size_t> pick(0, set.size() - 1);
    centres.push_back(Copy(set[pick(*rng)]));
    std::vector<double> d2(set.size(), std::numeric_limits<double>::max());
    while (static_cast<int>(centres.size()) < k) {
      double total = 0.0;
      for (size_t i = 0; i < set.size(); ++i) {
        const double d = HammingDistance(set[i], centres.back().data());
        d2[i] = std::min(d2[i], d * d);
        total += d2[i];
      }
      if (total <= 0.0) break;  // every descriptor equals a centre
      std::uniform_real_distribution<double> u(0.0, total);
      double r = u(*rng);
      size_t i = 0;
      for (; i + 1 < set.size(); ++i) {
        r -= d2[i];
        if (r <= 0.0) break;
      }
      centres.push_back(Copy(set[i]));
    }
    std::vector<int> assignment(set.size(), -1);
    for (int it = 0; it < o.kmeans_iterations; ++it) {
      bool changed = false;
      for (size_t i = 0; i < set.size(); ++i) {
        int best = 0, best_d = 257;
        for (size_t c = 0; c < centres.size(); ++c) {
          const int d = HammingDistance(set[i], centres[c].data());
          if (d < best_d) best_d = d, best = static_cast<int>(c);
        }
        if (assignment[i] != best) assignment[i] = best, changed = true;
      }
      groups.assign(centres.size(), {});
      for (size_t i = 0; i < set.size(); ++i) groups[assignment[i]].push_back(set[i]);
      if (!changed) break;
      for (size_t c = 0; c < centres.size(); ++c) {
        if (!groups[c].empty()) centres[c] = Majority(groups[c]);
      }
    }
  }
  for (size_t c = 0; c < centres.size(); ++c) {
    if (groups[c].empty()) continue;
    Node child;
    child.parent = node;
    child.centre = centres[c];
    nodes_.push_back(child);
    const int id = static_cast<int>(nodes_.size()) - 1;
    nodes_[node].children.push_back(id);
    Cluster(id, groups[c], depth + 1, rng, o);
  }
}

Result<Vocabulary> Vocabulary::Build(const std::vector<cv::Mat>& descriptors_per_image, const VocabularyOptions& o) {
  if (o.branching < 2 || o.levels < 1) return Error{"vocabulary: branching must be >= 2 and levels >= 1"};
  std::vector<const std::uint8_t*> all;
  for (const cv::Mat& d : descriptors_per_image) {
    if (d.empty()) continue;
    if (d.type() != CV_8U || d.cols != 32 || !d.isContinuous()) {
      return Error{"vocabulary: descriptors must be continuous CV_8U rows of 32 bytes (ORB)"};
    }
    for (int r = 0; r < d.rows; ++r) all.push_back(d.ptr<std::uint8_t>(r));
  }
  if (all.empty()) return Error{"vocabulary: no descriptors to build from"};
  Vocabulary v;
  v.branching_ = o.branching;
  v.levels_ = o.levels;
  v.nodes_.emplace_back();
  std::mt19937_64 rng(o.seed);
  v.Cluster(0, all, 0, &rng, o);
  // idf = log(N / n_i), N training images, n_i those that contain word i.
  std::vector<int> images_with(v.word_nodes_.size(), 0);
  int images = 0;
  for (const cv::Mat& d : descriptors_per_image) {
    if (d.empty()) continue;
    ++images;
    std::vector<int> words;
    for (int r = 0; r < d.rows; ++r) words.push_back(v.WordOf(d.ptr<std::uint8_t>(r)));
    std::sort(words.begin(), words.end());
    words.erase(std::unique(words.begin(), words.end()), words.end());
    for (int w : words) ++images_with[w];
  }
  for (size_t w = 0; w < v.word_nodes_.size(); ++w) {
    v.nodes_[v.word_nodes_[w]].idf = images_with[w] > 0 ? std::log(static_cast<double>(images) / images_with[w]) : 0.0;
  }
  const std::string bytes = v.Serialize();
  v.checksum_ = Crc32(bytes.data(), bytes.size());
  return v;
}

int Vocabulary::WordOf(const std::uint8_t* descriptor) const {
  int node = 0;
  while (!nodes_[node].children.empty()) {
    int best = nodes_[node].children.front(), best_d = 257;
    for (int c : nodes_[node].children) {
      const int d = HammingDistance(descriptor, nodes_[c].centre.data());
      if (d < best_d) best_d = d, best = c;
    }
    node = best;
  }
  return nodes_[node].word;
}

BowVector Vocabulary::Transform(const cv::Mat& descriptors) const {
  BowVector v;
  if (descriptors.empty() || nodes_.empty()) return v;
  std::map<int, double> weights;
  for (int r = 0; r < descriptors.rows; ++r) {
    const int w = WordOf(descriptors.ptr<std::uint8_t>(r));
    weights[w] += nodes_[word_nodes_[w]].idf;  // tf * idf, the 1/n of tf cancels in the L1 norm
  }
  double sum = 0.0;
  for (const auto& [w, x] : weights) sum += x;
  if (sum <= 0.0) return v;
  for (const auto& [w, x] : weights) {
    if (x > 0.0) v.emplace_back(w, x / sum);
  }
  return v;
}

double Vocabulary::Score(const BowVector& a, const BowVector& b) {
  // For L1-normalised non-negative vectors, |a - b|_1 = 2 - sum over shared words of
  // (a_i + b_i - |a_i - b_i|), so only the shared words need visiting.
  double shared = 0.0;
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i].first == b[j].first) {
      shared += a[i].second + b[j].second - std::abs(a[i].second - b[j].second);
      ++i, ++j;
    } else if (a[i].first < b[j].first) {
      ++i;
    } else {
      ++j;
    }
  }
  return 0.5 * shared;
}

std::string Vocabulary::Serialize() const {
  ByteWriter out;
  out.PutBytes(kMagic, sizeof(kMagic));
  out.Put<std::uint32_t>(kVersion);
  out.Put<std::uint32_t>(static_cast<std::uint32_t>(branching_));
  out.Put<std::uint32_t>(static_cast<std::uint32_t>(levels_));
  out.Put<std::uint32_t>(static_cast<std::uint32_t>(nodes_.size()));
  for (const Node& n : nodes_) {
    out.Put<std::int32_t>(n.parent);
    out.Put<std::int32_t>(n.word);
    out.Put<double>(n.idf);
    out.PutBytes(n.centre.data(), 32);
  }
  return std::move(out.bytes());
}

Status Vocabulary::Save(const std::filesystem::path& path) const {
  ByteWriter w;
  w.bytes() = Serialize();
  w.Put<std::uint32_t>(Crc32(w.bytes().data(), w.size()));
  return WriteFileAtomically(path, w.bytes());
}

Result<Vocabulary> Vocabulary::Load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open the vocabulary file"};
  std::ostringstream ss;
  ss << in.rdbuf();
  return Deserialize(ss.str(), path.string());
}

Result<Vocabulary> Vocabulary::Deserialize(const std::string& bytes, const std::string& name) {
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    return Error{name + ": not a tenax vocabulary (the file does not start with TNXVOC)"};
  }
  if (bytes.size() < kHeaderBytes + 4) return Error{name + ": truncated vocabulary (" + std::to_string(bytes.size()) + " bytes)"};
  size_t at = sizeof(kMagic);
  const auto version = Get<std::uint32_t>(bytes, &at);
  if (version > kVersion) {
    return Error{name + ": vocabulary format version " + std::to_string(version) + " is newer than this program's (" +
                 std::to_string(kVersion) + ")"};
  }
  Vocabulary v;
  v.branching_ = static_cast<int>(Get<std::uint32_t>(bytes, &at));
  v.levels_ = static_cast<int>(Get<std::uint32_t>(bytes, &at));
  const auto count = Get<std::uint32_t>(bytes, &at);
  const size_t expected = kHeaderBytes + static_cast<size_t>(count) * kNodeBytes + 4;
  if (bytes.size() < expected) {
    return Error{name + ": truncated vocabulary (" + std::to_string(bytes.size()) + " bytes, " + std::to_string(count) +
                 " nodes need " + std::to_string(expected) + ")"};
  }
  if (bytes.size() > expected) return Error{name + ": " + std::to_string(bytes.size() - expected) + " unexpected bytes at the end"};
  size_t crc_at = expected - 4;
  const auto stored = Get<std::uint32_t>(bytes, &crc_at);
  const std::uint32_t actual = Crc32(bytes.data(), expected - 4);
  if (stored != actual) return Error{name + ": checksum mismatch (the vocabulary file is corrupted)"};
  if (count == 0) return Error{name + ": a vocabulary without nodes"};
  v.nodes_.resize(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    Node& n = v.nodes_[i];
    n.parent = Get<std::int32_t>(bytes, &at);
    n.word = Get<std::int32_t>(bytes, &at);
    n.idf = Get<double>(bytes, &at);
    std::memcpy(n.centre.data(), bytes.data() + at, 32);
    at += 32;
    const bool parent_ok = i == 0 ? n.parent == -1 : (n.parent >= 0 && n.parent < static_cast<int>(i));
    if (!parent_ok) return Error{name + ": node " + std::to_string(i) + " has an invalid parent " + std::to_string(n.parent)};
    if (i > 0) v.nodes_[n.parent].children.push_back(static_cast<int>(i));
  }
  for (std::uint32_t i = 0; i < count; ++i) {
    const Node& n = v.nodes_[i];
    const bool leaf = n.children.empty();
    if (leaf != (n.word >= 0)) return Error{name + ": node " + std::to_string(i) + " is a leaf without a word or the reverse"};
    if (leaf) {
      if (n.word != static_cast<int>(v.word_nodes_.size())) return Error{name + ": words out of order at node " + std::to_string(i)};
      v.word_nodes_.push_back(static_cast<int>(i));
    }
  }
  v.checksum_ = actual;
  return v;
}

}  // namespace tenax
