#include "tenax/vlm/floor_scale.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>
#include <ceres/rotation.h>
#include <opencv2/imgproc.hpp>

namespace tenax {
namespace {

// A pixel of A's floor at one level: where it is and its value.
struct Sample {
  float u, v, value;
};

// The intrinsics at a level whose pixels are `f` full-resolution pixels (centres of pixels kept).
Eigen::Matrix3d LevelK(const PinholeCamera& c, double f) {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = c.fx * f;
  K(1, 1) = c.fy * f;
  K(0, 2) = f * (c.cx + 0.5) - 0.5;
  K(1, 2) = f * (c.cy + 0.5) - 0.5;
  return K;
}

std::vector<Sample> SamplesOf(const cv::Mat& image, const cv::Mat& floor, int stride) {
  std::vector<Sample> s;
  for (int v = 0; v < image.rows; v += stride) {
    const uchar* m = floor.ptr<uchar>(v);
    const float* g = image.ptr<float>(v);
    for (int u = 0; u < image.cols; u += stride) {
      if (m[u]) s.push_back({static_cast<float>(u), static_cast<float>(v), g[u]});
    }
  }
  return s;
}

struct Score {
  double zncc = -1.0;
  int pixels = 0;
};

// ZNCC between A's floor samples and B sampled (bilinearly) where H sends them, over the samples
// that land on B's floor.
Score Compare(const std::vector<Sample>& samples, const cv::Mat& image_b, const cv::Mat& floor_b,
              const Eigen::Matrix3d& H) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  int n = 0;
  const int w = image_b.cols, h = image_b.rows;
  for (const Sample& p : samples) {
    const double z = H(2, 0) * p.u + H(2, 1) * p.v + H(2, 2);
    if (z <= 1e-9) continue;
    const double x = (H(0, 0) * p.u + H(0, 1) * p.v + H(0, 2)) / z;
    const double y = (H(1, 0) * p.u + H(1, 1) * p.v + H(1, 2)) / z;
    if (!(x >= 0 && y >= 0 && x < w - 1 && y < h - 1)) continue;
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    if (!floor_b.at<uchar>(static_cast<int>(y + 0.5), static_cast<int>(x + 0.5))) continue;
    const double fx = x - x0, fy = y - y0;
    const float* r0 = image_b.ptr<float>(y0);
    const float* r1 = image_b.ptr<float>(y0 + 1);
    const double b = (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
    sa += p.value;
    sb += b;
    saa += static_cast<double>(p.value) * p.value;
    sbb += b * b;
    sab += p.value * b;
    ++n;
  }
  Score s;
  s.pixels = n;
  if (n < 2) return s;
  const double va = saa - sa * sa / n, vb = sbb - sb * sb / n;
  if (va <= 1e-9 || vb <= 1e-9) return s;
  s.zncc = (sab - sa * sb / n) / std::sqrt(va * vb);
  return s;
}

// One floor pixel of A in the direct alignment of the two floors: its point on the plane (fixed,
// from the known normal and height) is moved by the pose being refined and projected into B,
// whose image there, under an affine change of brightness, should equal A's value.
struct FloorPixel {
  using Interpolator = ceres::BiCubicInterpolator<ceres::Grid2D<float, 1>>;
  const Interpolator* image_b;
  Eigen::Vector3d X_A;  // metres, camera A
  double value_a;
  double fx, fy, cx, cy;  // the level's intrinsics

