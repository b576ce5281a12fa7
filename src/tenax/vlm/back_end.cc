#include "tenax/vlm/back_end.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <set>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <opencv2/core.hpp>

#include "tenax/vlm/plane_support.h"

namespace tenax {
namespace {

double RotationAngle(const Eigen::Quaterniond& q) { return Eigen::AngleAxisd(q.normalized()).angle(); }

}  // namespace

Matrix7d CalibratedInformation(const Eigen::Matrix<double, 6, 6>* info, double sigma_t, double sigma_rot,
                               double sigma_log_s) {
  Matrix7d out = Matrix7d::Zero();
  sigma_t = std::max(sigma_t, 1e-9);
  sigma_rot = std::max(sigma_rot, 1e-9);
  Eigen::Matrix<double, 6, 6> shaped = Eigen::Matrix<double, 6, 6>::Zero();
  bool have_shape = false;
  if (info && info->allFinite() && info->norm() > 0) {
    const Eigen::Matrix<double, 6, 6> sym = 0.5 * (*info + info->transpose());
    Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(sym);
    if (lu.isInvertible()) {
      const Eigen::Matrix<double, 6, 6> cov = lu.inverse();
      const double var_r = cov.block<3, 3>(0, 0).trace() / 3.0, var_t = cov.block<3, 3>(3, 3).trace() / 3.0;
      if (var_r > 0 && var_t > 0) {
        // D Ω D with D = diag(√var_r / σ_r, √var_t / σ_t): the covariance's blocks get the
        // wanted mean variances, its correlations stay.
        Eigen::Matrix<double, 6, 1> d;
        d << Eigen::Vector3d::Constant(std::sqrt(var_r) / sigma_rot),
            Eigen::Vector3d::Constant(std::sqrt(var_t) / sigma_t);
        shaped = d.asDiagonal() * sym * d.asDiagonal();
        have_shape = Eigen::LLT<Eigen::Matrix<double, 6, 6>>(shaped).info() == Eigen::Success;
      }
    }
  }
  if (!have_shape) {
    shaped.setZero();
    shaped.diagonal() << Eigen::Vector3d::Constant(1.0 / (sigma_rot * sigma_rot)),
        Eigen::Vector3d::Constant(1.0 / (sigma_t * sigma_t));
  }
  // Reorder (rotation, translation) -> (translation, rotation).
  out.block<3, 3>(0, 0) = shaped.block<3, 3>(3, 3);
  out.block<3, 3>(3, 3) = shaped.block<3, 3>(0, 0);
  out.block<3, 3>(0, 3) = shaped.block<3, 3>(3, 0);
  out.block<3, 3>(3, 0) = shaped.block<3, 3>(0, 3);
  out(6, 6) = 1.0 / std::max(sigma_log_s * sigma_log_s, 1e-12);
  return out;
}

BackEnd::BackEnd(BackEndOptions options, std::optional<PinholeCamera> camera)
    : o_(std::move(options)), camera_(std::move(camera)) {
  if (o_.asynchronous) worker_ = std::thread([this] { Run(); });
}

BackEnd::~BackEnd() {
  if (worker_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      stop_ = true;
    }
    queue_cv_.notify_all();
    worker_.join();
  }
}

void BackEnd::AddKeyframe(BackEndKeyframe keyframe) {
  if (!o_.asynchronous) {
    Process(keyframe);
    return;
  }
  {
    // Not bounded: a keyframe cannot be dropped and a full queue must not stall tracking; keyframes
    // come a few per second and take milliseconds, and the deepest the queue got is reported.
    std::lock_guard<std::mutex> lock(queue_mutex_);
    queue_.push_back(std::move(keyframe));
    max_queue_ = std::max(max_queue_, static_cast<int>(queue_.size()));
  }
  queue_cv_.notify_one();
}

void BackEnd::WaitIdle() {
  if (!o_.asynchronous) return;
  std::unique_lock<std::mutex> lock(queue_mutex_);
  idle_cv_.wait(lock, [this] { return queue_.empty() && !busy_; });
}

void BackEnd::Finish() {
  WaitIdle();
  // The worker is idle and the caller is the only one adding keyframes.
  std::lock_guard<std::mutex> lock(mutex_);
  const std::map<int, int> waiting = std::move(waiting_);
  waiting_.clear();
  for (const auto& [submap, gauge] : waiting) {
    if (Find(submap) == submap) Optimise(submap, gauge, vertices_.count(gauge) ? vertices_.at(gauge).t : 0.0);
  }
}

