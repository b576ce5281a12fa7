#include "tenax/sim/query_renderer.h"

#include <random>

#include "tenax/common/atomic_file.h"
#include "tenax/common/event_log.h"
#include "tenax/common/progress.h"
#include "tenax/io/tum_dataset_writer.h"
#include "tenax/sim/free_space.h"
#include "tenax/sim/simulator.h"

namespace tenax {

Result<nlohmann::json> RenderQueries(const QueryOptions& o, const std::filesystem::path& out) {
  if (o.count < 1) return Error{"--queries must be at least 1"};
  SimOptions so = o.sim;
  so.camera.render_depth = o.write_depth;
  so.camera.render_mask = o.write_masks;
  auto sim = Simulator::Create(o.world, so);
  if (!sim) return sim.error();
  if (auto s = EnsureDirectory(out); !s) return s.error();
  auto writer = TumDatasetWriter::Create(out, (*sim)->camera(), o.write_masks, o.write_depth);
  if (!writer) return writer.error();
  if (auto s = WriteFileAtomically(out / "options.yaml", SimOptionsToYaml(so)); !s) return s.error();
  std::mt19937_64 rng(o.seed);
  ProgressLine progress("queries", 5.0);
  for (int i = 0; i < o.count; ++i) {
    const auto pose = SampleFreePose((*sim)->world(), so.robot.body_radius_m + o.clearance_m, rng);
    if (!pose) return Error{o.world.string() + ": no free pose found for query " + std::to_string(i)};
    (*sim)->Teleport(pose->x, pose->y, pose->yaw);
    const SimFrame f = (*sim)->Render();
    if (auto s = writer->Add(i + 1.0, f.bgr, o.write_masks ? f.ground_mask : cv::Mat(),
                             o.write_depth ? f.depth_m : cv::Mat(), (*sim)->T_W_C());
        !s) {
      return s.error();
    }
    if (o.progress) progress.Update(cv::format("query %d/%d", i + 1, o.count));
  }
  if (auto s = writer->Finish(); !s) return s.error();
  if (o.progress) progress.Finish(cv::format("%d queries", o.count));
  nlohmann::json m = {{"command", "simulate --queries"},
                      {"world", o.world.string()},
                      {"queries", o.count},
                      {"seed", o.seed},
                      {"lighting", so.lighting},
                      {"width", (*sim)->camera().width},
                      {"height", (*sim)->camera().height}};
  if (auto s = WriteJsonAtomically(out / "metrics.json", m); !s) return s.error();
  return m;
}

}  // namespace tenax
