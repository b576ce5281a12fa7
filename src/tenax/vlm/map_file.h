#pragma once
// map.tnx: a visual map saved in a versioned binary format with a checksum, written atomically.
//
//   if (auto s = SaveVisualMap(map, "out/map.tnx"); !s) report(s.error());
//   Result<VisualMap> m = LoadVisualMap("out/map.tnx");   // a clear error for a bad file
//
// Layout (little-endian): "TNXMAP\0\0", u32 format version, u64 payload bytes, u32 CRC-32 of the
// payload, then the payload: camera, vocabulary identity, metric flag, submaps, keyframes (pose,
// keypoints, descriptors, point per feature, optional ground truth), points, pose-graph edges.
// The file is written to a temporary file in the same folder, fsynced and renamed over the
// target, so a crash leaves either the old map or the new one. Loading checks, in order: the
// file opens, the magic, the version (a newer one is refused with both numbers), the length
// (truncated or with extra bytes), the checksum (corrupted), then every count and reference
// (a keypoint's point id that is not in the map, a keyframe in no submap).

#include <filesystem>
#include <string>

#include "tenax/common/result.h"
#include "tenax/vlm/visual_map.h"

namespace tenax {

inline constexpr std::uint32_t kMapFormatVersion = 1;

std::string SerializeVisualMap(const VisualMap& map);
// `name` (usually the path) prefixes every error.
Result<VisualMap> DeserializeVisualMap(const std::string& bytes, const std::string& name);

Status SaveVisualMap(const VisualMap& map, const std::filesystem::path& path);
Result<VisualMap> LoadVisualMap(const std::filesystem::path& path);

}  // namespace tenax
