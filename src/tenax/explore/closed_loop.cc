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
  if (Status st = p.faults.CheckKidnapDestinations((*simulator)->world(), sim.robot.body_radius_m); !st)
    return st.error();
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

void AddControllerCounts(const ActiveController& controller, nlohmann::json* m) {
  (*m)["recoveries"] = controller.recoveries();
  (*m)["reorientations"] = controller.reorientations();
  (*m)["stuck_turns"] = controller.stuck_turns();
  (*m)["confined_turns"] = controller.confined_turns();
  (*m)["look_around_loops"] = controller.loops();
  (*m)["look_around_abandoned"] = controller.loops_abandoned();
  (*m)["look_around_wanted"] = controller.loops_wanted();
  (*m)["wall_follow_spells"] = controller.wall_spells();
  (*m)["wall_follow_spells_no_wall"] = controller.wall_spells_no_wall();
  (*m)["look_around_loops_at_wall"] = controller.wall_loops();
  (*m)["unseen_floor_stops"] = controller.unseen_floor_stops();
  (*m)["stretch_traps"] = controller.traps();
}

void WriteControllerEvents(EventLog& events, double t, const ControlCommand& c, const Eigen::Vector3d& p) {
  auto at = [&](nlohmann::json fields) {
    fields["x"] = p.x();
    fields["y"] = p.y();
    return fields;
  };
  if (c.reorient_started) {
    events.Write(t, "reorient_start", at({{"reason", "random re-orientation after a spell of goal driving"}}));
  }
  if (c.stuck_turn_started) {
    events.Write(t, "stuck_turn_start", at({{"reason", "under 5 cm and 90 deg net motion in the stuck window"}}));
  }
  if (c.confined_turn_started) {
    events.Write(t, "confined_turn_start", at({{"reason", "every position of the confined window within its radius"}}));
  }
  if (c.trap_started) {
    events.Write(
        t, "stretch_trap",
        at({{"reason", "a turn out of a spot where the last began: guessed feet over floor seen free dropped"}}));
  }
  if (c.loop_started) {
    events.Write(t, "look_around_loop",
                 at({{"reason", c.loop_wanted ? "incomplete place" : "random spell"},
                     {"side", c.loop_side > 0 ? "left" : "right"},
                     {"at_wall", c.loop_at_wall}}));
  }
  if (c.loop_abandoned) events.Write(t, "look_around_abandoned", at({{"reason", c.loop_abandon_reason}}));
  if (c.wall_started) events.Write(t, "wall_follow_start", at({{"side", c.wall_side > 0 ? "left" : "right"}}));
  if (c.wall_ended) {
    nlohmann::json e = {{"reason", c.wall_end_reason}};
    if (c.wall_from_contact_m >= 0.0) e["from_contact_m"] = c.wall_from_contact_m;
    events.Write(t, "wall_follow_end", at(e));
  }
}

}  // namespace tenax
