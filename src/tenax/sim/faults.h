#pragma once
// Scheduled faults (paper Table 1's causes of tracking failure, made on purpose), read from YAML:
//   faults:
//     - {type: blackout, at: 20.0, duration: 1.0}            # black frames
//     - {type: blur, at: 30, duration: 0.5, strength: 15}    # Gaussian blur, kernel ~strength px
//     - {type: exposure, at: 40, duration: 2, gain: 0.3}     # brightness times gain
//     - {type: drop, at: 50, duration: 0.5}                  # frames not delivered
//     - {type: kidnap, at: 60, x: 1.0, y: -1.0, yaw: 1.57}   # robot carried elsewhere
//     - {type: kidnap, at: 90, to: spawn}                    # ... back to the world's spawn pose
//     - {type: spin, at: 70, duration: 1.5, rate: 3.0}       # fast in-place rotation, rad/s
//     - {type: textureless, at: 80, duration: 2, residual: 0.03}  # view fades to a blank wall
// Image faults change only the camera image: ground masks, depth and poses stay the truth. A spin
// overrides the driver's command (the robot really turns); a textureless fault fades the image's
// contrast linearly to `residual` of itself over its duration, as when driving up to a blank wall.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tenax/common/result.h"

namespace tenax {

struct WorldInfo;

struct Fault {
  enum class Type { kBlackout, kBlur, kExposure, kDrop, kKidnap, kSpin, kTextureless } type = Type::kBlackout;
  double at = 0.0;        // start, simulated seconds
  double duration = 0.0;  // seconds (0 for kidnap)
  double strength = 15;   // blur kernel size in pixels
  double gain = 0.3;      // exposure gain
  double x = 0, y = 0, yaw = 0;  // kidnap destination
  bool to_spawn = false;         // kidnap to the world's spawn pose instead (any world)
  double rate = 3.0;             // spin: rad/s (sign = direction)
  double residual = 0.03;        // textureless: contrast left at the end
  std::string origin;            // where it was read ("faults.yaml:6: faults[4]"), for errors
  std::string Name() const;
};

// The schedule: which faults are active at a time, and their effect on an image.
class FaultSchedule {
 public:
  FaultSchedule() = default;
  explicit FaultSchedule(std::vector<Fault> faults);
  // Reads a schedule; errors name the file, the line and the key (unknown type, missing 'at').
  static Result<FaultSchedule> Load(const std::filesystem::path& file);

  const std::vector<Fault>& faults() const { return faults_; }
  // An error naming the fault's file and line when a kidnap's destination (x, y) is not free for a
  // body of `body_radius_m` in `world` (inside or against an obstacle, off the floor): a robot
  // set down in a wall would be thrown out by the physics, not kidnapped. Kidnaps `to: spawn`
  // pass.
  Status CheckKidnapDestinations(const WorldInfo& world, double body_radius_m) const;
  // True when a drop fault covers time t.
  bool Dropped(double t) const;
  // Applies every image fault active at t to `bgr` (in place); returns how many applied.
  int ApplyToImage(double t, cv::Mat* bgr) const;
  // The turn rate of a spin covering time t, if any.
  std::optional<double> SpinRate(double t) const;
  // Kidnaps whose time lies in (t0, t1].
  std::vector<Fault> KidnapsBetween(double t0, double t1) const;
  // Faults that start in (t0, t1] and those that end in (t0, t1] (start + duration).
  std::vector<const Fault*> StartingBetween(double t0, double t1) const;
  std::vector<const Fault*> EndingBetween(double t0, double t1) const;

 private:
  std::vector<Fault> faults_;
};

}  // namespace tenax
