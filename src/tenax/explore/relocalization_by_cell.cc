#include "tenax/explore/relocalization_by_cell.h"

#include <fstream>
#include <string>

namespace tenax {

Result<std::vector<RelocalizationOutcome>> ReadRelocalizationOutcomes(const std::filesystem::path& jsonl,
                                                                      double success_m) {
  std::ifstream in(jsonl);
  if (!in) return Error{"cannot open " + jsonl.string()};
  std::vector<RelocalizationOutcome> out;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    const std::string where = jsonl.string() + ":" + std::to_string(number);
    if (j.is_discarded() || !j.is_object()) return Error{where + ": not a JSON object"};
    if (!j.contains("truth_W")) continue;  // a query without ground truth cannot be placed
    const nlohmann::json& p = j["truth_W"];
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number()) {
      return Error{where + ": truth_W must be [x, y, z], got " + p.dump()};
    }
    RelocalizationOutcome q;
    q.p_W = {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
    q.near = j.contains("near") && j["near"].is_boolean() && j["near"].get<bool>();
    q.success = j.contains("error_m") && j["error_m"].is_number() && j["error_m"].get<double>() < success_m;
    out.push_back(q);
  }
  return out;
}

RelocalizationByCell CountByCell(const DistributionResult& grid, const FloorFrame& floor, const Sim3& S_W_M,
                                 const std::vector<RelocalizationOutcome>& queries) {
  RelocalizationByCell r;
  const Sim3 S_M_W = S_W_M.Inverse();
  for (const RelocalizationOutcome& q : queries) {
    const Eigen::Vector3d p_M = S_M_W * q.p_W;
    const double x = p_M.dot(floor.e1), y = p_M.dot(floor.e2);
    r.placed.push_back({x, y, q.near, q.success});
    const GridCell* cell = CellAt(grid, x, y);
    QueryCount& c = !cell || !cell->scored ? r.unscored : cell->in_band ? r.complete : r.low;
    ++c.queries;
    c.successes += q.success;
    c.near += q.near;
    c.near_successes += q.near && q.success;
  }
  return r;
}

nlohmann::json RelocalizationByCellJson(const RelocalizationByCell& counts) {
  auto rate = [](int a, int b) { return b > 0 ? nlohmann::json(static_cast<double>(a) / b) : nlohmann::json(nullptr); };
  auto one = [&](const QueryCount& c) {
    return nlohmann::json{{"queries", c.queries},
                          {"success_rate", rate(c.successes, c.queries)},
                          {"near_queries", c.near},
                          {"success_rate_near", rate(c.near_successes, c.near)}};
  };
  return {{"complete", one(counts.complete)}, {"low", one(counts.low)}, {"unscored", one(counts.unscored)}};
}

}  // namespace tenax
