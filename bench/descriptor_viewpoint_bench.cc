// How well do feature descriptors match across a change of viewpoint, in the simulator's worlds?
// Relocalisation fails near the map because too few query features find their map point by
// descriptor (docs/BENCHMARKS.md). This bench isolates that step: pairs of rendered views with
// true poses and depth, the same grid-ORB keypoints in both, and each descriptor computed at
// those keypoints; a keypoint of view A whose 3-D point (from A's depth) projects unoccluded
// within 3 px of a keypoint of view B has a true match there. Per descriptor and viewpoint
// offset (distance / 1 m + angle / 30°, as the relocalisation diagnosis buckets them) it prints
// the share of matchable keypoints whose nearest neighbour in B is right, and the correct matches
// and precision after Lowe's ratio test.
//
//   build/tenax simulate --world lab --queries 300 --seed 2000 --out out/q_lab
//   build/bench/descriptor_viewpoint_bench --dataset out/q_lab [--pairs 40] [--seed 1]

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "tenax/io/frame_source.h"
#include "tenax/vlm/features.h"
#include "tenax/vlm/planar_pose.h"

namespace {

using tenax::Frame;
using tenax::SE3;

struct View {
  Frame frame;
  cv::Mat gray;
  tenax::Features orb;
  std::vector<float> depth;  // per ORB keypoint: the rendered depth at its pixel (0: none)
};

// The rendered depth at a pixel (nearest, clamped to the image), or 0 where there is none.
float DepthAt(const cv::Mat& depth_m, const cv::Point2f& px) {
  const int u = std::clamp(static_cast<int>(std::lround(px.x)), 0, depth_m.cols - 1);
  const int v = std::clamp(static_cast<int>(std::lround(px.y)), 0, depth_m.rows - 1);
  const float z = depth_m.at<float>(v, u);
  return z > 0.05f ? z : 0.0f;
}

struct Tally {
  int pairs = 0;
  long matchable = 0, nn_right = 0, accepted = 0, accepted_right = 0;
  int seeds_right = 0;  // the planar RANSAC seed on 2-NN matches within 0.1 m and 2 degrees of the truth
};

// The keypoints of b within 3 px of where keypoint k of a projects (unoccluded), or none.
std::vector<std::vector<int>> TrueMatches(const View& a, const View& b, const std::vector<cv::KeyPoint>& b_keypoints,
                                          const tenax::PinholeCamera& cam) {
  std::vector<std::vector<int>> truth(a.orb.keypoints.size());
  const SE3 T_B_A = b.frame.T_W_C->Inverse() * *a.frame.T_W_C;
  const tenax::KeypointGrid grid(b_keypoints, cam.width, cam.height, 16.0);
  for (size_t k = 0; k < a.orb.keypoints.size(); ++k) {
    const cv::Point2f& px = a.orb.keypoints[k].pt;
    if (a.depth[k] <= 0) continue;
    const Eigen::Vector3d p_B = T_B_A * (cam.Unproject(Eigen::Vector2d(px.x, px.y)) * a.depth[k]);
    const auto q = cam.Project(p_B);
    if (!q || p_B.z() < 0.05) continue;
    const int qu = static_cast<int>(std::lround(q->x())), qv = static_cast<int>(std::lround(q->y()));
    if (qu < 0 || qv < 0 || qu >= b.frame.depth_m.cols || qv >= b.frame.depth_m.rows) continue;
    const float zb = b.frame.depth_m.at<float>(qv, qu);
    if (!(zb > 0.05f) || std::abs(zb - p_B.z()) > 0.03 * p_B.z() + 0.02) continue;  // occluded
    grid.ForEachWithin(q->x(), q->y(), 3.0, [&](int j) {
      const cv::Point2f& d = b_keypoints[j].pt;
      if (std::hypot(d.x - q->x(), d.y - q->y()) < 3.0) truth[k].push_back(j);
    });
  }
  return truth;
}

// Descriptors at the given keypoints; rows follow the keypoints, a dropped keypoint's row is empty
// (marked in `kept`).
struct Described {
  cv::Mat rows;
  std::vector<bool> kept;
};

Described Describe(const std::string& kind, const cv::Mat& gray, const tenax::Features& orb, double size_factor) {
  Described out;
  out.kept.assign(orb.keypoints.size(), false);
  if (kind == "orb") {
    out.rows = orb.descriptors;
    out.kept.assign(orb.keypoints.size(), true);
    return out;
  }
  std::vector<cv::KeyPoint> kps = orb.keypoints;
  for (size_t i = 0; i < kps.size(); ++i) {
    kps[i].class_id = static_cast<int>(i);
    kps[i].octave = 0;
    kps[i].size = static_cast<float>(orb.keypoints[i].size * size_factor);
  }
  cv::Ptr<cv::Feature2D> f;
  if (kind == "sift" || kind == "rootsift") f = cv::SIFT::create();
  if (kind == "brisk") f = cv::BRISK::create();
  cv::Mat d;
  f->compute(gray, kps, d);
  if (d.empty()) return out;
  const int type = d.type();
  out.rows = cv::Mat::zeros(static_cast<int>(orb.keypoints.size()), d.cols, type);
  for (size_t r = 0; r < kps.size(); ++r) {
    d.row(static_cast<int>(r)).copyTo(out.rows.row(kps[r].class_id));
    out.kept[kps[r].class_id] = true;
  }
  if (kind == "rootsift") {
    for (int r = 0; r < out.rows.rows; ++r) {
      cv::Mat row = out.rows.row(r);
      const double l1 = cv::norm(row, cv::NORM_L1);
      if (l1 > 0) row /= l1;
      cv::sqrt(row, row);
    }
  }
  return out;
}

// The given rows of a descriptor matrix, in that order.
cv::Mat RowsOf(const cv::Mat& rows, const std::vector<int>& which) {
  cv::Mat out(static_cast<int>(which.size()), rows.cols, rows.type());
  for (size_t r = 0; r < which.size(); ++r) rows.row(which[r]).copyTo(out.row(static_cast<int>(r)));
  return out;
}

// Options of the seed-stage emulation: how A's perfect points are spoilt.
struct SeedOptions {
  int map_points = 0;         // A's points limited to this many (random; 0: all)
  double depth_noise = 0.0;   // relative Gaussian noise on A's depths
  double up_error_deg = 0.0;  // the up direction tilted about the optical axis
};

// The relocaliser's seed stage (relocalizer.cc, VerifyPlanar) with perfect map points: A's
// keypoints lifted with A's depth, each B keypoint's 2 nearest A descriptors (ORB: at most 64
// bits), two-point planar RANSAC. True when the seed is within 0.1 m and 2 degrees of the truth.
bool SeedIsRight(const View& a, const View& b, const Described& da, const Described& db,
                 const std::vector<cv::KeyPoint>& b_keypoints, const tenax::PinholeCamera& cam, int norm,
                 const SeedOptions& o, std::mt19937* rng, std::normal_distribution<double>* gauss) {
  std::vector<int> a_rows;
  std::vector<Eigen::Vector3d> a_points;
  for (size_t k = 0; k < a.orb.keypoints.size(); ++k) {
    if (!da.kept[k] || a.depth[k] <= 0) continue;
    const cv::Point2f& px = a.orb.keypoints[k].pt;
    a_rows.push_back(static_cast<int>(k));
    a_points.push_back(cam.Unproject(Eigen::Vector2d(px.x, px.y)) *
                       (a.depth[k] * (1.0 + o.depth_noise * (*gauss)(*rng))));
  }
  if (o.map_points > 0 && static_cast<int>(a_rows.size()) > o.map_points) {
    std::vector<size_t> order(a_rows.size());
    for (size_t r = 0; r < order.size(); ++r) order[r] = r;
    std::shuffle(order.begin(), order.end(), *rng);
    order.resize(o.map_points);
    std::sort(order.begin(), order.end());
    std::vector<int> rows;
    std::vector<Eigen::Vector3d> pts;
    for (size_t r : order) rows.push_back(a_rows[r]), pts.push_back(a_points[r]);
    a_rows = rows;
    a_points = pts;
  }
  std::vector<int> b_rows;
  for (size_t r = 0; r < db.kept.size(); ++r) {
    if (db.kept[r]) b_rows.push_back(static_cast<int>(r));
  }
  const cv::Mat a_train = RowsOf(da.rows, a_rows), b_query = RowsOf(db.rows, b_rows);
  std::vector<std::vector<cv::DMatch>> nn2;
  if (a_train.rows >= 2) cv::BFMatcher(norm).knnMatch(b_query, a_train, nn2, 2);
  std::vector<Eigen::Vector3d> p_K;
  std::vector<Eigen::Vector2d> x_Q;
  for (const auto& m : nn2) {
    for (const cv::DMatch& d : m) {
      if (norm == cv::NORM_HAMMING && d.distance > 64) break;
      p_K.push_back(a_points[d.trainIdx]);
      const cv::Point2f& q = b_keypoints[b_rows[d.queryIdx]].pt;
      x_Q.push_back(cam.Unproject(Eigen::Vector2d(q.x, q.y)).head<2>());
    }
  }
  tenax::PlanarPoseOptions po;
  po.focal_px = std::max(cam.fx, cam.fy);
  const Eigen::Vector3d up_A = Eigen::AngleAxisd(o.up_error_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) *
                               (a.frame.T_W_C->rotation().inverse() * Eigen::Vector3d::UnitZ());
  const tenax::PlanarPose seed = tenax::SolvePlanarPoseRansac(p_K, x_Q, up_A, po);
  if (!seed.ok) return false;
  const SE3 err = seed.T_Q_K * (b.frame.T_W_C->Inverse() * *a.frame.T_W_C).Inverse();
  const double rot = Eigen::AngleAxisd(err.rotation()).angle() * 180.0 / M_PI;
  return err.translation().norm() < 0.1 && rot < 2.0;
}

// ORB over affinely warped copies of the image (ASIFT's view simulation, here only stretching
// along x and/or y), keypoints mapped back to the image: a patch foreshortened by a change of
// viewpoint may be described as the other view saw it in one of the copies.
tenax::Features AffineOrb(const cv::Mat& gray, const std::vector<std::pair<double, double>>& scales) {
  tenax::Features all;
  std::vector<cv::Mat> rows;
  for (const auto& [sx, sy] : scales) {
    cv::Mat warped;
    cv::resize(gray, warped, cv::Size(), sx, sy, sx * sy < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    tenax::Features f = tenax::DetectGridOrb(warped, tenax::FeatureOptions{});
    for (cv::KeyPoint k : f.keypoints) {
      k.pt.x = static_cast<float>(k.pt.x / sx);
      k.pt.y = static_cast<float>(k.pt.y / sy);
      all.keypoints.push_back(k);
    }
    rows.push_back(f.descriptors);
  }
  cv::vconcat(rows, all.descriptors);
  return all;
}

std::vector<std::pair<double, double>> ScalesOf(const std::string& kind) {
  if (kind == "orb-h") return {{1, 1}, {0.7, 1}, {1 / 0.7, 1}};
  if (kind == "orb-h5") return {{1, 1}, {0.7, 1}, {1 / 0.7, 1}, {0.5, 1}, {2, 1}};
  if (kind == "orb-hv") return {{1, 1}, {0.7, 1}, {1 / 0.7, 1}, {1, 0.7}, {1, 1 / 0.7}};
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"descriptor matchability across viewpoint change, on rendered views with depth"};
  std::string dataset;
  int pairs_per_bucket = 40;
  unsigned seed = 1;
  double size_factor = 0.2;
  SeedOptions seed_options;
  app.add_option("--map-points", seed_options.map_points,
                 "seed stage: A's points limited to this many (random; 0: all)");
  app.add_option("--depth-noise", seed_options.depth_noise, "seed stage: relative Gaussian noise on A's depths");
  app.add_option("--up-error", seed_options.up_error_deg,
                 "seed stage: the up direction tilted by this (degrees, about the optical axis)");
  std::string kinds_arg = "orb,sift,rootsift,brisk";
  app.add_option("--dataset", dataset, "a tenax simulate --queries output (TUM layout with depth)")->required();
  app.add_option("--pairs", pairs_per_bucket, "pairs per offset bucket")->capture_default_str();
  app.add_option("--seed", seed, "pair sampling seed")->capture_default_str();
  app.add_option("--size-factor", size_factor, "non-ORB descriptors: keypoint size = ORB size x this")
      ->capture_default_str();
  app.add_option("--descriptors", kinds_arg, "comma-separated")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::vector<std::string> kinds;
  for (size_t s = 0, e; s <= kinds_arg.size(); s = e + 1) {
    e = kinds_arg.find(',', s);
    if (e == std::string::npos) e = kinds_arg.size();
    if (e > s) kinds.push_back(kinds_arg.substr(s, e - s));
  }
  for (const std::string& kind : kinds) {
    if (kind != "orb" && kind != "sift" && kind != "rootsift" && kind != "brisk" && ScalesOf(kind).empty()) {
      std::fprintf(stderr, "--descriptors: unknown '%s' (orb, sift, rootsift, brisk, orb-h, orb-h5, orb-hv)\n",
                   kind.c_str());
      return 1;
    }
  }

  tenax::DatasetOptions dopt;
  dopt.read_depth = true;
  auto source = tenax::OpenDataset("tum:" + dataset, std::nullopt, dopt);
  if (!source) {
    std::fprintf(stderr, "%s\n", source.error().message.c_str());
    return 1;
  }
  const tenax::PinholeCamera cam = (*source)->camera();
  std::vector<View> views;
  while (true) {
    auto next = (*source)->Next();
    if (!next) {
      std::fprintf(stderr, "%s\n", next.error().message.c_str());
      return 1;
    }
    if (!*next) break;
    View v;
    v.frame = **next;
    if (!v.frame.T_W_C || v.frame.depth_m.empty()) continue;
    if (v.frame.image.channels() == 3) {
      cv::cvtColor(v.frame.image, v.gray, cv::COLOR_BGR2GRAY);
    } else {
      v.gray = v.frame.image;
    }
    v.orb = tenax::DetectGridOrb(v.gray, tenax::FeatureOptions{});
    for (const cv::KeyPoint& k : v.orb.keypoints) v.depth.push_back(DepthAt(v.frame.depth_m, k.pt));
    views.push_back(std::move(v));
  }
  std::printf("%zu views with depth and pose\n", views.size());

  const std::vector<double> edges = {0.0, 0.25, 0.5, 1.0, 2.0};
  std::map<int, std::vector<std::pair<int, int>>> bucket_pairs;
  for (size_t i = 0; i < views.size(); ++i) {
    for (size_t j = 0; j < views.size(); ++j) {
      if (i == j) continue;
      const SE3& A = *views[i].frame.T_W_C;
      const SE3& B = *views[j].frame.T_W_C;
      const double d = (A.translation() - B.translation()).norm();
      const double c =
          std::clamp((A.rotation() * Eigen::Vector3d::UnitZ()).dot(B.rotation() * Eigen::Vector3d::UnitZ()), -1.0, 1.0);
      const double a = std::acos(c) * 180.0 / M_PI;
      if (d >= 1.0 || a >= 30.0) continue;
      const double offset = d + a / 30.0;
      for (size_t b = 0; b + 1 < edges.size(); ++b) {
        if (offset >= edges[b] && offset < edges[b + 1]) bucket_pairs[static_cast<int>(b)].push_back({i, j});
      }
    }
  }
  std::mt19937 rng(seed);
  std::mt19937 noise_rng(seed + 1);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::map<std::string, std::map<int, Tally>> tally;
  for (auto& [b, list] : bucket_pairs) {
    std::shuffle(list.begin(), list.end(), rng);
    if (static_cast<int>(list.size()) > pairs_per_bucket) list.resize(pairs_per_bucket);
    for (const auto& [i, j] : list) {
      const View& a = views[i];
      const View& bv = views[j];
      const auto plain_truth = TrueMatches(a, bv, bv.orb.keypoints, cam);
      for (const std::string& kind : kinds) {
        const bool affine = kind.rfind("orb-", 0) == 0;
        const tenax::Features b_features = affine ? AffineOrb(bv.gray, ScalesOf(kind)) : bv.orb;
        const auto truth = affine ? TrueMatches(a, bv, b_features.keypoints, cam) : plain_truth;
        const Described da = Describe(affine ? "orb" : kind, a.gray, a.orb, size_factor);
        const Described db = Describe(affine ? "orb" : kind, bv.gray, b_features, size_factor);
        const int norm = da.rows.type() == CV_8U ? cv::NORM_HAMMING : cv::NORM_L2;
        Tally& t = tally[kind][b];
        ++t.pairs;
        std::vector<int> b_rows;
        for (size_t r = 0; r < db.kept.size(); ++r) {
          if (db.kept[r]) b_rows.push_back(static_cast<int>(r));
        }
        const cv::Mat train = RowsOf(db.rows, b_rows);
        if (train.rows < 2 || da.rows.empty() || da.rows.cols != train.cols || da.rows.type() != train.type()) continue;
        std::vector<std::vector<cv::DMatch>> knn;
        cv::BFMatcher(norm).knnMatch(da.rows, train, knn, 2);
        t.seeds_right += SeedIsRight(a, bv, da, db, b_features.keypoints, cam, norm, seed_options, &noise_rng, &gauss);
        for (size_t k = 0; k < knn.size(); ++k) {
          if (!da.kept[k] || knn[k].size() < 2) continue;
          const int nn = b_rows[knn[k][0].trainIdx];
          const bool right = std::find(truth[k].begin(), truth[k].end(), nn) != truth[k].end();
          if (!truth[k].empty()) {
            ++t.matchable;
            t.nn_right += right;
          }
          if (knn[k][0].distance < 0.8f * knn[k][1].distance) {
            ++t.accepted;
            t.accepted_right += right;
          }
        }
      }
    }
  }
  std::printf(
      "| descriptor | offset | pairs | matchable / pair | NN right | ratio-test right / pair | precision | planar seed "
      "right |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (const std::string& kind : kinds) {
    for (const auto& [b, t] : tally[kind]) {
      if (t.pairs == 0) continue;
      std::printf("| %s | %.2f-%.2f | %d | %.1f | %.3f | %.1f | %.3f | %.2f |\n", kind.c_str(), edges[b], edges[b + 1],
                  t.pairs, static_cast<double>(t.matchable) / t.pairs,
                  t.matchable ? static_cast<double>(t.nn_right) / t.matchable : 0.0,
                  static_cast<double>(t.accepted_right) / t.pairs,
                  t.accepted ? static_cast<double>(t.accepted_right) / t.accepted : 0.0,
                  static_cast<double>(t.seeds_right) / t.pairs);
    }
  }
  return 0;
}