  template <typename T>
  bool Residual(const T* rotation, const T* translation, const T* brightness, T* residual) const {
    const T X[3] = {T(X_A.x()), T(X_A.y()), T(X_A.z())};
    T Y[3];
    ceres::AngleAxisRotatePoint(rotation, X, Y);
    for (int i = 0; i < 3; ++i) Y[i] += translation[i];
    if (!(Y[2] > T(1e-6))) return false;
    const T u = T(fx) * Y[0] / Y[2] + T(cx), v = T(fy) * Y[1] / Y[2] + T(cy);
    T b;
    image_b->Evaluate(v, u, &b);
    residual[0] = brightness[0] * b + brightness[1] - T(value_a);
    return true;
  }
};

// The whole pose: angle-axis rotation and translation.
struct FloorPixelResidual : FloorPixel {
  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* brightness, T* residual) const {
    return Residual(rotation, translation, brightness, residual);
  }
};

// A planar motion of the camera on its base (planar_refine): a turn by `angle` about the floor's
// normal n and a translation across it, translation = a e1 + b e2 (e1, e2 and n orthonormal).
struct PlanarFloorPixelResidual : FloorPixel {
  Eigen::Vector3d n, e1, e2;
  template <typename T>
  bool operator()(const T* angle, const T* across, const T* brightness, T* residual) const {
    const T rotation[3] = {angle[0] * n.x(), angle[0] * n.y(), angle[0] * n.z()};
    T translation[3];
    for (int i = 0; i < 3; ++i) translation[i] = across[0] * e1[i] + across[1] * e2[i];
    return Residual(rotation, translation, brightness, residual);
  }
};

// A planar motion's parameters, nearest to a pose: the turn about n that moves e1 most like the
// pose's rotation does, and the translation's part across n.
struct PlanarMotion {
  Eigen::Vector3d n, e1, e2;
  explicit PlanarMotion(const Eigen::Vector3d& normal) : n(normal.normalized()) {
    e1 = n.unitOrthogonal();
    e2 = n.cross(e1);
  }
  void From(const SE3& T, double* angle, double* across) const {
    const Eigen::Vector3d v = T.R() * e1;
    *angle = std::atan2(v.dot(e2), v.dot(e1));
    across[0] = T.translation().dot(e1);
    across[1] = T.translation().dot(e2);
  }
  SE3 To(double angle, const double* across) const {
    return SE3(Eigen::Matrix3d(Eigen::AngleAxisd(angle, n)), across[0] * e1 + across[1] * e2);
  }
};

// Refines T_B_A (metric) by aligning A's floor samples with B: rotation, translation and an
// affine brightness change by Ceres over the bicubic-interpolated image (Huber loss: pixels the
// mask calls floor wrongly). `planar`: only a planar motion (PlanarMotion; T_B_A is replaced by
// the nearest one first). Returns false when the solver fails.
bool RefineFloorPose(const std::vector<Sample>& samples, const cv::Mat& image_b, const cv::Mat& floor_b,
                     const Eigen::Matrix3d& K, const Eigen::Vector3d& n, double height_m, const FloorScaleOptions& o,
                     bool planar, SE3* T_B_A) {
  if (!image_b.isContinuous() || image_b.type() != CV_32F) return false;  // PrepareFloorView's are
  const ceres::Grid2D<float, 1> grid(image_b.ptr<float>(), 0, image_b.rows, 0, image_b.cols);
  const FloorPixel::Interpolator interpolator(grid);
  const Eigen::Matrix3d K_inv = K.inverse();
  const PlanarMotion plane(n);
  double angle = 0, across[2] = {0, 0};
  if (planar) {
    plane.From(*T_B_A, &angle, across);
    *T_B_A = plane.To(angle, across);
  }
  Eigen::AngleAxisd aa(T_B_A->R());
  double rotation[3] = {aa.angle() * aa.axis().x(), aa.angle() * aa.axis().y(), aa.angle() * aa.axis().z()};
  double translation[3] = {T_B_A->translation().x(), T_B_A->translation().y(), T_B_A->translation().z()};
  double brightness[2] = {1.0, 0.0};
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::HuberLoss loss(o.refine_huber);
  const SE3 T0 = *T_B_A;
  const size_t every = static_cast<size_t>(std::max(1, o.refine_sample_every));
  for (size_t i = 0; i < samples.size(); i += every) {
    const Sample& p = samples[i];
    const Eigen::Vector3d ray = K_inv * Eigen::Vector3d(p.u, p.v, 1.0);
    const double along = n.dot(ray);
    if (along <= 1e-6) continue;
    // Only samples that land well inside B's floor at the start take part.
    const Eigen::Vector3d Y = K * (T0 * (ray * (height_m / along)));
    if (Y.z() <= 1e-6) continue;
    const double x = Y.x() / Y.z(), y = Y.y() / Y.z();
    if (!(x >= 2 && y >= 2 && x < image_b.cols - 3 && y < image_b.rows - 3)) continue;
    if (!floor_b.at<uchar>(static_cast<int>(y + 0.5), static_cast<int>(x + 0.5))) continue;
    const FloorPixel pixel{&interpolator, ray * (height_m / along), p.value, K(0, 0), K(1, 1), K(0, 2), K(1, 2)};
    if (planar) {
      auto* cost = new ceres::AutoDiffCostFunction<PlanarFloorPixelResidual, 1, 1, 2, 2>(
          new PlanarFloorPixelResidual{pixel, plane.n, plane.e1, plane.e2});
      problem.AddResidualBlock(cost, &loss, &angle, across, brightness);
    } else {
      auto* cost = new ceres::AutoDiffCostFunction<FloorPixelResidual, 1, 3, 3, 2>(new FloorPixelResidual{pixel});
      problem.AddResidualBlock(cost, &loss, rotation, translation, brightness);
    }
  }
  if (problem.NumResidualBlocks() == 0) return false;
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.refine_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return false;
  if (planar) {
    *T_B_A = plane.To(angle, across);
    return true;
  }
  Eigen::Vector3d w(rotation[0], rotation[1], rotation[2]);
  const double rotation_angle = w.norm();
  const Eigen::Matrix3d R = rotation_angle > 0
                                ? Eigen::AngleAxisd(rotation_angle, w / rotation_angle).toRotationMatrix()
                                : Eigen::Matrix3d::Identity();
  *T_B_A = SE3(R, Eigen::Vector3d(translation[0], translation[1], translation[2]));
  return true;
}

// The floor's homography from A to B at a level with intrinsics K, for a metric pose.
Eigen::Matrix3d FloorHomography(const Eigen::Matrix3d& K, const SE3& T_B_A, const Eigen::Vector3d& n, double height_m) {
  return K * (T_B_A.R() + T_B_A.translation() * n.transpose() / height_m) * K.inverse();
}

// The translation's share of the floor's motion (median over the samples, full-resolution
// pixels): where the pose sends them against where its rotation alone does.
double TranslationFlowPx(const std::vector<Sample>& samples, const Eigen::Matrix3d& K, const SE3& T_B_A,
                         const Eigen::Vector3d& n, double height_m, double level_factor) {
  const Eigen::Matrix3d H = FloorHomography(K, T_B_A, n, height_m);
  const Eigen::Matrix3d H0 = FloorHomography(K, SE3(T_B_A.R(), Eigen::Vector3d::Zero()), n, height_m);
  std::vector<double> flow;
  flow.reserve(samples.size());
  for (const Sample& p : samples) {
    const Eigen::Vector3d x(p.u, p.v, 1.0);
    const Eigen::Vector3d y = H * x, y0 = H0 * x;
    if (y.z() <= 1e-9 || y0.z() <= 1e-9) continue;
    flow.push_back((y.head<2>() / y.z() - y0.head<2>() / y0.z()).norm() / level_factor);
  }
  if (flow.empty()) return 0.0;
  std::nth_element(flow.begin(), flow.begin() + flow.size() / 2, flow.end());
  return flow[flow.size() / 2];
}

// A planar motion refined from `start` on the coarse level, then the fine one, and how well it
// aligns the fine level's floors; empty when a solver fails.
struct PlanarCandidate {
  SE3 T_B_A;
  Score fine;
};
std::optional<PlanarCandidate> RefinePlanarOnBothLevels(const std::vector<Sample>& coarse,
                                                        const std::vector<Sample>& fine, const FloorView& b,
                                                        const Eigen::Matrix3d& K_coarse, const Eigen::Matrix3d& K_fine,
                                                        const Eigen::Vector3d& n, double height_m,
                                                        const FloorScaleOptions& o, SE3 start) {
  if (!RefineFloorPose(coarse, b.coarse, b.floor_coarse, K_coarse, n, height_m, o, true, &start) ||
      !RefineFloorPose(fine, b.fine, b.floor_fine, K_fine, n, height_m, o, true, &start)) {
    return std::nullopt;
  }
  return PlanarCandidate{start, Compare(fine, b.fine, b.floor_fine, FloorHomography(K_fine, start, n, height_m))};
}

// The best coarse score beyond +-peak_width of `length` (a rival length), or -1.
double BestBeyond(const std::vector<double>& lengths, const std::vector<double>& scores, double length,
                  double peak_width) {
  double rival = -1.0;
  for (size_t i = 0; i < lengths.size(); ++i) {
    if (std::abs(std::log(lengths[i] / length)) > std::log1p(peak_width)) rival = std::max(rival, scores[i]);
  }
  return rival;
}

// Why a length is refused (too weak an alignment, a turn on the spot, a rival length), or nothing.
std::optional<Error> Refusal(const FloorBaseline& r, const FloorScaleOptions& o) {
  if (r.zncc < o.min_zncc) return Error{"floor scale: the floors agree only to ZNCC " + std::to_string(r.zncc)};
  if (r.translation_flow_px < o.min_translation_flow_px) {
    return Error{"floor scale: the translation moves the floor by " + std::to_string(r.translation_flow_px) + " px"};
  }
  if (r.margin < o.min_peak_margin) {
    return Error{"floor scale: another length aligns the floors nearly as well (margin " + std::to_string(r.margin) +
                 ")"};
  }
  return std::nullopt;
}

}  // namespace

