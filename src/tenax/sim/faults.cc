#include "tenax/sim/faults.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "tenax/common/yaml_fields.h"
#include "tenax/sim/free_space.h"
#include "tenax/sim/simulator.h"

namespace tenax {

std::string Fault::Name() const {
  switch (type) {
    case Type::kBlackout: return "blackout";
    case Type::kBlur: return "blur";
    case Type::kExposure: return "exposure";
    case Type::kDrop: return "drop";
    case Type::kKidnap: return "kidnap";
    case Type::kSpin:
      return "spin";
    case Type::kTextureless:
      return "textureless";
  }
  return "unknown";
}

FaultSchedule::FaultSchedule(std::vector<Fault> faults) : faults_(std::move(faults)) {
  std::stable_sort(faults_.begin(), faults_.end(), [](const Fault& a, const Fault& b) { return a.at < b.at; });
}

Result<FaultSchedule> FaultSchedule::Load(const std::filesystem::path& file) {
  auto root = LoadYamlFile(file);
  if (!root) return root.error();
  YamlFields top(*root, file.string());
  YAML::Node list;
  top.Get("faults", &list);
  if (Status s = top.Finish(); !s) return s.error();
  if (!list || !list.IsSequence()) return Error{file.string() + ": expected 'faults: [{type: ..., at: ...}, ...]'"};
  std::vector<Fault> faults;
  for (size_t i = 0; i < list.size(); ++i) {
    YamlFields f(list[i], file.string(), "faults[" + std::to_string(i) + "]");
    Fault fault;
    fault.origin = file.string() + (list[i].Mark().line >= 0 ? ":" + std::to_string(list[i].Mark().line + 1) : "") +
                   ": faults[" + std::to_string(i) + "]";
    std::string type;
    double at = -1;
    f.Get("type", &type);
    f.Get("at", &at);
    if (type == "blackout") {
      fault.type = Fault::Type::kBlackout;
    } else if (type == "blur") {
      fault.type = Fault::Type::kBlur;
      f.Get("strength", &fault.strength);
      if (!(fault.strength >= 1 && fault.strength <= 201)) f.Fail("strength", "must be in [1, 201] pixels");
    } else if (type == "exposure") {
      fault.type = Fault::Type::kExposure;
      f.Get("gain", &fault.gain);
      if (!(fault.gain >= 0 && fault.gain <= 20)) f.Fail("gain", "must be in [0, 20]");
    } else if (type == "drop") {
      fault.type = Fault::Type::kDrop;
    } else if (type == "kidnap") {
      fault.type = Fault::Type::kKidnap;
      std::string to;
      f.Get("to", &to);
      if (!to.empty() && to != "spawn") f.Fail("to", "the only named destination is 'spawn'");
      fault.to_spawn = to == "spawn";
      f.Get("x", &fault.x);
      f.Get("y", &fault.y);
      f.Get("yaw", &fault.yaw);
    } else if (type == "spin") {
      fault.type = Fault::Type::kSpin;
      f.Get("rate", &fault.rate);
      if (!(std::abs(fault.rate) > 0 && std::abs(fault.rate) <= 10))
        f.Fail("rate", "must be non-zero, at most 10 rad/s");
    } else if (type == "textureless") {
      fault.type = Fault::Type::kTextureless;
      f.Get("residual", &fault.residual);
      if (!(fault.residual >= 0 && fault.residual < 1)) f.Fail("residual", "must be in [0, 1)");
    } else {
      f.Fail("type", "unknown fault type '" + type + "' (blackout, blur, exposure, drop, kidnap, spin, textureless)");
    }
    if (fault.type != Fault::Type::kKidnap) {
      f.Get("duration", &fault.duration);
      if (!(fault.duration > 0)) f.Fail("duration", "must be positive seconds");
    }
    if (!(at >= 0)) f.Fail("at", "a start time 'at' >= 0 seconds is required");
    fault.at = at;
    if (Status s = f.Finish(); !s) return s.error();
    faults.push_back(fault);
  }
  return FaultSchedule(std::move(faults));
}

Status FaultSchedule::CheckKidnapDestinations(const WorldInfo& world, double body_radius_m) const {
  for (const Fault& f : faults_) {
    if (f.type != Fault::Type::kKidnap || f.to_spawn) continue;
    const std::string why = WhyNotFree(world, f.x, f.y, body_radius_m);
    if (why.empty()) continue;
    char what[128];
    std::snprintf(what, sizeof what,
                  "kidnap destination (%.2f, %.2f) is not free for the robot's body (radius %.2f m) in ", f.x, f.y,
                  body_radius_m);
    return Error{(f.origin.empty() ? std::string("a fault") : f.origin) + ": " + what + world.file.string() + ": " +
                 why};
  }
  return {};
}

bool FaultSchedule::Dropped(double t) const {
  for (const auto& f : faults_) {
    if (f.type == Fault::Type::kDrop && t >= f.at && t < f.at + f.duration) return true;
  }
  return false;
}

int FaultSchedule::ApplyToImage(double t, cv::Mat* bgr) const {
  int applied = 0;
  for (const auto& f : faults_) {
    if (!(t >= f.at && t < f.at + f.duration)) continue;
    switch (f.type) {
      case Fault::Type::kBlackout:
        bgr->setTo(cv::Scalar::all(0));
        break;
      case Fault::Type::kBlur: {
        const int k = static_cast<int>(f.strength) | 1;
        cv::GaussianBlur(*bgr, *bgr, cv::Size(k, k), 0);
        break;
      }
      case Fault::Type::kExposure:
        bgr->convertTo(*bgr, -1, f.gain, 0);
        break;
      case Fault::Type::kTextureless: {
        const double progress = std::clamp((t - f.at) / f.duration, 0.0, 1.0);
        const double contrast = 1.0 - progress * (1.0 - f.residual);
        const cv::Scalar mean = cv::mean(*bgr);
        cv::Mat flat(bgr->size(), bgr->type(), mean);
        cv::addWeighted(*bgr, contrast, flat, 1.0 - contrast, 0.0, *bgr);
        break;
      }
      default:
        continue;
    }
    ++applied;
  }
  return applied;
}

std::optional<double> FaultSchedule::SpinRate(double t) const {
  for (const auto& f : faults_) {
    if (f.type == Fault::Type::kSpin && t >= f.at && t < f.at + f.duration) return f.rate;
  }
  return std::nullopt;
}

std::vector<Fault> FaultSchedule::KidnapsBetween(double t0, double t1) const {
  std::vector<Fault> out;
  for (const auto& f : faults_) {
    if (f.type == Fault::Type::kKidnap && f.at > t0 && f.at <= t1) out.push_back(f);
  }
  return out;
}

std::vector<const Fault*> FaultSchedule::StartingBetween(double t0, double t1) const {
  std::vector<const Fault*> out;
  for (const auto& f : faults_) {
    if (f.at > t0 && f.at <= t1) out.push_back(&f);
  }
  return out;
}

std::vector<const Fault*> FaultSchedule::EndingBetween(double t0, double t1) const {
  std::vector<const Fault*> out;
  for (const auto& f : faults_) {
    if (f.type != Fault::Type::kKidnap && f.at + f.duration > t0 && f.at + f.duration <= t1) out.push_back(&f);
  }
  return out;
}

}  // namespace tenax