void BackEnd::AddLateLoops(const std::vector<std::pair<int, std::vector<Constraint>>>& loops_by_keyframe, double t) {
  WaitIdle();
  std::lock_guard<std::mutex> lock(mutex_);
  BackEndKeyframe last;
  for (const auto& [id, loops] : loops_by_keyframe) {
    auto v = vertices_.find(id);
    auto f = features_.find(id);
    if (v == vertices_.end() || f == features_.end()) continue;
    // The keyframe as AddLoop and the merge decision see it (its features for the local-map test).
    BackEndKeyframe k;
    k.id = id;
    k.segment = v->second.segment;
    k.t = t;
    k.median_depth = v->second.median_depth;
    k.metric = v->second.metric;
    k.keypoints = f->second.keypoints;
    k.descriptors = f->second.descriptors;
    k.point_of_feature = f->second.point_of_feature;
    for (const auto& pair : AddLoops(k, loops)) DecideMerge(pair, k, true);
    last = std::move(k);
  }
  if (last.id < 0) return;
  std::vector<std::pair<int, int>> held;
  for (const auto& [pair, hold] : holds_) {
    if (hold.since >= 0) held.push_back(pair);
  }
  // The best-supported first: a submap held against two others merges where the most keyframes
  // agree, since that merge leaves the other pair's alignments stale. In pair order, a gen7
  // replay's last submap merged into submap 0 on 4 keyframes' loops, all on the floor, instead of
  // into submap 1 on 11 with 13 points off it, and the map ended 1.9 m wrong (docs/BENCHMARKS.md,
  // back-end, session 33).
  std::map<std::pair<int, int>, int> support;
  for (const auto& pair : held) {
    const auto it = pending_.find(pair);
    if (it != pending_.end()) support[pair] = Lead(it->second, MergeTolerance(pair.first, last)).sources;
  }
  std::stable_sort(held.begin(), held.end(), [&](const auto& a, const auto& b) { return support[a] > support[b]; });
  for (const auto& pair : held) {
    if (pending_.count(pair)) DecideMerge(pair, last, false, true);
  }
  // Loops within a submap found here wait for no later optimisation.
  const std::map<int, int> waiting = std::move(waiting_);
  waiting_.clear();
  for (const auto& [submap, gauge] : waiting) {
    if (Find(submap) == submap) Optimise(submap, gauge, t);
  }
}

void BackEnd::Run() {
  while (true) {
    BackEndKeyframe k;
    {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      queue_cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping
      k = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
    }
    Process(k);
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      busy_ = false;
    }
    idle_cv_.notify_all();
  }
}

int BackEnd::Find(int submap) const {
  while (parent_[submap] != submap) submap = parent_[submap];
  return submap;
}

void BackEnd::Emit(double t, const std::string& type, nlohmann::json fields) {
  std::lock_guard<std::mutex> lock(events_mutex_);
  events_.push_back({t, type, std::move(fields)});
}

double BackEnd::Extent(int submap) const {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& [id, v] : vertices_) {
    if (Find(v.submap) != submap) continue;
    const Eigen::Vector3d c = v.S_K_M.Inverse().translation();
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  return hi.x() >= lo.x() ? (hi - lo).norm() : 0.0;
}

void BackEnd::Process(const BackEndKeyframe& k) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.keyframes;
  Vertex v;
  v.segment = k.segment;
  v.tracking_run = k.tracking_run;
  v.t = k.t;
  v.metric = k.metric;
  v.median_depth = k.median_depth;
  auto seg = submap_of_segment_.find(k.segment);
  const bool chained = seg != submap_of_segment_.end() && k.previous >= 0 && vertices_.count(k.previous);
  if (seg == submap_of_segment_.end()) {
    if (!submap_of_segment_.empty()) DiscardIfYoung(submap_of_segment_.rbegin()->first, k.t);
    // A new front-end map: a new submap, in the segment's own frame, at once.
    const int id = static_cast<int>(parent_.size());
    parent_.push_back(id);
    submap_of_segment_[k.segment] = id;
    v.submap = id;
    v.S_K_M = Sim3(k.T_C_W);
    ++stats_.submaps_created;
    Emit(k.t, "submap_created", {{"submap", id}, {"segment", k.segment}, {"keyframe", k.id}});
  } else {
    v.submap = Find(seg->second);
    // The front-end's relative pose from the previous keyframe, chained onto that keyframe's
    // vertex (which the graph may have moved): the submap's frame need not be the segment's.
    const Sim3 S_K_prev(k.T_C_W * k.T_Cprev_W.Inverse());
    v.S_K_M = chained ? S_K_prev * vertices_.at(k.previous).S_K_M : Sim3(k.T_C_W);
  }
  vertices_[k.id] = v;
  auto [span, first_of_segment] = segment_keyframes_.emplace(k.segment, std::make_pair(k.id, k.id));
  if (!first_of_segment) span->second.second = k.id;
  if (k.blind_after_segment >= 0) blind_after_[k.segment] = k.blind_after_segment;
  features_[k.id] = {k.keypoints, k.descriptors, k.point_of_feature};
  for (const auto& [id, p_C] : k.points) {
    if (!points_.count(id)) points_[id] = {k.id, p_C, -1};
  }
  stats_.points = static_cast<int>(points_.size());
  if (chained) {
    // Oriented as the constraints are (i = the older keyframe, measured T_Cprev_Ccur), so that the
    // sequential constraint's information applies as it is.
    const SE3 T_prev_K = k.T_Cprev_W * k.T_C_W.Inverse();
    const Constraint* seq = nullptr;
    for (const Constraint& c : k.constraints) {
      if (c.kind == ConstraintKind::kSequential && c.verified && c.to == k.previous) seq = &c;
    }
    const double length = T_prev_K.translation().norm(), angle = RotationAngle(T_prev_K.rotation());
    const double sigma_t = std::max(o_.sequential_translation * length, 1e-4 * k.median_depth);
    const double sigma_r = o_.sequential_rotation * angle + o_.sequential_rotation_floor_deg * M_PI / 180.0;
    Edge e;
    e.edge.i = k.previous;
    e.edge.j = k.id;
    e.edge.S_i_j = Sim3(T_prev_K);
    e.edge.information = CalibratedInformation(seq && o_.front_end_shape ? &seq->information : nullptr, sigma_t,
                                               sigma_r, o_.sequential_log_scale);
    e.edge.kind = PoseGraphEdge::kSequential;
    edges_.push_back(e);
  }
  // The pairs this keyframe brought candidates to, then the held merges (which go ahead once
  // their hold is over, whether or not this keyframe brought candidates).
  const std::set<std::pair<int, int>> fresh = AddLoops(k, k.constraints);
  std::vector<std::pair<int, int>> pairs(fresh.begin(), fresh.end());
  for (const auto& [pair, hold] : holds_) {
    if (hold.since >= 0 && !fresh.count(pair)) pairs.push_back(pair);
  }
  for (const auto& pair : pairs) {
    if (pending_.count(pair)) DecideMerge(pair, k, fresh.count(pair) > 0);
  }
}

