#include "tenax/sim/sim_frame_source.h"

#include <chrono>
#include <cmath>

namespace tenax {

SimulatorFrameSource::SimulatorFrameSource(std::unique_ptr<Simulator> sim, std::unique_ptr<Driver> driver,
                                           FaultSchedule faults, double seconds, EventLog* events)
    : sim_(std::move(sim)), driver_(std::move(driver)), faults_(std::move(faults)), seconds_(seconds), events_(events) {}

int SimulatorFrameSource::size() const {
  return static_cast<int>(std::floor(seconds_ * sim_->options().camera.fps + 1e-9)) + 1;
}

std::string SimulatorFrameSource::Describe() const {
  return "simulator: " + sim_->world().file.string() + " (" + std::to_string(size()) + " frames at " +
         std::to_string(sim_->options().camera.fps) + " fps, " + sim_->options().lighting + ")";
}

std::vector<PlanMarker> SimulatorFrameSource::PlanMarkers() const {
  std::vector<PlanMarker> out;
  for (const auto& m : marks_) {
    out.push_back({m.x, m.y, m.kind == 0 ? PlanMarker::Kind::kCollision
                             : m.kind == 1 ? PlanMarker::Kind::kFault
                                           : PlanMarker::Kind::kKidnap});
  }
  return out;
}

Trajectory SimulatorFrameSource::BaseTrajectory() const {
  Trajectory out;
  for (const SimFrame& p : poses_) out.push_back({p.t, p.T_W_B});
  return out;
}

std::vector<Eigen::Vector2d> SimulatorFrameSource::PathXY() const {
  std::vector<Eigen::Vector2d> out;
  for (const SimFrame& p : poses_) out.push_back(p.T_W_B.translation().head<2>());
  return out;
}

double SimulatorFrameSource::DrivenDistance() const {
  const auto path = PathXY();
  double d = 0.0;
  for (size_t i = 1; i < path.size(); ++i) {
    const double step = (path[i] - path[i - 1]).norm();
    if (step < 0.5) d += step;
  }
  return d;
}

Result<std::optional<Frame>> SimulatorFrameSource::Next() {
  const double fps = sim_->options().camera.fps;
  auto log = [&](double t, const std::string& type, const nlohmann::json& fields) {
    if (events_) events_->Write(t, type, fields);
  };
  while (rendered_ < size()) {
    const double t_next = rendered_ / fps;
    const auto t0 = std::chrono::steady_clock::now();
    // Kidnaps happen between frames: the robot is carried, not driven.
    for (Fault k : faults_.KidnapsBetween(prev_t_, t_next)) {
      if (k.to_spawn) {
        k.x = sim_->world().spawn_x;
        k.y = sim_->world().spawn_y;
        k.yaw = sim_->world().spawn_yaw;
      }
      sim_->StepTo(k.at);
      sim_->Teleport(k.x, k.y, k.yaw);
      log(k.at, "fault_start", {{"fault", "kidnap"}, {"x", k.x}, {"y", k.y}, {"yaw", k.yaw}});
      marks_.push_back({k.x, k.y, 2});
    }
    // The driver decides from the state at the previous frame; its command drives the robot until
    // this frame is rendered.
    Command cmd = driver_->Next(*sim_);
    if (auto rate = faults_.SpinRate(t_next)) cmd = {0.0, *rate};  // a spin fault takes the wheels
    sim_->SetCommand(cmd.v, cmd.omega);
    last_ = sim_->StepFrame();
    spent_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++rendered_;
    const double t = last_.t;
    const Eigen::Vector3d p = last_.T_W_B.translation();
    for (const Fault* f : faults_.StartingBetween(prev_t_, t)) {
      if (f->type == Fault::Type::kKidnap) continue;
      nlohmann::json fields = {{"fault", f->Name()}, {"duration", f->duration}};
      if (f->type == Fault::Type::kBlur) fields["strength"] = f->strength;
      if (f->type == Fault::Type::kExposure) fields["gain"] = f->gain;
      if (f->type == Fault::Type::kSpin) fields["rate"] = f->rate;
      if (f->type == Fault::Type::kTextureless) fields["residual"] = f->residual;
      log(f->at, "fault_start", fields);
      marks_.push_back({p.x(), p.y(), 1});
    }
    for (const Fault* f : faults_.EndingBetween(prev_t_, t)) log(f->at + f->duration, "fault_end", {{"fault", f->Name()}});
    while (collisions_logged_ < sim_->collision_log().size()) {
      const CollisionEvent& c = sim_->collision_log()[collisions_logged_++];
      log(c.t, "collision", {{"x", c.x}, {"y", c.y}, {"obstacle", c.obstacle}});
      marks_.push_back({c.x, c.y, 0});
    }
    SimFrame pose_only;
    pose_only.index = last_.index;
    pose_only.t = t;
    pose_only.T_W_B = last_.T_W_B;
    pose_only.T_W_C = last_.T_W_C;
    poses_.push_back(pose_only);
    prev_t_ = t;
    if (faults_.Dropped(t)) {
      ++dropped_;
      log(t, "frame_dropped", {{"frame", last_.index}});
      continue;
    }
    Frame out;
    out.index = index_++;
    // The timestamp in whole microseconds, as a recording holds it (TumDatasetWriter): a run and
    // its recording give the VLM the same numbers.
    out.t = std::round(t * 1e6) / 1e6;
    out.image = last_.bgr.clone();
    faults_.ApplyToImage(t, &out.image);
    out.ground_mask = last_.ground_mask;
    out.depth_m = last_.depth_m;
    out.T_W_C = last_.T_W_C;
    out.source_name = "simulator frame " + std::to_string(last_.index);
    return std::optional<Frame>(std::move(out));
  }
  return std::optional<Frame>();
}

}  // namespace tenax