FloorView PrepareFloorView(const cv::Mat& gray, const cv::Mat& ground_mask, const FloorScaleOptions& o) {
  FloorView v;
  if (gray.empty() || ground_mask.empty() || gray.size() != ground_mask.size() || o.fine_width <= 0) return v;
  cv::Mat g;
  if (gray.channels() == 3) {
    cv::cvtColor(gray, g, cv::COLOR_BGR2GRAY);
  } else {
    g = gray;
  }
  v.fine_factor = static_cast<double>(o.fine_width) / gray.cols;
  v.coarse_factor = v.fine_factor / 2.0;
  auto level = [&](double f, cv::Mat* image, cv::Mat* floor, int erode_px) {
    const cv::Size size(std::max(8, static_cast<int>(std::lround(gray.cols * f))),
                        std::max(8, static_cast<int>(std::lround(gray.rows * f))));
    cv::Mat small;
    cv::resize(g, small, size, 0, 0, cv::INTER_AREA);
    small.convertTo(*image, CV_32F);
    cv::GaussianBlur(*image, *image, cv::Size(), o.blur_sigma_px);
    cv::resize(ground_mask, *floor, size, 0, 0, cv::INTER_NEAREST);
    cv::threshold(*floor, *floor, 127, 255, cv::THRESH_BINARY);
    if (erode_px > 0) {
      cv::erode(*floor, *floor,
                cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * erode_px + 1, 2 * erode_px + 1)));
    }
  };
  level(v.fine_factor, &v.fine, &v.floor_fine, o.erode_px);
  level(v.coarse_factor, &v.coarse, &v.floor_coarse, std::max(1, o.erode_px / 2));
  return v;
}