std::set<std::pair<int, int>> BackEnd::AddLoops(const BackEndKeyframe& k, const std::vector<Constraint>& constraints) {
  touched_.clear();
  for (const Constraint& c : constraints) {
    if (c.kind == ConstraintKind::kLoop && c.verified) AddLoop(k, c);
  }
  std::set<std::pair<int, int>> fresh = std::move(touched_);
  touched_.clear();
  return fresh;
}

void BackEnd::AddLoop(const BackEndKeyframe& k, const Constraint& c) {
  ++stats_.loops_received;
  if (!vertices_.count(c.to) || !vertices_.count(c.from)) return;
  // The scale ratio: measured, or 1 between two metric maps, or unknown.
  const bool both_metric = vertices_.at(c.to).metric && vertices_.at(c.from).metric;
  const bool scale_known = c.scale_known || both_metric;
  const bool measured = c.scale_known && !(both_metric && o_.metric_loops_unit_scale);
  const double log_scale_sigma = measured ? o_.loop_log_scale : both_metric ? o_.metric_log_scale : 1.0;
  PoseGraphEdge e;
  e.i = c.to;
  e.j = c.from;
  e.S_i_j = Sim3(c.T_to_from.rotation(), c.T_to_from.translation(), measured ? c.scale : 1.0);
  e.information =
      CalibratedInformation(o_.front_end_shape ? &c.information : nullptr, o_.loop_translation * k.median_depth,
                            o_.loop_rotation_deg * M_PI / 180.0, log_scale_sigma);
  e.kind = PoseGraphEdge::kLoop;
  const int a = Find(vertices_.at(c.to).submap), b = Find(vertices_.at(c.from).submap);
  Edge loop{e, false, c.inlier_points};
  if (a == b) {
    edges_.push_back(loop);
    FusePoints(loop);
    ++stats_.loops_in_graph;
    // How far the loop is from what the graph holds now (translation in the older keyframe's frame,
    // as a fraction of this keyframe's median scene depth), and how many of its points leave
    // their dominant plane: for diagnosis of loops the switches keep or turn off.
    const Sim3 S_i_j_now = vertices_.at(c.to).S_K_M * vertices_.at(c.from).S_K_M.Inverse();
    const Sim3 d = e.S_i_j.Inverse() * S_i_j_now;
    Emit(k.t, "loop_accepted",
         {{"from", c.from},
          {"to", c.to},
          {"submap", a},
          {"inliers", c.inliers},
          {"off_plane_points", OffPlanePoints(loop)},
          {"disagreement_depths", (S_i_j_now.translation() - e.S_i_j.translation()).norm() / k.median_depth},
          {"disagreement_deg", RotationAngle(d.rotation()) * 180.0 / M_PI}});
    auto last = last_optimised_.find(a);
    if (last == last_optimised_.end() || k.id - last->second >= o_.loop_optimise_every) {
      Optimise(a, k.id, k.t);
    } else {
      waiting_[a] = k.id;
    }
    return;
  }
  // Between two submaps: a merge candidate. Its alignment of B (the other submap) into the root
  // (the older one): S_root_other from the two vertices and the measured S_to_from.
  if (!scale_known) {
    Emit(k.t, "merge_rejected", {{"from", c.from}, {"to", c.to}, {"reason", "scale ratio unknown"}});
    return;
  }
  ++stats_.merge_candidates;
  const Sim3 S_a_b = vertices_.at(c.to).S_K_M.Inverse() * e.S_i_j * vertices_.at(c.from).S_K_M;
  const int root = std::min(a, b), other = std::max(a, b);
  const Sim3 S_root_other = root == a ? S_a_b : S_a_b.Inverse();
  // Two metric submaps are in the same units: an alignment that rescales one by much is wrong (a
  // young submap's floor scale not settled yet, or a wrong loop); a later loop can merge them.
  if (both_metric && std::abs(std::log(S_root_other.scale())) > o_.merge_metric_log_scale) {
    Emit(k.t, "merge_rejected",
         {{"from", c.from},
          {"to", c.to},
          {"scale", S_root_other.scale()},
          {"reason", "rescales one metric submap to the other"}});
    return;
  }
  if (auto jump = BlindGapJump(root, other, S_root_other)) {
    ++stats_.merges_rejected_blind_jump;
    (*jump)["from"] = c.from;
    (*jump)["to"] = c.to;
    (*jump)["reason"] = "jumps across a blind gap";
    Emit(k.t, "merge_rejected", std::move(*jump));
    return;
  }
  auto& list = pending_[{root, other}];
  const auto [local_inliers, local_off_plane] = LocalMapSupport(k, c);
  list.push_back(
      {S_root_other, {loop}, std::max(OffPlanePoints(loop), local_off_plane), local_inliers, local_off_plane});
  touched_.insert({root, other});  // decided once this keyframe's loops are all in (Process)
}

