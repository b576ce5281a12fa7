#pragma once
// The MuJoCo simulator: a world (an MJCF file of the environment only) plus the robot tenax adds
// to it, a differential-drive base with a forward-looking pitched camera. Owns mjModel/mjData
// and the offscreen renderer (OSMesa) with RAII; MuJoCo types stay inside this module.
//
//   auto sim = Simulator::Create(ResolveWorld("default").value(), SimOptions{});
//   (*sim)->SetCommand(0.2, 0.1);             // v m/s, omega rad/s
//   SimFrame f = (*sim)->StepFrame();         // physics to the next camera time, then render
//   cv::imwrite("rgb.png", f.bgr);
//
// Not thread-safe: one thread owns a Simulator (the OpenGL context is bound to it).

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tenax/camera/pinhole_camera.h"
#include "tenax/common/result.h"
#include "tenax/geometry/se3.h"
#include "tenax/sim/sim_options.h"

namespace tenax {

struct SimFrame {
  int index = 0;
  double t = 0.0;       // simulated seconds
  cv::Mat bgr;          // CV_8UC3
  cv::Mat ground_mask;  // CV_8UC1, 255 where the pixel shows a geom named floor*; empty if off
  cv::Mat depth_m;      // CV_32F metres along the optical axis; empty if off
  SE3 T_W_C;            // true camera pose (OpenCV axes)
  SE3 T_W_B;            // true base pose (x forward, z up)
};

struct CollisionEvent {
  double t = 0.0;
  double x = 0.0, y = 0.0;  // base position when the contact began
  std::string obstacle;     // the geom touched (its name, or "geom <id>")
};

// An obstacle of the world seen from above, for floor-plan pictures and free-space tests.
struct Footprint {
  enum class Shape { kBox, kCircle } shape = Shape::kBox;
  double x = 0, y = 0;      // centre, world frame
  double half_x = 0, half_y = 0, yaw = 0;  // boxes
  double radius = 0;        // circles
  double z_min = 0, z_max = 0;
  std::string name;
};

struct WorldInfo {
  std::filesystem::path file;
  double spawn_x = 0, spawn_y = 0, spawn_yaw = 0;
  double floor_min_x = -5, floor_max_x = 5, floor_min_y = -5, floor_max_y = 5;  // union of floor geoms
  std::vector<Footprint> obstacles;  // every static non-floor geom that reaches the robot's height
  std::vector<Footprint> floors;     // the floor geoms of finite size, as boxes
  int floor_geoms = 0;
};

// The path of a shipped world by name ("default", "corridor", "two_rooms", ...) or any MJCF path.
// Shipped worlds are looked up in $TENAX_WORLDS_DIR, then <exe>/../share/tenax/worlds, then the
// source tree. The error lists the shipped names.
Result<std::filesystem::path> ResolveWorld(const std::string& name_or_path);
// The names of the shipped worlds.
std::vector<std::string> ShippedWorlds();

class Simulator {
 public:
  // Loads `world`, adds the robot at the world's spawn site (or the origin), applies the lighting
  // preset and fills generated textures. Errors name the file: MuJoCo's parse error, no floor geom,
  // an OpenGL context that cannot be made.
  static Result<std::unique_ptr<Simulator>> Create(const std::filesystem::path& world, const SimOptions& options);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // The (v, omega) command the wheels follow from now on, clipped to the wheels' top speed.
  void SetCommand(double v_mps, double omega_rps);
  // Advances the physics until the simulated time reaches t (no rendering).
  void StepTo(double t);
  // Advances to the next camera time (1/fps after the previous frame) and renders it.
  SimFrame StepFrame();
  // Renders the current state without stepping.
  SimFrame Render();
  // Moves the robot to (x, y, yaw) at rest, as in a kidnapping.
  void Teleport(double x, double y, double yaw);

  double time() const;
  SE3 T_W_B() const;
  SE3 T_W_C() const;
  // Base velocity in its own frame: forward speed (m/s) and yaw rate (rad/s).
  Eigen::Vector2d BaseVelocity() const;
  // Distance from the base centre, at obstacle height, to the nearest obstacle along a horizontal
  // ray at `bearing` (radians, 0 = ahead, positive left); `max_range` when nothing is hit.
  double RayDistance(double bearing, double max_range) const;

  int collisions() const { return static_cast<int>(collisions_.size()); }
  const std::vector<CollisionEvent>& collision_log() const { return collisions_; }
  const WorldInfo& world() const { return world_; }
  const PinholeCamera& camera() const { return camera_; }
  const SimOptions& options() const { return options_; }
  // MuJoCo warnings seen so far (each also logged).
  int warnings() const;

  // Applies the lighting preset ("day" or "night") to the model's lights.
  Status SetLighting(const std::string& preset);

 private:
  struct Impl;
  explicit Simulator(std::unique_ptr<Impl> impl);
  void PhysicsStep();
  void UpdateContacts();

  std::unique_ptr<Impl> impl_;
  SimOptions options_;
  WorldInfo world_;
  PinholeCamera camera_;
  std::vector<CollisionEvent> collisions_;
  bool touching_ = false;
  double last_touch_t_ = -1e9;
  int frame_index_ = 0;
  double next_frame_t_ = 0.0;
};

}  // namespace tenax
