#pragma once
// The live simulator as a FrameSource: each Next() drives the robot for one camera period (the
// driver chooses the command), applies the scheduled faults and renders the frame. Dropped frames
// are not delivered; every fault, collision and drop is written to the event log when one is given.
//
//   auto sim = Simulator::Create(world, options);
//   SimulatorFrameSource source(std::move(*sim), std::make_unique<RandomWalkDriver>(seed), faults, 60.0, &events);
//   while (auto f = source.Next()) { if (!*f) break; Use(**f); }

#include <memory>
#include <vector>

#include "tenax/common/event_log.h"
#include "tenax/io/frame_source.h"
#include "tenax/sim/drivers.h"
#include "tenax/sim/faults.h"
#include "tenax/sim/floor_plan.h"
#include "tenax/geometry/trajectory.h"
#include "tenax/sim/simulator.h"

namespace tenax {

class SimulatorFrameSource : public FrameSource {
 public:
  // Runs until `seconds` of simulated time. `events` may be null; it must outlive this object.
  SimulatorFrameSource(std::unique_ptr<Simulator> sim, std::unique_ptr<Driver> driver, FaultSchedule faults,
                       double seconds, EventLog* events);

  Result<std::optional<Frame>> Next() override;
  const PinholeCamera& camera() const override { return sim_->camera(); }
  int size() const override;
  std::string Describe() const override;

  const Simulator& simulator() const { return *sim_; }
  Simulator& simulator() { return *sim_; }
  // The last rendered frame's full simulator data (base pose, mask), dropped frames included.
  const SimFrame& last_rendered() const { return last_; }
  int frames_rendered() const { return rendered_; }
  int frames_dropped() const { return dropped_; }
  // Seconds spent in physics and rendering (excludes the consumer's time).
  double sim_seconds_spent() const { return spent_s_; }
  // Base positions at each rendered frame, and where faults, collisions and kidnaps happened.
  const std::vector<SimFrame>& rendered_poses() const { return poses_; }
  struct Marked {
    double x, y;
    int kind;  // 0 collision, 1 fault, 2 kidnap
  };
  const std::vector<Marked>& marks() const { return marks_; }
  // The same as floor-plan markers.
  std::vector<PlanMarker> PlanMarkers() const;
  // The base's true trajectory over the rendered frames, its path in the plane, and the distance
  // driven (jumps longer than half a metre between frames are kidnaps and do not count).
  Trajectory BaseTrajectory() const;
  std::vector<Eigen::Vector2d> PathXY() const;
  double DrivenDistance() const;

 private:
  std::unique_ptr<Simulator> sim_;
  std::unique_ptr<Driver> driver_;
  FaultSchedule faults_;
  double seconds_;
  EventLog* events_;
  SimFrame last_;
  double prev_t_ = -1.0;
  int index_ = 0;
  int rendered_ = 0;
  int dropped_ = 0;
  double spent_s_ = 0.0;
  size_t collisions_logged_ = 0;
  std::vector<SimFrame> poses_;  // pose-only copies (no images)
  std::vector<Marked> marks_;
};

}  // namespace tenax