std::optional<nlohmann::json> BackEnd::BlindGapJump(int root, int other, const Sim3& S_root_other) const {
  if (o_.blind_gap_speed_factor <= 0.0) return std::nullopt;
  for (const auto& [segment, lost] : blind_after_) {
    const auto after = segment_keyframes_.find(segment), before = segment_keyframes_.find(lost);
    if (after == segment_keyframes_.end() || before == segment_keyframes_.end()) continue;
    const auto first = vertices_.find(after->second.first), last = vertices_.find(before->second.second);
    if (first == vertices_.end() || last == vertices_.end()) continue;  // discarded
    const int first_side = Find(first->second.submap), last_side = Find(last->second.submap);
    if (std::minmax(first_side, last_side) != std::minmax(root, other) || first_side == last_side) continue;
    // Both camera centres in the root's frame and units.
    const auto centre = [&](const Vertex& v, int side) -> Eigen::Vector3d {
      const Eigen::Vector3d c_M = v.S_K_M.Inverse().translation();
      return side == root ? c_M : S_root_other * c_M;
    };
    const double to_root = last_side == root ? 1.0 : S_root_other.scale();  // the lost side's units
    const double jump = (centre(first->second, first_side) - centre(last->second, last_side)).norm();
    const double gap_s = first->second.t - last->second.t;
    const double speed = FastestSpeed(last_side) * to_root;
    const double bound =
        o_.blind_gap_speed_factor * speed * gap_s + o_.blind_gap_slack_depths * last->second.median_depth * to_root;
    if (jump <= bound) continue;
    return nlohmann::json{{"jump", jump},   {"gap_s", gap_s},       {"fastest_speed", speed},
                          {"bound", bound}, {"lost_segment", lost}, {"segment", segment}};
  }
  return std::nullopt;
}

double BackEnd::FastestSpeed(int submap) const {
  // Each tracking run's keyframes in time order (ids grow with time); a span of at least a second
  // keeps a pose's noise from posing as speed. A span across a relocalisation within a segment
  // would take a kidnap found again in the lost map for speed: it bounded a blind gap at 0.95 m/s
  // (the robot drives at 0.3) and let a merge jump 2.7 m (docs/BENCHMARKS.md, session 32).
  std::map<std::pair<int, int>, std::vector<std::pair<double, Eigen::Vector3d>>> by_run;
  for (const auto& [id, v] : vertices_) {
    if (Find(v.submap) == submap)
      by_run[{v.segment, v.tracking_run}].emplace_back(v.t, v.S_K_M.Inverse().translation());
  }
  double fastest = 0.0;
  for (const auto& [run, path] : by_run) {
    size_t j = 0;
    for (size_t i = 0; i < path.size(); ++i) {
      j = std::max(j, i);
      while (j < path.size() && path[j].first - path[i].first < 1.0) ++j;
      if (j == path.size()) break;
      fastest = std::max(fastest, (path[j].second - path[i].second).norm() / (path[j].first - path[i].first));
    }
  }
  return fastest;
}

double BackEnd::MergeTolerance(int root, const BackEndKeyframe& k) const {
  return std::max(o_.merge_translation * Extent(root), 1e-3 * k.median_depth);
}

bool BackEnd::Agree(const Sim3& a, const Sim3& b, double tolerance) const {
  const Sim3 d = a.Inverse() * b;
  return RotationAngle(d.rotation()) * 180.0 / M_PI < o_.merge_rotation_deg &&
         (a.translation() - b.translation()).norm() < tolerance && std::abs(std::log(d.scale())) < o_.merge_log_scale;
}

