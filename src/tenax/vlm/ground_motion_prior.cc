#include "tenax/vlm/ground_motion_prior.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "tenax/vlm/ground_motion_error.h"

namespace tenax {

SE3 GroundMotionPrior::T_B_C() const {
  // Columns: the camera's x (right), y (down) and z (forward, pitched down) in the base frame.
  const double p = pitch_deg * M_PI / 180.0;
  Eigen::Matrix3d R_B_C;
  R_B_C.col(0) = Eigen::Vector3d(0, -1, 0);
  R_B_C.col(1) = Eigen::Vector3d(-std::sin(p), 0, -std::cos(p));
  R_B_C.col(2) = Eigen::Vector3d(std::cos(p), 0, -std::sin(p));
  return SE3(R_B_C, Eigen::Vector3d(forward_m, 0, height_m));
}

Eigen::Vector3d GroundMotionPrior::FloorNormalInCamera() const {
  return T_B_C().R().transpose() * Eigen::Vector3d(0, 0, -1);
}

Eigen::Vector4d GroundMotionPrior::Weights(double dt, bool metric) const {
  // Repeated or reordered timestamps never give an infinite weight.
  const double ratio = std::max(dt, 1.0 / 120.0) / reference_s;
  const double tilt = sigma_tilt_deg * M_PI / 180.0 * std::sqrt(ratio);
  const double rise = sigma_rise_m * std::sqrt(ratio);
  const double slide = sigma_slide_m * ratio;
  return {1.0 / tilt, 1.0 / tilt, metric ? 1.0 / rise : 0.0, metric ? 1.0 / slide : 0.0};
}

double GroundMotionPrior::LevelWeight() const {
  return sigma_level_deg > 0.0 ? 1.0 / (sigma_level_deg * M_PI / 180.0) : 0.0;
}

double GroundMotionPrior::LevelHuberSigmas() const {
  return sigma_level_deg > 0.0 ? level_huber_deg / sigma_level_deg : 0.0;
}

std::string GroundMotionPrior::Check() const {
  std::ostringstream s;
  if (!(height_m > 0.0 && height_m < 5.0)) s << "height_m " << height_m << " is not in (0, 5); ";
  if (!(std::abs(forward_m) < 2.0)) s << "forward_m " << forward_m << " is not in (-2, 2); ";
  if (!(pitch_deg > -80.0 && pitch_deg < 80.0)) s << "pitch_deg " << pitch_deg << " is not in (-80, 80); ";
  if (!(sigma_tilt_deg > 0.0)) s << "sigma_tilt_deg " << sigma_tilt_deg << " must be positive; ";
  if (!(sigma_rise_m > 0.0)) s << "sigma_rise_m " << sigma_rise_m << " must be positive; ";
  if (!(sigma_slide_m > 0.0)) s << "sigma_slide_m " << sigma_slide_m << " must be positive; ";
  if (!(reference_s > 0.0)) s << "reference_s " << reference_s << " must be positive; ";
  if (!(max_dt_s > 0.0)) s << "max_dt_s " << max_dt_s << " must be positive; ";
  if (!(sigma_level_deg >= 0.0)) s << "sigma_level_deg " << sigma_level_deg << " must be >= 0; ";
  if (!(level_huber_deg > 0.0)) s << "level_huber_deg " << level_huber_deg << " must be positive; ";
  std::string out = s.str();
  if (!out.empty()) out.resize(out.size() - 2);
  return out;
}

Eigen::Vector4d GroundMotionError(const SE3& T_Ca_W, const SE3& T_Cb_W, const SE3& T_B_C) {
  const Eigen::Vector4d q_a = T_Ca_W.rotation().coeffs(), q_b = T_Cb_W.rotation().coeffs();
  const Eigen::Vector3d t_a = T_Ca_W.translation(), t_b = T_Cb_W.translation();
  Eigen::Vector4d e;
  GroundMotionErrorT(q_a.data(), t_a.data(), q_b.data(), t_b.data(), T_B_C, e.data());
  return e;
}

}  // namespace tenax
