// tenax simulate records a dataset that the TUM frame source reads back unchanged, the same seed
// giving the same files bit for bit.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tenax/io/frame_source.h"
#include "tenax/sim/recorder.h"
#include "tenax/sim/simulator.h"

namespace tenax {
namespace {
namespace fs = std::filesystem;

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

RecordOptions SmallRun(const std::string& faults_file) {
  RecordOptions o;
  o.world = *ResolveWorld("default");
  o.seconds = 2.0;
  o.seed = 9;
  o.progress = false;
  o.sim.camera.width = 160;
  o.sim.camera.height = 120;
  if (!faults_file.empty()) o.faults = faults_file;
  return o;
}

TEST(SimulateRoundTrip, SameSeedSameDatasetAndTumSourceReadsItBack) {
  const fs::path root = fs::temp_directory_path() / "tenax_roundtrip";
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path faults = root / "faults.yaml";
  std::ofstream(faults) << "faults: [{type: blackout, at: 0.5, duration: 0.2}, {type: drop, at: 1.0, duration: 0.2},\n"
                           "         {type: kidnap, at: 1.5, x: 1.0, y: -1.0, yaw: 1.57}]\n";
  auto a = RecordDataset(SmallRun(faults.string()), root / "a");
  ASSERT_TRUE(a) << a.error().message;
  auto b = RecordDataset(SmallRun(faults.string()), root / "b");
  ASSERT_TRUE(b) << b.error().message;
  for (const char* f : {"rgb.txt", "groundtruth.txt", "masks.txt", "rgb/000005.png", "masks/000005.png", "depth/000010.png"}) {
    EXPECT_EQ(ReadBytes(root / "a" / f), ReadBytes(root / "b" / f)) << f;
  }
  const int frames = (*a)["frames"];
  EXPECT_EQ((*a)["frames_dropped"].get<int>() + frames, 31);
  EXPECT_GE((*a)["frames_dropped"].get<int>(), 2);
  // Every fault is an event.
  std::ifstream events(root / "a" / "events.jsonl");
  std::string all((std::istreambuf_iterator<char>(events)), std::istreambuf_iterator<char>());
  EXPECT_NE(all.find("\"fault\":\"blackout\""), std::string::npos);
  EXPECT_NE(all.find("\"fault\":\"kidnap\""), std::string::npos);
  EXPECT_NE(all.find("frame_dropped"), std::string::npos);

  auto source = OpenDataset("tum:" + (root / "a").string(), std::nullopt);
  ASSERT_TRUE(source) << source.error().message;
  int read = 0;
  bool saw_black = false;
  std::optional<SE3> last;
  while (true) {
    auto f = (*source)->Next();
    ASSERT_TRUE(f) << f.error().message;
    if (!*f) break;
    ++read;
    ASSERT_TRUE((*f)->T_W_C);
    ASSERT_FALSE((*f)->ground_mask.empty());
    EXPECT_EQ((*f)->image.size(), cv::Size(160, 120));
    if (cv::norm((*f)->image, cv::NORM_INF) == 0) saw_black = true;
    last = (*f)->T_W_C;
  }
  EXPECT_EQ(read, frames);
  EXPECT_TRUE(saw_black);
  ASSERT_TRUE(last);
  EXPECT_NEAR(last->translation().x(), 1.0 + 0.1 * std::cos(1.57), 0.2);  // kidnapped to (1, -1)
  EXPECT_TRUE(fs::exists(root / "a" / "plots" / "topdown.png"));
  EXPECT_TRUE(fs::exists(root / "a" / "metrics.json"));
  EXPECT_TRUE(fs::exists(root / "a" / "trajectory.txt"));
}

}  // namespace
}  // namespace tenax
