#include "tenax/vlm/map_file.h"

#include <fstream>
#include <set>
#include <sstream>

#include "tenax/common/atomic_file.h"
#include "tenax/common/byte_io.h"

namespace tenax {
namespace {

constexpr char kMagic[8] = {'T', 'N', 'X', 'M', 'A', 'P', '\0', '\0'};
constexpr size_t kHeaderBytes = 8 + 4 + 8 + 4;

void PutSim3(ByteWriter* w, const Sim3& S) {
  const Eigen::Quaterniond q = S.rotation();
  for (double v :
       {q.w(), q.x(), q.y(), q.z(), S.translation().x(), S.translation().y(), S.translation().z(), S.scale()}) {
    w->Put<double>(v);
  }
}

bool GetSim3(ByteReader* r, Sim3* S) {
  double v[8];
  for (double& x : v) {
    if (!r->Get(&x)) return false;
  }
  if (!(v[7] > 0.0)) return false;
  *S = Sim3(Eigen::Quaterniond(v[0], v[1], v[2], v[3]), Eigen::Vector3d(v[4], v[5], v[6]), v[7]);
  return true;
}

void PutSE3(ByteWriter* w, const SE3& T) { PutSim3(w, Sim3(T)); }

bool GetSE3(ByteReader* r, SE3* T) {
  Sim3 S;
  if (!GetSim3(r, &S)) return false;
  *T = S.Rigid();
  return true;
}

// Reads the payload; errors say which part is bad.
class PayloadReader {
 public:
  PayloadReader(const std::string& bytes, size_t begin, const std::string& name) : r_(bytes, begin), name_(name) {}

  Result<VisualMap> Read() {
    VisualMap m;
    PinholeCamera& c = m.camera;
    std::int32_t w = 0, h = 0;
    if (!r_.Get(&w) || !r_.Get(&h) || !r_.Get(&c.fx) || !r_.Get(&c.fy) || !r_.Get(&c.cx) || !r_.Get(&c.cy))
      return Bad("camera");
    for (double& d : c.distortion) {
      if (!r_.Get(&d)) return Bad("camera");
    }
    c.width = w, c.height = h;
    std::string why;
    if (!c.Check(&why)) return Error{name_ + ": the saved camera is invalid: " + why};
    std::int32_t words = 0;
    std::uint8_t metric = 0;
    if (!r_.Get(&m.vocabulary_checksum) || !r_.Get(&words) || !r_.Get(&metric)) return Bad("vocabulary identity");
    m.vocabulary_words = words;
    m.metric = metric != 0;
    std::uint32_t n = 0;
    if (!Count(&n, 4)) return Bad("submaps");
    std::set<int> submaps;
    for (std::uint32_t i = 0; i < n; ++i) {
      std::int32_t s = 0;
      if (!r_.Get(&s)) return Bad("submaps");
      m.submaps.push_back(s);
      submaps.insert(s);
    }
    if (!Count(&n, 4 + 4 + 8 + 64 + 4 + 1)) return Bad("keyframes");
    std::set<int> keyframe_ids;
    for (std::uint32_t i = 0; i < n; ++i) {
      VisualMapKeyframe k;
      std::int32_t id = 0, submap = 0;
      if (!r_.Get(&id) || !r_.Get(&submap) || !r_.Get(&k.t) || !GetSim3(&r_, &k.S_M_K)) return Bad("keyframe", i);
      k.id = id, k.submap = submap;
      if (!submaps.count(submap))
        return Error{Where("keyframe", i) + ": submap " + std::to_string(submap) + " is not in the map"};
      if (!keyframe_ids.insert(id).second)
        return Error{Where("keyframe", i) + ": id " + std::to_string(id) + " appears twice"};
      std::uint32_t features = 0;
      if (!Count(&features, 4 * 5 + 32 + 4)) return Bad("keyframe", i);
      k.keypoints.resize(features);
      k.point_of_feature.resize(features);
      k.descriptors.create(static_cast<int>(features), 32, CV_8U);
      for (std::uint32_t f = 0; f < features; ++f) {
        cv::KeyPoint& kp = k.keypoints[f];
        std::int32_t octave = 0, point = 0;
        if (!r_.Get(&kp.pt.x) || !r_.Get(&kp.pt.y) || !r_.Get(&kp.size) || !r_.Get(&kp.angle) || !r_.Get(&octave) ||
            !r_.GetBytes(k.descriptors.ptr(static_cast<int>(f)), 32) || !r_.Get(&point)) {
          return Bad("keyframe", i);
        }
        kp.octave = octave;
        k.point_of_feature[f] = point;
      }
      std::uint8_t has_truth = 0;
      if (!r_.Get(&has_truth)) return Bad("keyframe", i);
      if (has_truth) {
        SE3 T;
        if (!GetSE3(&r_, &T)) return Bad("keyframe", i);
        k.T_W_C_truth = T;
      }
      m.keyframes.push_back(std::move(k));
    }
    if (!Count(&n, 4 + 4 + 24)) return Bad("points");
    std::set<int> point_ids;
    for (std::uint32_t i = 0; i < n; ++i) {
      VisualMapPoint p;
      std::int32_t id = 0, submap = 0;
      if (!r_.Get(&id) || !r_.Get(&submap) || !r_.Get(&p.p_M.x()) || !r_.Get(&p.p_M.y()) || !r_.Get(&p.p_M.z())) {
        return Bad("point", i);
      }
      p.id = id, p.submap = submap;
      if (!submaps.count(submap))
        return Error{Where("point", i) + ": submap " + std::to_string(submap) + " is not in the map"};
      point_ids.insert(id);
      m.points.push_back(p);
    }
    for (size_t i = 0; i < m.keyframes.size(); ++i) {
      for (int p : m.keyframes[i].point_of_feature) {
        if (p >= 0 && !point_ids.count(p)) {
          return Error{Where("keyframe", i) + ": a feature refers to point " + std::to_string(p) +
                       ", which is not in the map"};
        }
      }
    }
    if (!Count(&n, 4 + 4 + 2 + 64 + 49 * 8)) return Bad("edges");
    for (std::uint32_t i = 0; i < n; ++i) {
      VisualMapEdge e;
      std::int32_t a = 0, b = 0;
      std::uint8_t loop = 0, off = 0;
      if (!r_.Get(&a) || !r_.Get(&b) || !r_.Get(&loop) || !r_.Get(&off) || !GetSim3(&r_, &e.S_i_j))
        return Bad("edge", i);
      for (int k = 0; k < 49; ++k) {
        if (!r_.Get(&e.information.data()[k])) return Bad("edge", i);
      }
      e.i = a, e.j = b, e.loop = loop != 0, e.switched_off = off != 0;
      if (!keyframe_ids.count(a) || !keyframe_ids.count(b)) {
        return Error{Where("edge", i) + ": keyframe " + std::to_string(keyframe_ids.count(a) ? b : a) +
                     " is not in the map"};
      }
      m.edges.push_back(e);
    }
    if (r_.remaining() != 0)
      return Error{name_ + ": " + std::to_string(r_.remaining()) + " unexpected bytes after the edges"};
    return m;
  }

