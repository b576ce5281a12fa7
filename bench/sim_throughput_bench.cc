// Simulator step + render throughput, in frames per second, at 640 x 480 and 320 x 240, with and
// without the ground-mask/depth pass. Each configuration runs `--repeats` times over `--frames`
// frames of random-walk driving in the default world; the median is printed with the spread.
//
//   build/bench/sim_throughput_bench [--frames 150] [--repeats 5] [--world default]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "tenax/sim/drivers.h"
#include "tenax/sim/simulator.h"

namespace {

double MedianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 150, repeats = 5;
  std::string world = "default";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--world")) world = argv[i + 1];
  }
  auto path = tenax::ResolveWorld(world);
  if (!path) {
    std::fprintf(stderr, "%s\n", path.error().message.c_str());
    return 1;
  }
  struct Config {
    int w, h;
    bool mask_depth;
  };
  std::printf("simulator step + render throughput, world %s, %d frames x %d repeats (median [min, max] fps)\n",
              world.c_str(), frames, repeats);
  for (const Config c : {Config{640, 480, false}, Config{640, 480, true}, Config{320, 240, false}, Config{320, 240, true}}) {
    std::vector<double> fps;
    for (int r = 0; r < repeats; ++r) {
      tenax::SimOptions o;
      o.camera.width = c.w;
      o.camera.height = c.h;
      o.camera.render_mask = c.mask_depth;
      o.camera.render_depth = c.mask_depth;
      auto sim = tenax::Simulator::Create(*path, o);
      if (!sim) {
        std::fprintf(stderr, "%s\n", sim.error().message.c_str());
        return 1;
      }
      tenax::RandomWalkDriver driver(r);
      (*sim)->StepFrame();  // warm-up: textures uploaded, caches filled
      const auto t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < frames; ++i) {
        const tenax::Command cmd = driver.Next(**sim);
        (*sim)->SetCommand(cmd.v, cmd.omega);
        (*sim)->StepFrame();
      }
      fps.push_back(frames / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::printf("  %4d x %-4d %-18s %6.1f fps  [%.1f, %.1f]\n", c.w, c.h, c.mask_depth ? "rgb + mask + depth" : "rgb",
                MedianOf(fps), *std::min_element(fps.begin(), fps.end()), *std::max_element(fps.begin(), fps.end()));
  }
  return 0;
}
