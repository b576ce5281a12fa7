// Place recognition (issue 4): precision and recall of the bag-of-words keyframe database on
// recorded sequences with ground truth. Every n-th frame is a "keyframe"; each is first a query
// against the keyframes older than --exclude-s seconds (so that the answer must be a revisit, not
// the previous frame), then added. A database keyframe is a true match when the two cameras are
// within --radius metres and --angle degrees of heading. Prints, per sequence and pooled:
// recall@1 and recall@K over the queries that have a true match in the database, and the
// precision / recall of the top-1 answer when answers below a score threshold are withheld.
//
//   build/bench/place_recognition_bench --vocabulary models/orb_vocabulary.tnxv
//       --dataset tum:DIR [--dataset tum:DIR2 ...] [--every 10] [--exclude-s 15] [--top-k 3]
//       [--radius 1.0] [--angle 30]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "tenax/io/frame_source.h"
#include "tenax/vlm/features.h"
#include "tenax/vlm/keyframe_database.h"
#include "tenax/vlm/vocabulary.h"

namespace {

using tenax::PlaceMatch;

struct Entry {
  double t;
  Eigen::Vector3d position;
  double heading;  // yaw of the optical axis in the world's xy plane
};

struct Query {
  bool has_positive = false;
  std::vector<PlaceMatch> hits;
  std::vector<bool> hit_true;
};

double HeadingOf(const tenax::SE3& T_W_C) {
  const Eigen::Vector3d z = T_W_C.R().col(2);
  return std::atan2(z.y(), z.x());
}

double AngleBetween(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * M_PI)); }

struct Totals {
  int queries = 0, with_positive = 0, top1 = 0, topk = 0;
  double transform_ms = 0.0, query_ms = 0.0;
  std::vector<Query> all;
};

void Print(const std::string& name, const Totals& t) {
  const double n = std::max(1, t.with_positive);
  std::printf("%-28s %7d %9d %8.3f %8.3f %9.2f %8.2f\n", name.c_str(), t.queries, t.with_positive, t.top1 / n,
              t.topk / n, t.transform_ms / std::max(1, t.queries), t.query_ms / std::max(1, t.queries));
}

}  // namespace

