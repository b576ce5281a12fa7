#pragma once
// The parts every closed loop in the simulator starts with (tenax drive, tenax explore): the
// ground segmenter, the fault schedule, a simulator that also renders the true ground mask and
// depth (the oracle segmenter's input and the coverage measure, never the controller's), and the
// controller's options completed with how the camera is mounted on the robot (a calibration, not
// a localization).

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "tenax/common/event_log.h"
#include "tenax/common/result.h"
#include "tenax/control/active_controller.h"
#include "tenax/control/ground_segmenter.h"
#include "tenax/sim/faults.h"
#include "tenax/sim/simulator.h"

namespace tenax {

struct ClosedLoopParts {
  std::unique_ptr<GroundSegmenter> segmenter;
  FaultSchedule faults;
  SimOptions sim_options;  // as used: masks and depth on
  std::unique_ptr<Simulator> sim;
};

Result<ClosedLoopParts> MakeClosedLoopParts(const std::filesystem::path& world, const SimOptions& sim,
                                            const std::string& segmenter, const SegmenterOptions& segmenter_options,
                                            const std::optional<std::filesystem::path>& faults);

// `controller` with the camera's mounting and the robot's radius from the simulator's options.
ActiveControllerOptions MountedController(ActiveControllerOptions controller, const SimOptions& sim);

// The controller's behaviour counts as metrics: recoveries, reorientations, stuck_turns, confined_turns,
// look_around_loops, look_around_abandoned, look_around_wanted, wall_follow_spells,
// wall_follow_spells_no_wall, look_around_loops_at_wall.
void AddControllerCounts(const ActiveController& controller, nlohmann::json* metrics);

// The controller's events of one control step but the recovery's (reorient_start,
// stuck_turn_start, confined_turn_start, look_around_loop with its side and whether it began at a
// wall, look_around_abandoned, wall_follow_start with its side, wall_follow_end), each with its reason, at the robot's
// true position p_W.
void WriteControllerEvents(EventLog& events, double t, const ControlCommand& c, const Eigen::Vector3d& p_W);

}  // namespace tenax
