#include "tenax/sim/drivers.h"

#include <algorithm>
#include <cmath>

#include "tenax/common/yaml_fields.h"

namespace tenax {

RandomWalkDriver::RandomWalkDriver(uint64_t seed, RandomWalkOptions options) : options_(options), rng_(seed) {}

Command RandomWalkDriver::Next(const Simulator& sim) {
  const double body = sim.options().robot.body_radius_m;
  const double range = 5.0;
  const double margin = 0.06;
  // Scan the front half-plane. A hit at bearing b and distance d lies in the corridor the body
  // sweeps when driving straight if its lateral offset |d sin b| is under the body's radius; its
  // forward clearance is then d cos b minus the body's extent at that offset. A hit anywhere in
  // front within about 60 degrees of the heading that is closer than the body plus a margin blocks
  // the way too (a corner beside the nose); a wall alongside does not.
  double clearance = range, left = 0.0, right = 0.0;
  constexpr int kRays = 31;
  for (int i = 0; i < kRays; ++i) {
    const double bearing = -M_PI / 2 + M_PI * i / (kRays - 1);
    const double d = sim.RayDistance(bearing, range);
    const double lateral = std::abs(std::sin(bearing)) * d;
    const double reach = body + margin;
    if (lateral < reach) {
      clearance = std::min(clearance, d * std::cos(bearing) - std::sqrt(reach * reach - lateral * lateral));
    }
    if (std::abs(bearing) < 1.0 && d < reach + 0.05) clearance = std::min(clearance, 0.0);
    if (bearing > 0.2) left += std::min(d, 2.5);
    if (bearing < -0.2) right += std::min(d, 2.5);
  }
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  if (turn_direction_ != 0) {
    turned_ += options_.turn_rate / sim.options().camera.fps;
    // After a full turn without finding the margin asked for, settle for any way out.
    const double wanted = turned_ > 2 * M_PI ? options_.stop_distance * 1.5 : turn_until_clear_;
    if (clearance > wanted) {
      turn_direction_ = 0;
    } else {
      return {0.0, turn_direction_ * options_.turn_rate};
    }
  }
  if (clearance < options_.stop_distance) {
    turn_direction_ = left >= right ? 1 : -1;
    // Turn until the way is clear by a random margin, so that paths do not repeat.
    turn_until_clear_ = options_.slow_distance * (1.0 + 0.8 * std::abs(u(rng_)));
    turned_ = 0.0;
    return {0.0, turn_direction_ * options_.turn_rate};
  }
  // Smooth random wander: a first-order filtered random signal, steered away from the closer side.
  wander_ = 0.9 * wander_ + 0.1 * u(rng_) * options_.wander_rate * 3.0;
  const double steer = std::clamp((left - right) / (left + right + 1e-9), -1.0, 1.0) * 0.3;
  const double slow = std::clamp((clearance - options_.stop_distance) / (options_.slow_distance - options_.stop_distance), 0.2, 1.0);
  return {options_.cruise_speed * slow, std::clamp(wander_ + steer * (1.0 - slow + 0.2), -0.6, 0.6)};
}

Result<std::vector<DriveSegment>> ScriptDriver::Load(const std::filesystem::path& file) {
  auto root = LoadYamlFile(file);
  if (!root) return root.error();
  const YAML::Node list = (*root)["segments"];
  if (!list || !list.IsSequence()) return Error{file.string() + ": expected 'segments: [{v: ..., w: ..., seconds: ...}, ...]'"};
  std::vector<DriveSegment> out;
  YamlFields top(*root, file.string());
  YAML::Node unused;
  top.Get("segments", &unused);
  if (Status s = top.Finish(); !s) return s.error();
  for (size_t i = 0; i < list.size(); ++i) {
    YamlFields f(list[i], file.string(), "segments[" + std::to_string(i) + "]");
    DriveSegment seg;
    f.Get("v", &seg.v);
    f.Get("w", &seg.omega);
    f.Get("seconds", &seg.seconds);
    if (!(seg.seconds > 0)) f.Fail("seconds", "must be positive");
    if (std::abs(seg.v) > 1.0) f.Fail("v", "must be within +-1 m/s");
    if (Status s = f.Finish(); !s) return s.error();
    out.push_back(seg);
  }
  return out;
}

Command ScriptDriver::Next(const Simulator& sim) {
  double t = sim.time(), start = 0.0;
  for (const auto& s : segments_) {
    if (t < start + s.seconds) return {s.v, s.omega};
    start += s.seconds;
  }
  return {0.0, 0.0};
}

}  // namespace tenax