 private:
  // A count whose items (at least min_item_bytes each) must fit in what is left.
  bool Count(std::uint32_t* n, size_t min_item_bytes) {
    if (!r_.Get(n)) return false;
    return static_cast<size_t>(*n) * min_item_bytes <= r_.remaining();
  }
  std::string Where(const char* what, size_t i) const { return name_ + ": " + what + " " + std::to_string(i); }
  Error Bad(const char* what) const {
    return Error{name_ + ": malformed " + std::string(what) + " at byte " + std::to_string(r_.offset())};
  }
  Error Bad(const char* what, size_t i) const {
    return Error{Where(what, i) + " is malformed (byte " + std::to_string(r_.offset()) + ")"};
  }

  ByteReader r_;
  std::string name_;
};

}  // namespace

std::string SerializeVisualMap(const VisualMap& m) {
  ByteWriter p;
  const PinholeCamera& c = m.camera;
  p.Put<std::int32_t>(c.width);
  p.Put<std::int32_t>(c.height);
  for (double v : {c.fx, c.fy, c.cx, c.cy}) p.Put<double>(v);
  for (double d : c.distortion) p.Put<double>(d);
  p.Put<std::uint32_t>(m.vocabulary_checksum);
  p.Put<std::int32_t>(m.vocabulary_words);
  p.Put<std::uint8_t>(m.metric ? 1 : 0);
  p.Put<std::uint32_t>(static_cast<std::uint32_t>(m.submaps.size()));
  for (int s : m.submaps) p.Put<std::int32_t>(s);
  p.Put<std::uint32_t>(static_cast<std::uint32_t>(m.keyframes.size()));
  for (const VisualMapKeyframe& k : m.keyframes) {
    TENAX_CHECK(k.keypoints.size() == k.point_of_feature.size() &&
                    k.descriptors.rows == static_cast<int>(k.keypoints.size()) &&
                    (k.keypoints.empty() || (k.descriptors.cols == 32 && k.descriptors.type() == CV_8U)),
                "a map keyframe needs one 32-byte descriptor and one point id per keypoint");
    p.Put<std::int32_t>(k.id);
    p.Put<std::int32_t>(k.submap);
    p.Put<double>(k.t);
    PutSim3(&p, k.S_M_K);
    p.Put<std::uint32_t>(static_cast<std::uint32_t>(k.keypoints.size()));
    for (size_t f = 0; f < k.keypoints.size(); ++f) {
      const cv::KeyPoint& kp = k.keypoints[f];
      p.Put<float>(kp.pt.x);
      p.Put<float>(kp.pt.y);
      p.Put<float>(kp.size);
      p.Put<float>(kp.angle);
      p.Put<std::int32_t>(kp.octave);
      p.PutBytes(k.descriptors.ptr(static_cast<int>(f)), 32);
      p.Put<std::int32_t>(k.point_of_feature[f]);
    }
    p.Put<std::uint8_t>(k.T_W_C_truth ? 1 : 0);
    if (k.T_W_C_truth) PutSE3(&p, *k.T_W_C_truth);
  }
  p.Put<std::uint32_t>(static_cast<std::uint32_t>(m.points.size()));
  for (const VisualMapPoint& pt : m.points) {
    p.Put<std::int32_t>(pt.id);
    p.Put<std::int32_t>(pt.submap);
    for (int a = 0; a < 3; ++a) p.Put<double>(pt.p_M[a]);
  }
  p.Put<std::uint32_t>(static_cast<std::uint32_t>(m.edges.size()));
  for (const VisualMapEdge& e : m.edges) {
    p.Put<std::int32_t>(e.i);
    p.Put<std::int32_t>(e.j);
    p.Put<std::uint8_t>(e.loop ? 1 : 0);
    p.Put<std::uint8_t>(e.switched_off ? 1 : 0);
    PutSim3(&p, e.S_i_j);
    for (int k = 0; k < 49; ++k) p.Put<double>(e.information.data()[k]);
  }
  ByteWriter out;
  out.PutBytes(kMagic, sizeof(kMagic));
  out.Put<std::uint32_t>(kMapFormatVersion);
  out.Put<std::uint64_t>(p.size());
  out.Put<std::uint32_t>(Crc32(p.bytes().data(), p.size()));
  out.bytes() += p.bytes();
  return std::move(out.bytes());
}

Result<VisualMap> DeserializeVisualMap(const std::string& bytes, const std::string& name) {
  if (bytes.size() < sizeof(kMagic) || bytes.compare(0, sizeof(kMagic), std::string(kMagic, sizeof(kMagic))) != 0) {
    return Error{name + ": not a tenax map (the file does not start with TNXMAP)"};
  }
  ByteReader header(bytes, sizeof(kMagic));
  std::uint32_t version = 0, crc = 0;
  std::uint64_t length = 0;
  if (!header.Get(&version) || !header.Get(&length) || !header.Get(&crc)) {
    return Error{name + ": truncated map (" + std::to_string(bytes.size()) + " bytes, the header alone needs " +
                 std::to_string(kHeaderBytes) + ")"};
  }
  if (version > kMapFormatVersion) {
    return Error{name + ": map format version " + std::to_string(version) + " is newer than this program's (" +
                 std::to_string(kMapFormatVersion) + "); use a newer tenax"};
  }
  if (version == 0) return Error{name + ": map format version 0 is not a valid version"};
  const size_t have = bytes.size() - kHeaderBytes;
  if (have < length) {
    return Error{name + ": truncated map (" + std::to_string(have) + " of " + std::to_string(length) +
                 " payload bytes)"};
  }
  if (have > length) return Error{name + ": " + std::to_string(have - length) + " unexpected bytes after the map"};
  if (Crc32(bytes.data() + kHeaderBytes, have) != crc) {
    return Error{name + ": checksum mismatch (the map file is corrupted)"};
  }
  return PayloadReader(bytes, kHeaderBytes, name).Read();
}

Status SaveVisualMap(const VisualMap& map, const std::filesystem::path& path) {
  return WriteFileAtomically(path, SerializeVisualMap(map));
}

Result<VisualMap> LoadVisualMap(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open the map file"};
  std::ostringstream ss;
  ss << in.rdbuf();
  return DeserializeVisualMap(ss.str(), path.string());
}

}  // namespace tenax