BackEnd::MergeLead BackEnd::Lead(const std::vector<PendingMerge>& list, double tolerance) const {
  // Candidates whose alignments agree, directly or through others, form one group (single
  // linkage): the right alignments of one place drift a little as the robot drives on (each
  // submap's own drift between the keyframes they join), while a periodic texture's wrong one
  // sits a whole period away. The group supported by the most keyframes leads (ties: the earlier).
  std::vector<size_t> group(list.size());
  std::iota(group.begin(), group.end(), 0);
  const auto root_of = [&](size_t a) {
    while (group[a] != a) a = group[a] = group[group[a]];
    return a;
  };
  std::vector<int> agreeing(list.size(), 0);  // per candidate: the others that agree with it directly
  for (size_t a = 0; a < list.size(); ++a) {
    for (size_t b = a + 1; b < list.size(); ++b) {
      if (!Agree(list[a].S_A_B, list[b].S_A_B, tolerance)) continue;
      ++agreeing[a], ++agreeing[b];
      group[std::max(root_of(a), root_of(b))] = std::min(root_of(a), root_of(b));
    }
  }
  std::map<size_t, std::set<int>> sources;  // group -> its supporting keyframes
  for (size_t a = 0; a < list.size(); ++a) {
    for (const Edge& x : list[a].loops) sources[root_of(a)].insert(x.edge.j);
  }
  size_t best = root_of(0);
  for (const auto& [g, s] : sources) {
    if (s.size() > sources[best].size()) best = g;
  }
  MergeLead lead;
  lead.group = best;
  // The group's alignment: that of its member most of the group agrees with directly (whoever
  // agrees with a member directly is in its group).
  size_t centre = best;
  for (size_t a = 0; a < list.size(); ++a) {
    if (root_of(a) != best) continue;
    if (agreeing[a] > agreeing[centre]) centre = a;
    lead.loops.insert(lead.loops.end(), list[a].loops.begin(), list[a].loops.end());
    // One loop's matches must leave the plane (points off the floor accumulated over many loops
    // of one wrong place would be its outliers).
    lead.off_plane = std::max(lead.off_plane, list[a].off_plane);
  }
  lead.S_A_B = list[centre].S_A_B;
  for (const auto& [g, s] : sources) {
    if (g != best) lead.rival_sources = std::max(lead.rival_sources, static_cast<int>(s.size()));
  }
  const std::set<int>& own = sources[best];
  lead.sources = static_cast<int>(own.size());
  // Sources of one submap this many keyframes apart (ids grow with time) saw the place on two
  // visits. Ids of two submaps are not a visit apart: loops found at the end of a run
  // (AddLateLoops) come from either side of the pair, and so, live, do those of a later segment
  // merged into the older submap meanwhile (on the replays measured, no live decision changed).
  std::map<int, std::pair<int, int>> side_ids;  // source's submap -> its first and last source
  for (int j : own) {
    const auto v = vertices_.find(j);
    const int side = v == vertices_.end() ? -1 : Find(v->second.submap);
    auto [range, fresh] = side_ids.emplace(side, std::make_pair(j, j));
    if (!fresh) range->second.second = j;  // own is ascending
  }
  for (const auto& [side, range] : side_ids) {
    lead.sources_span = std::max(lead.sources_span, range.second - range.first);
  }
  return lead;
}

void BackEnd::DecideMerge(std::pair<int, int> pair, const BackEndKeyframe& k, bool fresh, bool hold_over) {
  auto it = pending_.find(pair);
  if (it == pending_.end() || it->second.empty()) return;
  const auto [root, other] = pair;
  const double tol = MergeTolerance(root, k);
  const MergeLead lead = Lead(it->second, tol);
  const bool confirmed = lead.sources >= o_.merge_confirmations;
  const bool ready =
      confirmed && (lead.off_plane >= o_.merge_min_off_plane_points || lead.sources_span >= o_.merge_revisit_keyframes);
  MergeHold& hold = holds_[pair];
  if (fresh) {
    Emit(k.t, "merge_candidate",
         {{"from", k.id},
          {"to", it->second.back().loops.front().edge.i},
          {"submaps", {root, other}},
          {"pending", it->second.size()},
          {"leader_sources", lead.sources},
          {"rival_sources", lead.rival_sources},
          {"off_plane_points", lead.off_plane},
          {"local_map_inliers", it->second.back().local_inliers},
          {"local_map_off_plane", it->second.back().local_off_plane},
          {"sources_span", lead.sources_span},
          {"ready", ready},
          {"held_since", hold.since},
          {"tolerance", tol}});
    if (confirmed && !ready) ++stats_.merges_waiting_off_plane;
    if (!confirmed && it->second.size() > 1) ++stats_.merge_disagreements;
  }
  if (!ready) {
    hold.since = -1;
    return;
  }
  if (hold.since < 0 || hold.group != lead.group) {
    hold = {k.id, lead.group, {}};  // a new leader: its hold begins
    for (const Edge& x : lead.loops) hold.supporters.insert(x.edge.j);
  }
  if (!hold_over && k.id - hold.since < o_.merge_hold_keyframes) return;
  if (lead.rival_sources >= o_.merge_rival_ratio * lead.sources && lead.rival_sources > 0) {
    if (fresh) ++stats_.merges_held_by_rival;
    return;
  }
  if (o_.merge_hold_keyframes > 0 && o_.merge_hold_confirmations > 0) {
    // The leader's supporting keyframes since its hold began: live, keyframes made since; at the
    // end of a run (AddLateLoops) also older ones of either submap, whose loops were only found
    // then (a two_rooms walk's two submaps, rightly aligned by 3 keyframes' loops, stayed apart
    // when 2 more were found from the other side: their ids are older than the hold's).
    std::set<int> since;
    for (const Edge& x : lead.loops) {
      if (!hold.supporters.count(x.edge.j)) since.insert(x.edge.j);
    }
    if (static_cast<int>(since.size()) < o_.merge_hold_confirmations) {
      if (fresh) ++stats_.merges_held_unconfirmed;
      return;
    }
  }
  holds_.erase(pair);
  Merge(root, other, lead.S_A_B, lead.loops, k.id, k.t);
}

