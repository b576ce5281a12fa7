#include "tenax/sim/sim_options.h"

#include <sstream>

namespace tenax {

bool SimOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (camera.width < 16 || camera.height < 16 || camera.width > 4096 || camera.height > 4096) {
    return fail("camera size must be within 16..4096 pixels");
  }
  if (camera.shadow_size < 0 || camera.shadow_size > 8192) return fail("camera.shadow_size must be in [0, 8192]");
  if (!(camera.fps > 0.0 && camera.fps <= 200.0)) return fail("camera.fps must be in (0, 200]");
  if (!(camera.fovy_deg > 5.0 && camera.fovy_deg < 170.0)) return fail("camera.fovy_deg must be in (5, 170)");
  if (!(camera.pitch_deg > -80.0 && camera.pitch_deg < 80.0)) return fail("camera.pitch_deg must be in (-80, 80)");
  if (!(camera.height_m > 0.05 && camera.height_m < 3.0)) return fail("camera.height_m must be in (0.05, 3)");
  if (!(robot.wheel_separation_m > 0.05) || !(robot.wheel_radius_m > 0.005)) return fail("robot wheel geometry must be positive");
  if (!(robot.body_radius_m > robot.wheel_separation_m / 2)) return fail("robot.body_radius_m must cover the wheels");
  if (!(timestep_s > 1e-4 && timestep_s <= 0.01)) return fail("timestep_s must be in (1e-4, 0.01]");
  if (lighting != "day" && lighting != "night") return fail("lighting must be 'day' or 'night', got '" + lighting + "'");
  return true;
}

void ReadSimOptions(YamlFields& f, SimOptions* o) {
  YamlFields& cam = f.Child("camera");
  cam.Get("width", &o->camera.width);
  cam.Get("height", &o->camera.height);
  cam.Get("fps", &o->camera.fps);
  cam.Get("height_m", &o->camera.height_m);
  cam.Get("forward_m", &o->camera.forward_m);
  cam.Get("pitch_deg", &o->camera.pitch_deg);
  cam.Get("fovy_deg", &o->camera.fovy_deg);
  cam.Get("render_mask", &o->camera.render_mask);
  cam.Get("render_depth", &o->camera.render_depth);
  cam.Get("shadow_size", &o->camera.shadow_size);
  YamlFields& robot = f.Child("robot");
  robot.Get("wheel_separation_m", &o->robot.wheel_separation_m);
  robot.Get("wheel_radius_m", &o->robot.wheel_radius_m);
  robot.Get("body_radius_m", &o->robot.body_radius_m);
  robot.Get("mass_kg", &o->robot.mass_kg);
  robot.Get("max_wheel_speed", &o->robot.max_wheel_speed);
  robot.Get("wheel_kv", &o->robot.wheel_kv);
  f.Get("timestep_s", &o->timestep_s);
  f.Get("lighting", &o->lighting);
  f.Get("collision_debounce_s", &o->collision_debounce_s);
}

std::string SimOptionsToYaml(const SimOptions& o) {
  std::ostringstream s;
  s << "camera:\n  width: " << o.camera.width << "\n  height: " << o.camera.height << "\n  fps: " << o.camera.fps
    << "\n  height_m: " << o.camera.height_m << "\n  forward_m: " << o.camera.forward_m
    << "\n  pitch_deg: " << o.camera.pitch_deg << "\n  fovy_deg: " << o.camera.fovy_deg
    << "\n  render_mask: " << (o.camera.render_mask ? "true" : "false")
    << "\n  render_depth: " << (o.camera.render_depth ? "true" : "false")
    << "\n  shadow_size: " << o.camera.shadow_size << "\nrobot:\n  wheel_separation_m: "
    << o.robot.wheel_separation_m << "\n  wheel_radius_m: " << o.robot.wheel_radius_m
    << "\n  body_radius_m: " << o.robot.body_radius_m << "\n  mass_kg: " << o.robot.mass_kg
    << "\n  max_wheel_speed: " << o.robot.max_wheel_speed << "\n  wheel_kv: " << o.robot.wheel_kv
    << "\ntimestep_s: " << o.timestep_s << "\nlighting: " << o.lighting
    << "\ncollision_debounce_s: " << o.collision_debounce_s << "\n";
  return s.str();
}

}  // namespace tenax
