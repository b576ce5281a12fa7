#pragma once
// Options of the simulator: the robot, its camera and the physics. Defaults give a TurtleBot 2-like
// robot with a 640 x 480, 15 Hz camera 0.35 m above the floor pitched 17 degrees down.

#include <cstdint>
#include <string>

#include "tenax/common/yaml_fields.h"

namespace tenax {

struct SimCameraOptions {
  int width = 640;             // pixels
  int height = 480;            // pixels
  double fps = 15.0;           // frames per simulated second
  double height_m = 0.35;      // optical centre above the floor
  double forward_m = 0.10;     // optical centre ahead of the wheel axle
  double pitch_deg = 17.0;     // downward pitch of the optical axis
  double fovy_deg = 60.0;      // vertical field of view
  bool render_mask = true;     // render the per-pixel ground mask (a second render pass)
  bool render_depth = true;    // read back metric depth (from the mask pass when both are on)
  // Side of each light's shadow map in pixels (MuJoCo's default, 4096, costs a large depth pass
  // per light and frame on a software renderer); 0 keeps the world's own setting.
  int shadow_size = 1024;
};

struct SimRobotOptions {
  double wheel_separation_m = 0.23;
  double wheel_radius_m = 0.035;
  double body_radius_m = 0.177;   // the collision cylinder of the base (TurtleBot 2: 354 mm)
  double mass_kg = 2.4;
  double max_wheel_speed = 20.0;  // rad/s; commands are clipped to it (0.7 m/s at the rim)
  double wheel_kv = 0.8;          // velocity servo gain, N m per rad/s
};

struct SimOptions {
  SimCameraOptions camera;
  SimRobotOptions robot;
  double timestep_s = 0.002;      // physics step
  std::string lighting = "day";   // "day" or "night"
  // A collision starts when the robot touches an obstacle after this long without contact.
  double collision_debounce_s = 0.3;

  bool Check(std::string* why) const;
};

// Fills `options` from a YAML view (keys: camera, robot, timestep_s, lighting, collision_debounce_s).
void ReadSimOptions(YamlFields& fields, SimOptions* options);
// The resolved options as YAML text, echoed into a run's output folder.
std::string SimOptionsToYaml(const SimOptions& options);

}  // namespace tenax