void BackEnd::Merge(int root, int other, const Sim3& S_root_other, const std::vector<Edge>& loops, int gauge,
                    double t) {
  // Re-express the other submap's keyframes in the root's frame: S_K_root = S_K_other · S_other_root.
  const Sim3 S_other_root = S_root_other.Inverse();
  int moved = 0;
  for (auto& [id, v] : vertices_) {
    if (Find(v.submap) != other) continue;
    v.S_K_M = v.S_K_M * S_other_root;
    ++moved;
  }
  parent_[other] = root;
  const int fused_before = stats_.points_fused;
  for (const Edge& e : loops) {
    edges_.push_back(e);
    FusePoints(e);
    ++stats_.loops_in_graph;
  }
  // Alignments pending against the absorbed submap are stale (its frame changed).
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->first.first == other || it->first.second == other || it->first == std::make_pair(root, other)) {
      holds_.erase(it->first);
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
  ++stats_.submaps_merged;
  // The frame change (points of the absorbed submap's frame into the root's): whoever holds a
  // pose in the absorbed frame (the live pose) re-expresses it with this, and it does not jump.
  const Eigen::Vector3d t_ro = S_root_other.translation();
  const Eigen::Quaterniond q_ro = S_root_other.rotation();
  Emit(t, "submaps_merged",
       {{"into", root},
        {"from", other},
        {"keyframes_moved", moved},
        {"loops", static_cast<int>(loops.size())},
        {"scale", S_root_other.scale()},
        {"S_into_from", {t_ro.x(), t_ro.y(), t_ro.z(), q_ro.x(), q_ro.y(), q_ro.z(), q_ro.w()}},
        {"points_fused", stats_.points_fused - fused_before}});
  Optimise(root, gauge, t);
}

void BackEnd::DiscardIfYoung(int segment, double t) {
  if (o_.min_submap_keyframes <= 0) return;
  const int submap = submap_of_segment_.at(segment);
  // Kept when it merged into another submap or another merged into it.
  if (Find(submap) != submap) return;
  for (size_t s = 0; s < parent_.size(); ++s) {
    if (static_cast<int>(s) != submap && Find(static_cast<int>(s)) == submap) return;
  }
  std::set<int> gone;
  for (const auto& [id, v] : vertices_) {
    if (v.submap == submap) gone.insert(id);
  }
  if (static_cast<int>(gone.size()) >= o_.min_submap_keyframes) return;
  for (int id : gone) {
    vertices_.erase(id);
    features_.erase(id);
  }
  edges_.erase(std::remove_if(edges_.begin(), edges_.end(),
                              [&](const Edge& e) { return gone.count(e.edge.i) || gone.count(e.edge.j); }),
               edges_.end());
  std::set<int> gone_points;
  for (auto it = points_.begin(); it != points_.end();) {
    if (gone.count(it->second.anchor)) {
      gone_points.insert(it->first);
      it = points_.erase(it);
    } else {
      ++it;
    }
  }
  for (auto& [id, p] : points_) {
    if (gone_points.count(p.fused_into)) p.fused_into = -1;
  }
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->first.first == submap || it->first.second == submap) {
      holds_.erase(it->first);
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
  last_optimised_.erase(submap);
  waiting_.erase(submap);
  stats_.points = static_cast<int>(points_.size());
  stats_.loops_in_graph = 0;
  for (const Edge& e : edges_) stats_.loops_in_graph += e.edge.kind == PoseGraphEdge::kLoop;
  ++stats_.submaps_discarded;
  stats_.keyframes_discarded += static_cast<int>(gone.size());
  Emit(t, "submap_discarded",
       {{"submap", submap},
        {"segment", segment},
        {"keyframes", static_cast<int>(gone.size())},
        {"reason", "lost with " + std::to_string(gone.size()) + " keyframes (< " +
                       std::to_string(o_.min_submap_keyframes) + ")"}});
}

