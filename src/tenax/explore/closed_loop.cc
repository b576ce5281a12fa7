#include "tenax/explore/closed_loop.h"

namespace tenax {

Result<ClosedLoopParts> MakeClosedLoopParts(const std::filesystem::path& world, const SimOptions& sim,
                                            const std::string& segmenter, const SegmenterOptions& segmenter_options,
                                            const std::optional<std::filesystem::path>& faults) {
  ClosedLoopParts p;
  auto s = MakeGroundSegmenter(segmenter, segmenter_options);
  if (!s) return s.error();
  p.segmenter = std::move(*s);
  if (faults) {
    auto f = FaultSchedule::Load(*faults);
    if (!f) return f.error();
    p.faults = std::move(*f);
  }
  p.sim_options = sim;
  p.sim_options.camera.render_mask = true;
  p.sim_options.camera.render_depth = true;
  auto simulator = Simulator::Create(world, p.sim_options);
  if (!simulator) return simulator.error();
  p.sim = std::move(*simulator);
  return p;
}

ActiveControllerOptions MountedController(ActiveControllerOptions c, const SimOptions& sim) {
  c.camera_height_m = sim.camera.height_m;
  c.camera_pitch_deg = sim.camera.pitch_deg;
  c.camera_forward_m = sim.camera.forward_m;
  c.robot_radius_m = sim.robot.body_radius_m;
  return c;
}

}  // namespace tenax