Result<FloorBaseline> EstimateFloorBaseline(const FloorView& a, const FloorView& b, const PinholeCamera& camera,
                                            const SE3& T_B_A, const Eigen::Vector3d& n_A, double height_m,
                                            const FloorScaleOptions& o) {
  if (a.empty() || b.empty()) return Error{"floor scale: a view has no image or floor mask"};
  if (!(height_m > 0)) return Error{"floor scale: camera height unknown"};
  const double t_norm = T_B_A.translation().norm();
  if (!(t_norm > 1e-12)) return Error{"floor scale: the views share their centre"};
  const Eigen::Matrix3d R = T_B_A.R();
  const Eigen::Vector3d t_dir = T_B_A.translation() / t_norm;
  const Eigen::Vector3d n = n_A.normalized();
  // H(b) at a level, for a baseline of b metres along t_dir.
  auto homography = [&](double f, double baseline) {
    const Eigen::Matrix3d K = LevelK(camera, f);
    return Eigen::Matrix3d(K * (R + (baseline / height_m) * t_dir * n.transpose()) * K.inverse());
  };
  const std::vector<Sample> coarse = SamplesOf(a.coarse, a.floor_coarse, std::max(1, o.sample_stride));
  const std::vector<Sample> fine = SamplesOf(a.fine, a.floor_fine, std::max(1, o.sample_stride));
  if (static_cast<int>(fine.size()) < o.min_pixels) {
    return Error{"floor scale: " + std::to_string(fine.size()) + " floor pixels in the first view"};
  }
  // Coarse: log-spaced lengths over the whole range.
  std::vector<double> lengths;
  std::vector<double> scores;
  for (double len = o.min_baseline_m; len <= o.max_baseline_m; len *= 1.0 + o.coarse_step) {
    lengths.push_back(len);
    const Score s = Compare(coarse, b.coarse, b.floor_coarse, homography(a.coarse_factor, len));
    scores.push_back(s.pixels * 4 >= o.min_pixels ? s.zncc : -1.0);  // half the width: a quarter of the pixels
  }
  const size_t best = static_cast<size_t>(std::max_element(scores.begin(), scores.end()) - scores.begin());
  if (scores[best] <= -1.0) return Error{"floor scale: the floors do not overlap"};
  if (o.planar_refine) {
    // The coarse curve's highest local peaks, each refined as a planar motion on both levels
    // (the map's rotation is not exact, and its error moves the curve's peak: a repeated floor
    // pattern's other lengths then score about as well as the true one).
    std::vector<size_t> peaks;
    for (size_t i = 0; i < lengths.size(); ++i) {
      if (scores[i] <= -1.0) continue;
      if ((i > 0 && scores[i - 1] > scores[i]) || (i + 1 < lengths.size() && scores[i + 1] > scores[i])) continue;
      peaks.push_back(i);
    }
    std::sort(peaks.begin(), peaks.end(), [&](size_t x, size_t y) { return scores[x] > scores[y]; });
    if (static_cast<int>(peaks.size()) > o.planar_peaks) peaks.resize(static_cast<size_t>(std::max(1, o.planar_peaks)));
    const Eigen::Matrix3d K_coarse = LevelK(camera, a.coarse_factor), K_fine = LevelK(camera, a.fine_factor);
    std::vector<PlanarCandidate> candidates;
    for (size_t i : peaks) {
      auto c = RefinePlanarOnBothLevels(coarse, fine, b, K_coarse, K_fine, n, height_m, o, SE3(R, t_dir * lengths[i]));
      if (c && c->fine.pixels >= o.min_pixels) candidates.push_back(*c);
    }
    if (candidates.empty()) return Error{"floor scale: no planar motion aligns the floors"};
    const auto top = std::max_element(candidates.begin(), candidates.end(),
                                      [](const auto& x, const auto& y) { return x.fine.zncc < y.fine.zncc; });
    FloorBaseline r;
    r.baseline_m = top->T_B_A.translation().norm();
    r.zncc = top->fine.zncc;
    r.pixels = top->fine.pixels;
    r.T_B_A = top->T_B_A;
    r.rotation_change_deg = Eigen::AngleAxisd(top->T_B_A.R() * R.transpose()).angle() * 180.0 / M_PI;
    r.translation_flow_px = TranslationFlowPx(fine, K_fine, top->T_B_A, n, height_m, a.fine_factor);
    // The rival: the best other refined length beyond +-peak_width, else (a single peak) the
    // coarse curve beyond it.
    double rival = -1.0;
    bool refined_rival = false;
    for (const PlanarCandidate& c : candidates) {
      if (std::abs(std::log(c.T_B_A.translation().norm() / r.baseline_m)) <= std::log1p(o.peak_width)) continue;
      rival = std::max(rival, c.fine.zncc);
      refined_rival = true;
    }
    if (!refined_rival) rival = BestBeyond(lengths, scores, r.baseline_m, o.peak_width);
    r.margin = r.zncc - rival;
    if (r.rotation_change_deg > o.max_planar_rotation_deg) {
      return Error{"floor scale: the planar motion turns the map's rotation by " +
                   std::to_string(r.rotation_change_deg) + " deg"};
    }
    if (auto refused = Refusal(r, o)) return *refused;
    return r;
  }
  // Every length beyond +-peak_width of the best must align the floors worse by min_peak_margin:
  // a repeated floor pattern matches at other lengths too, and a flat curve (too little texture,
  // too short a baseline) says nothing.
  const double rival = BestBeyond(lengths, scores, lengths[best], o.peak_width);
  // Fine: around the coarse best, +-1.5 coarse steps, then a parabola through the best three.
  const int half = static_cast<int>(std::ceil(1.5 * o.coarse_step / o.fine_step));
  std::vector<double> fine_len, fine_score;
  int fine_best = -1;
  Score at_best;
  for (int k = -half; k <= half; ++k) {
    const double len = lengths[best] * std::pow(1.0 + o.fine_step, k);
    const Score s = Compare(fine, b.fine, b.floor_fine, homography(a.fine_factor, len));
    fine_len.push_back(len);
    fine_score.push_back(s.pixels >= o.min_pixels ? s.zncc : -1.0);
    if (fine_best < 0 || fine_score.back() > fine_score[fine_best]) {
      fine_best = static_cast<int>(fine_score.size()) - 1;
      at_best = s;
    }
  }
  if (fine_score[fine_best] <= -1.0) {
    return Error{"floor scale: " + std::to_string(at_best.pixels) + " floor pixels land on the second view's floor"};
  }
  double length = fine_len[fine_best];
  if (fine_best > 0 && fine_best + 1 < static_cast<int>(fine_len.size())) {
    const double y0 = fine_score[fine_best - 1], y1 = fine_score[fine_best], y2 = fine_score[fine_best + 1];
    const double denom = y0 - 2 * y1 + y2;
    if (denom < 0 && y0 > -1.0 && y2 > -1.0) {
      const double offset = std::clamp(0.5 * (y0 - y2) / denom, -0.5, 0.5);
      length *= std::pow(1.0 + o.fine_step, offset);
    }
  }
  FloorBaseline r;
  r.baseline_m = length;
  r.zncc = fine_score[fine_best];
  r.margin = scores[best] - rival;
  r.pixels = at_best.pixels;
  r.translation_flow_px =
      TranslationFlowPx(fine, LevelK(camera, a.fine_factor), SE3(R, t_dir * length), n, height_m, a.fine_factor);
  if (auto refused = Refusal(r, o)) return *refused;
  if (o.refine_pose) {
    // The map's rotation and direction are not exact, and the length absorbs their error (0.2 deg
    // of rotation: 3 % of length). The floors themselves say the whole pose.
    SE3 T = SE3(R, t_dir * length);
    const Eigen::Matrix3d K = LevelK(camera, a.fine_factor);
    if (!RefineFloorPose(fine, b.fine, b.floor_fine, K, n, height_m, o, false, &T))
      return Error{"floor scale: the pose refinement failed"};
    const double change_deg = Eigen::AngleAxisd(T.R() * R.transpose()).angle() * 180.0 / M_PI;
    const Eigen::Matrix3d H = K * (T.R() + T.translation() * n.transpose() / height_m) * K.inverse();
    const Score refined = Compare(fine, b.fine, b.floor_fine, H);
    if (change_deg > o.max_refine_rotation_deg || refined.pixels < o.min_pixels || refined.zncc < r.zncc) {
      return Error{"floor scale: the pose refinement aligned the floors to ZNCC " + std::to_string(refined.zncc) +
                   " (the length alone: " + std::to_string(r.zncc) + ") and turned the rotation by " +
                   std::to_string(change_deg) + " deg"};
    }
    r.rotation_change_deg = change_deg;
    r.baseline_m = T.translation().norm();
    r.zncc = refined.zncc;
    r.T_B_A = T;
  }

  return r;
}