int BackEnd::Resolve(int point) const {
  auto it = points_.find(point);
  while (it != points_.end() && it->second.fused_into >= 0) {
    point = it->second.fused_into;
    it = points_.find(point);
  }
  return point;
}

int BackEnd::OffPlanePoints(const Edge& loop) const {
  std::vector<Eigen::Vector3d> p_K;
  std::vector<double> depths;
  const Sim3& S_K_M = vertices_.at(loop.edge.i).S_K_M;
  for (const auto& pair : loop.point_pairs) {
    auto it = points_.find(Resolve(pair.second));
    if (it == points_.end() || !vertices_.count(it->second.anchor)) continue;
    p_K.push_back(S_K_M * (vertices_.at(it->second.anchor).S_K_M.Inverse() * it->second.p_K));
    depths.push_back(p_K.back().z());
  }
  if (p_K.size() < 4) return 0;
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  return PointsInFrontOfDominantPlane(p_K, Eigen::Vector3d::Zero(), o_.merge_plane_band * depths[depths.size() / 2]);
}

std::pair<int, int> BackEnd::LocalMapSupport(const BackEndKeyframe& k, const Constraint& c) const {
  if (!camera_ || o_.merge_local_map_keyframes <= 0) return {-1, 0};
  const Vertex& to = vertices_.at(c.to);
  const int submap = Find(to.submap);
  // The local map as one view from c.to: each point once (fused ones resolved), in c.to's camera
  // frame, with the descriptor of the first keyframe of the window that sees it. The vertices'
  // relative Sim(3)s keep each keyframe's own units, so the points are in c.to's units, as the
  // loop's pose is.
  KeyframeView local;
  local.id = c.to;
  local.segment = to.segment;
  std::vector<cv::Mat> rows;
  std::set<int> seen;
  const int w = o_.merge_local_map_keyframes;
  for (auto v = vertices_.lower_bound(c.to - w); v != vertices_.end() && v->first <= c.to + w; ++v) {
    auto f = features_.find(v->first);
    if (Find(v->second.submap) != submap || f == features_.end()) continue;
    for (size_t i = 0; i < f->second.point_of_feature.size(); ++i) {
      if (f->second.point_of_feature[i] < 0) continue;
      const int id = Resolve(f->second.point_of_feature[i]);
      auto p = points_.find(id);
      if (p == points_.end() || !seen.insert(id).second) continue;
      auto anchor = vertices_.find(p->second.anchor);
      if (anchor == vertices_.end() || Find(anchor->second.submap) != submap) continue;
      local.p_C.push_back(to.S_K_M * (anchor->second.S_K_M.Inverse() * p->second.p_K));
      local.point_of_feature.push_back(id);
      rows.push_back(f->second.descriptors.row(static_cast<int>(i)));
    }
  }
  if (rows.empty()) return {0, 0};
  cv::vconcat(rows, local.descriptors);
  local.keypoints.resize(rows.size());
  // The new keyframe as the constraint builder sees it. Its points' positions only feed the scale
  // ratio, which is not used here: left at zero (the builder then measures none).
  KeyframeView cur;
  cur.id = k.id;
  cur.segment = k.segment;
  cur.keypoints = k.keypoints;
  cur.descriptors = k.descriptors;
  cur.point_of_feature = k.point_of_feature;
  cur.p_C.assign(std::max(cur.keypoints.size(), cur.point_of_feature.size()), Eigen::Vector3d::Zero());
  const Constraint v = BuildConstraintFromSeed(*camera_, cur, local, c.T_to_from.Inverse(), o_.local_map_matching);
  if (!v.verified) return {0, 0};
  std::vector<Eigen::Vector3d> inliers;
  std::vector<double> depths;
  for (const auto& [fc, fr] : v.inlier_features) {
    inliers.push_back(local.p_C[fr]);
    depths.push_back(inliers.back().z());
  }
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  return {v.inliers, PointsInFrontOfDominantPlane(inliers, Eigen::Vector3d::Zero(),
                                                  o_.merge_plane_band * depths[depths.size() / 2])};
}

void BackEnd::FusePoints(const Edge& loop) {
  const Vertex& from = vertices_.at(loop.edge.j);
  const Vertex& to = vertices_.at(loop.edge.i);
  if (from.segment == to.segment) return;  // one map: its points are already one
  for (const auto& [p_from, p_to] : loop.point_pairs) {
    const int a = Resolve(p_from), b = Resolve(p_to);
    if (a == b || !points_.count(a) || !points_.count(b)) continue;
    // The newer point (made later, larger id) becomes an alias of the older.
    points_.at(std::max(a, b)).fused_into = std::min(a, b);
    ++stats_.points_fused;
  }
}

