// Ground segmenter throughput on one core at 160 x 120 (the controller's working size), and the
// accuracy on the same frames, for every segmenter kind. Frames are rendered from random free
// poses of the default world, day and night; OpenCV is limited to one thread.
//
//   build/bench/segmenter_bench [--frames 60] [--repeats 5] [--segmenters classical,cnn]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tenax/control/ground_segmenter.h"
#include "tenax/sim/free_space.h"
#include "tenax/sim/simulator.h"

int main(int argc, char** argv) {
  int frames = 60, repeats = 5;
  std::string kinds = "classical,cnn";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--segmenters")) kinds = argv[i + 1];
  }
  cv::setNumThreads(1);
  std::vector<tenax::SimFrame> images;
  for (const char* lighting : {"day", "night"}) {
    tenax::SimOptions o;
    o.camera.width = 160;
    o.camera.height = 120;
    o.camera.render_depth = false;
    o.lighting = lighting;
    auto sim = tenax::Simulator::Create(*tenax::ResolveWorld("default"), o);
    if (!sim) {
      std::fprintf(stderr, "%s\n", sim.error().message.c_str());
      return 1;
    }
    std::mt19937_64 rng(1);
    for (int i = 0; i < frames / 2; ++i) {
      const auto p = tenax::SampleFreePose((*sim)->world(), 0.25, rng);
      (*sim)->Teleport(p->x, p->y, p->yaw);
      images.push_back((*sim)->Render());
    }
  }
  std::printf("ground segmenters at 160 x 120, one OpenCV thread, %zu frames (half day, half night) x %d repeats\n",
              images.size(), repeats);
  std::stringstream list(kinds);
  std::string kind;
  while (std::getline(list, kind, ',')) {
    auto seg = tenax::MakeGroundSegmenter(kind, {});
    if (!seg) {
      std::printf("  %-10s %s\n", kind.c_str(), seg.error().message.c_str());
      continue;
    }
    std::vector<double> fps;
    double inter = 0, uni = 0;
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      for (const auto& f : images) {
        auto m = (*seg)->Segment({f.bgr, f.ground_mask});
        if (r == 0 && m) {
          inter += cv::countNonZero(*m & f.ground_mask);
          uni += cv::countNonZero(*m | f.ground_mask);
        }
      }
      fps.push_back(images.size() / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(fps.begin(), fps.end());
    std::printf("  %-10s %7.1f fps  [%.1f, %.1f]   ground IoU %.4f\n", kind.c_str(), fps[fps.size() / 2], fps.front(),
                fps.back(), uni > 0 ? inter / uni : 0.0);
  }
  return 0;
}