Result<FloorAlignment> AlignFloorPlanar(const FloorView& a, const FloorView& b, const PinholeCamera& camera,
                                        const SE3& T_B_A_guess, const Eigen::Vector3d& n_A, double height_m,
                                        const FloorScaleOptions& o) {
  if (a.empty() || b.empty()) return Error{"floor tracking: a view has no image or floor mask"};
  if (!(height_m > 0)) return Error{"floor tracking: camera height unknown"};
  const Eigen::Vector3d n = n_A.normalized();
  const std::vector<Sample> coarse = SamplesOf(a.coarse, a.floor_coarse, std::max(1, o.sample_stride));
  const std::vector<Sample> fine = SamplesOf(a.fine, a.floor_fine, std::max(1, o.sample_stride));
  if (static_cast<int>(fine.size()) < o.min_pixels) {
    return Error{"floor tracking: " + std::to_string(fine.size()) + " floor pixels in the reference"};
  }
  const auto c = RefinePlanarOnBothLevels(coarse, fine, b, LevelK(camera, a.coarse_factor),
                                          LevelK(camera, a.fine_factor), n, height_m, o, T_B_A_guess);
  if (!c) return Error{"floor tracking: the alignment failed"};
  if (c->fine.pixels < o.min_pixels) {
    return Error{"floor tracking: " + std::to_string(c->fine.pixels) + " floor pixels land on the frame's floor"};
  }
  return FloorAlignment{c->T_B_A, c->fine.zncc, c->fine.pixels};
}

}  // namespace tenax