void BackEnd::Optimise(int submap, int gauge, double t) {
  const auto t0 = std::chrono::steady_clock::now();
  last_optimised_[submap] = gauge;
  waiting_.erase(submap);
  PoseGraph g;
  for (const auto& [id, v] : vertices_) {
    if (Find(v.submap) == submap) g.AddVertex(id, v.S_K_M, id == gauge);
  }
  std::vector<int> graph_edge(edges_.size(), -1);
  for (size_t k = 0; k < edges_.size(); ++k) {
    const PoseGraphEdge& e = edges_[k].edge;
    if (g.has_vertex(e.i) && g.has_vertex(e.j)) graph_edge[k] = g.AddEdge(e);
  }
  g.Optimize(o_.graph);
  for (auto& [id, v] : vertices_) {
    if (g.has_vertex(id)) v.S_K_M = g.vertex(id);
  }
  stats_.loops_switched_off = 0;
  for (size_t k = 0; k < edges_.size(); ++k) {
    Edge& e = edges_[k];
    if (e.edge.kind != PoseGraphEdge::kLoop) continue;
    if (graph_edge[k] >= 0 && o_.graph.loops == LoopRobustness::kSwitchable) {
      const bool off = g.switch_value(graph_edge[k]) < 0.5;
      if (off && !e.switched_off) {
        Emit(t, "loop_switched_off", {{"from", e.edge.j}, {"to", e.edge.i}, {"switch", g.switch_value(graph_edge[k])}});
      }
      e.switched_off = off;
    }
    stats_.loops_switched_off += e.switched_off;
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++stats_.optimisations;
  stats_.optimise_ms_total += ms;
  stats_.optimise_ms_max = std::max(stats_.optimise_ms_max, ms);
}

std::map<int, BackEndKeyframeState> BackEnd::keyframes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<int, BackEndKeyframeState> out;
  for (const auto& [id, v] : vertices_) out[id] = {v.segment, Find(v.submap), v.t, v.S_K_M.Inverse()};
  return out;
}

BackEndStats BackEnd::stats() const {
  BackEndStats out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    out = stats_;
  }
  std::lock_guard<std::mutex> lock(queue_mutex_);
  out.max_queue = max_queue_;
  return out;
}

std::vector<BackEndEvent> BackEnd::TakeEvents() {
  std::lock_guard<std::mutex> lock(events_mutex_);
  std::vector<BackEndEvent> out;
  out.swap(events_);
  return out;
}

std::vector<BackEnd::MapPointState> BackEnd::points() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<MapPointState> out;
  for (const auto& [id, p] : points_) {
    if (p.fused_into >= 0) continue;
    const Vertex& v = vertices_.at(p.anchor);
    out.push_back({Find(v.submap), v.S_K_M.Inverse() * p.p_K});
  }
  return out;
}

std::vector<BackEnd::LoopEdge> BackEnd::loop_edges() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<LoopEdge> out;
  for (const Edge& e : edges_) {
    if (e.edge.kind == PoseGraphEdge::kLoop) out.push_back({e.edge.j, e.edge.i, e.switched_off});
  }
  return out;
}

VisualMap BackEnd::ExportMap() const {
  std::lock_guard<std::mutex> lock(mutex_);
  VisualMap m;
  m.metric = !vertices_.empty();
  for (const auto& [id, v] : vertices_) {
    m.metric = m.metric && v.metric;
    const int submap = Find(v.submap);
    if (std::find(m.submaps.begin(), m.submaps.end(), submap) == m.submaps.end()) m.submaps.push_back(submap);
  }
  std::sort(m.submaps.begin(), m.submaps.end());
  for (const auto& [id, p] : points_) {
    if (p.fused_into >= 0) continue;
    const Vertex& v = vertices_.at(p.anchor);
    m.points.push_back({id, Find(v.submap), v.S_K_M.Inverse() * p.p_K});
  }
  for (const auto& [id, v] : vertices_) {
    VisualMapKeyframe k;
    k.id = id;
    k.submap = Find(v.submap);
    k.t = v.t;
    k.S_M_K = v.S_K_M.Inverse();
    if (auto f = features_.find(id); f != features_.end()) {
      k.keypoints = f->second.keypoints;
      k.descriptors = f->second.descriptors.clone();
      for (int p : f->second.point_of_feature)
        k.point_of_feature.push_back(p >= 0 && points_.count(p) ? Resolve(p) : -1);
    }
    if (k.descriptors.empty()) k.descriptors.create(0, 32, CV_8U);
    m.keyframes.push_back(std::move(k));
  }
  for (const Edge& e : edges_) {
    m.edges.push_back(
        {e.edge.i, e.edge.j, e.edge.kind == PoseGraphEdge::kLoop, e.switched_off, e.edge.S_i_j, e.edge.information});
  }
  return m;
}

std::vector<int> BackEnd::submaps() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<int> out;
  for (const auto& [id, v] : vertices_) {
    const int s = Find(v.submap);
    if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace tenax