int main(int argc, char** argv) {
  std::string vocabulary_path = "models/orb_vocabulary.tnxv";
  std::vector<std::string> datasets;
  int every = 10, top_k = 3;
  double exclude_s = 15.0, radius = 1.0, angle_deg = 30.0;
  for (int i = 1; i < argc; i += 2) {
    const std::string f = argv[i];
    if (f == "--help" || i + 1 >= argc) {
      std::fprintf(stderr,
                   "usage: place_recognition_bench --vocabulary FILE --dataset SPEC [--dataset SPEC ...] [--every 10] "
                   "[--exclude-s 15] [--top-k 3] [--radius 1.0] [--angle 30]\n");
      return f == "--help" ? 0 : 2;
    }
    const std::string v = argv[i + 1];
    if (f == "--vocabulary") {
      vocabulary_path = v;
    } else if (f == "--dataset") {
      datasets.push_back(v);
    } else if (f == "--every") {
      every = std::max(1, std::stoi(v));
    } else if (f == "--exclude-s") {
      exclude_s = std::stod(v);
    } else if (f == "--top-k") {
      top_k = std::max(1, std::stoi(v));
    } else if (f == "--radius") {
      radius = std::stod(v);
    } else if (f == "--angle") {
      angle_deg = std::stod(v);
    } else {
      std::fprintf(stderr, "place_recognition_bench: unknown flag %s (see --help)\n", f.c_str());
      return 2;
    }
  }
  if (datasets.empty()) {
    std::fprintf(stderr, "place_recognition_bench: give at least one --dataset\n");
    return 2;
  }
  auto vocabulary = tenax::Vocabulary::Load(vocabulary_path);
  if (!vocabulary) {
    std::fprintf(stderr, "%s\n", vocabulary.error().message.c_str());
    return 1;
  }
  std::printf("place recognition: %s (%d words), every %d-th frame, older than %.0f s, true within %.1f m and %.0f deg\n",
              vocabulary_path.c_str(), vocabulary->words(), every, exclude_s, radius, angle_deg);
  std::printf("%-28s %7s %9s %8s %8s %9s %8s\n", "sequence", "queries", "w/ match", "recall@1",
              ("recall@" + std::to_string(top_k)).c_str(), "bow ms", "query ms");
  Totals pooled;
  const double angle = angle_deg * M_PI / 180.0;
  for (const std::string& spec : datasets) {
    auto source = tenax::OpenDataset(spec, std::nullopt);
    if (!source) {
      std::fprintf(stderr, "%s\n", source.error().message.c_str());
      return 1;
    }
    tenax::KeyframeDatabase db;
    std::vector<Entry> entries;
    Totals t;
    cv::Mat gray;
    for (int i = 0;; ++i) {
      auto next = (*source)->Next();
      if (!next) {
        std::fprintf(stderr, "%s\n", next.error().message.c_str());
        return 1;
      }
      if (!*next) break;
      const tenax::Frame& f = **next;
      if (i % every != 0 || !f.T_W_C) continue;
      if (f.image.channels() == 3) {
        cv::cvtColor(f.image, gray, cv::COLOR_BGR2GRAY);
      } else {
        gray = f.image;
      }
      const auto t0 = std::chrono::steady_clock::now();
      const tenax::Features features = tenax::DetectGridOrb(gray, tenax::FeatureOptions{});
      tenax::BowVector bow = vocabulary->Transform(features.descriptors);
      const auto t1 = std::chrono::steady_clock::now();
      const Entry e{f.t, f.T_W_C->translation(), HeadingOf(*f.T_W_C)};
      auto is_true = [&](int id) {
        const Entry& d = entries[id];
        return (d.position - e.position).head<2>().norm() < radius && AngleBetween(d.heading, e.heading) < angle;
      };
      auto old_enough = [&](int id) { return entries[id].t < e.t - exclude_s; };
      Query q;
      for (size_t k = 0; k < entries.size(); ++k) q.has_positive = q.has_positive || (old_enough(k) && is_true(k));
      q.hits = db.Query(bow, top_k, old_enough);
      const auto t2 = std::chrono::steady_clock::now();
      for (const auto& h : q.hits) q.hit_true.push_back(is_true(h.keyframe));
      bool any = false;
      for (size_t k = 0; k < q.hit_true.size(); ++k) any = any || q.hit_true[k];
      if (!q.hits.empty() || q.has_positive) ++t.queries;
      if (q.has_positive) {
        ++t.with_positive;
        t.top1 += !q.hit_true.empty() && q.hit_true[0];
        t.topk += any;
      }
      t.transform_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
      t.query_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
      if (!q.hits.empty() || q.has_positive) t.all.push_back(q);
      db.Add(static_cast<int>(entries.size()), std::move(bow));
      entries.push_back(e);
    }
    Print(spec, t);
    pooled.queries += t.queries;
    pooled.with_positive += t.with_positive;
    pooled.top1 += t.top1;
    pooled.topk += t.topk;
    pooled.transform_ms += t.transform_ms;
    pooled.query_ms += t.query_ms;
    pooled.all.insert(pooled.all.end(), t.all.begin(), t.all.end());
  }
  Print("pooled", pooled);
  // Precision / recall of the top-1 answer, withheld below a score threshold.
  std::printf("\n%-10s %9s %10s %9s\n", "min score", "answered", "precision", "recall");
  for (double tau : {0.0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.15, 0.20}) {
    int answered = 0, correct = 0;
    for (const Query& q : pooled.all) {
      if (q.hits.empty() || q.hits[0].score < tau) continue;
      ++answered;
      correct += q.hit_true[0];
    }
    std::printf("%-10.2f %9d %10.3f %9.3f\n", tau, answered, answered ? static_cast<double>(correct) / answered : 0.0,
                pooled.with_positive ? static_cast<double>(correct) / pooled.with_positive : 0.0);
  }
  return 0;
}
