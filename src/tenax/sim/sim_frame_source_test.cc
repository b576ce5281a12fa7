#include "tenax/sim/sim_frame_source.h"

#include <gtest/gtest.h>

namespace tenax {
namespace {

TEST(SimulatorFrameSource, DeliversFramesWithPosesMasksAndFaults) {
  SimOptions o;
  o.camera.width = 96;
  o.camera.height = 72;
  auto sim = Simulator::Create(*ResolveWorld("default"), o);
  ASSERT_TRUE(sim) << sim.error().message;
  Fault drop;
  drop.type = Fault::Type::kDrop;
  drop.at = 0.3;
  drop.duration = 0.2;
  Fault exposure;
  exposure.type = Fault::Type::kExposure;
  exposure.at = 0.6;
  exposure.duration = 0.2;
  exposure.gain = 0.0;
  EventLog events;  // counts only
  SimulatorFrameSource source(std::move(*sim), std::make_unique<RandomWalkDriver>(1), FaultSchedule({drop, exposure}),
                              1.0, &events);
  EXPECT_EQ(source.size(), 16);
  int frames = 0, dark = 0;
  double last_t = -1;
  while (true) {
    auto f = source.Next();
    ASSERT_TRUE(f);
    if (!*f) break;
    ++frames;
    EXPECT_GT((*f)->t, last_t);
    last_t = (*f)->t;
    ASSERT_TRUE((*f)->T_W_C);
    EXPECT_EQ((*f)->image.size(), cv::Size(96, 72));
    EXPECT_EQ((*f)->ground_mask.size(), cv::Size(96, 72));
    if (cv::norm((*f)->image, cv::NORM_INF) == 0) ++dark;
  }
  EXPECT_EQ(source.frames_rendered(), 16);
  EXPECT_EQ(source.frames_dropped(), 3);  // t = 0.333, 0.4, 0.467
  EXPECT_EQ(frames, 13);
  EXPECT_EQ(dark, 3);                     // t = 0.6, 0.667, 0.733
  EXPECT_EQ(events.counts().at("frame_dropped"), 3);
  EXPECT_EQ(events.counts().at("fault_start"), 2);
}

}  // namespace
}  // namespace tenax
