// External VO import (rovar/vo/vo_import.hpp): TUM trajectory -> planar VoSamples.

#include "rovar/vo/vo_import.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "io/csv.hpp"
#include "rovar/error.hpp"
#include "rovar/vo/camera.hpp"

namespace rovar::vo {
namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

}  // namespace

VoConvention ParseVoConvention(const std::string& text) {
  if (text == "camera") return VoConvention::kCamera;
  if (text == "body") return VoConvention::kBody;
  throw DataError("unknown VO convention '" + text +
                  "' (valid: camera = OpenCV optical z forward, x right, y down; body = x "
                  "forward, y left, z up)");
}

std::string VoConventionName(VoConvention convention) {
  return convention == VoConvention::kBody ? "body" : "camera";
}

bool VoImportOptions::IsValid(std::string* error) const {
  if (!io::IsValidId(agent)) {
    return Fail(error, "VoImportOptions: agent id '" + agent +
                           "' must be 1..64 characters from [A-Za-z0-9_.:-]");
  }
  if (!(keypoints_max_dt_s >= 0.0) || !std::isfinite(keypoints_max_dt_s)) {
    return Fail(error, "VoImportOptions: keypoints_max_dt_s must be finite and >= 0");
  }
  return true;
}

std::vector<KeypointRow> ReadKeypoints(const std::string& path) {
  std::string text;
  if (!io::ReadWholeFile(path, &text)) throw DataError(path, 0, 0, "", "cannot read file");
  std::vector<KeypointRow> rows;
  size_t pos = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  int line_number = 0;
  std::vector<std::string_view> fields;
  std::string message;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string_view trimmed = io::Trim(line);
    if (trimmed.empty() || trimmed.front() == '#') continue;
    int bad_field = 0;
    if (!io::SplitSpaceFields(trimmed, &fields, &bad_field)) {
      throw DataError(path, line_number, bad_field + 1, "", "empty field between commas");
    }
    if (fields.size() != 2) {
      throw DataError(path, line_number, 0, "",
                      "expected 2 columns (t keypoints), got " + std::to_string(fields.size()));
    }
    KeypointRow row;
    row.line = line_number;
    if (!io::ParseSecondsToNs(fields[0], true, &row.t_ns, &message)) {
      throw DataError(path, line_number, 1, "t", message);
    }
    int64_t count = 0;
    if (!io::ParseInt64(fields[1], &count, &message)) {
      throw DataError(path, line_number, 2, "keypoints", message);
    }
    if (count < 0 || count > std::numeric_limits<int>::max()) {
      throw DataError(path, line_number, 2, "keypoints",
                      "keypoint count " + std::to_string(count) + " out of range (>= 0)");
    }
    row.keypoints = static_cast<int>(count);
    if (!rows.empty() && row.t_ns <= rows.back().t_ns) {
      throw DataError(path, line_number, 1, "t",
                      "time " + io::FormatSecondsNs(row.t_ns) + " not after previous " +
                          io::FormatSecondsNs(rows.back().t_ns) +
                          " (times must strictly increase)");
    }
    rows.push_back(row);
  }
  return rows;
}

std::vector<VoSample> ProjectToVoSamples(const Trajectory3d& trajectory,
                                         const std::vector<KeypointRow>* keypoints,
                                         const std::string& keypoints_path,
                                         const VoImportOptions& options,
                                         ImportReport* report) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  ImportReport local;
  ImportReport& rep = report != nullptr ? *report : local;
  rep.poses = static_cast<int>(trajectory.size());
  rep.keypoints_exact = rep.keypoints_nearest = 0;
  rep.keypoints_source =
      keypoints != nullptr
          ? keypoints_path
          : "default constant " + std::to_string(kDefaultKeypoints) + " (no keypoints file)";
  if (keypoints != nullptr && keypoints->empty() && !trajectory.empty()) {
    throw DataError(keypoints_path, 0, 0, "", "no keypoint rows for the trajectory's poses");
  }

  const Eigen::Matrix3d r_bc = RotationBodyFromCamera();
  Eigen::Isometry3d T_c0_v = Eigen::Isometry3d::Identity();
  if (!trajectory.empty()) T_c0_v = trajectory.poses.front().T_w_b.inverse();
  const int64_t max_dt_ns = SecondsToNs(options.keypoints_max_dt_s);

  std::vector<VoSample> out;
  out.reserve(trajectory.size());
  size_t k = 0;  // keypoints cursor
  for (const TimedPose& pose : trajectory.poses) {
    Eigen::Matrix3d r;
    Eigen::Vector3d p;
    if (options.convention == VoConvention::kCamera) {
      const Eigen::Isometry3d T_c0_ck = T_c0_v * pose.T_w_b;
      r = r_bc * T_c0_ck.linear() * r_bc.transpose();
      p = r_bc * T_c0_ck.translation();
    } else {
      r = pose.T_w_b.linear();
      p = pose.T_w_b.translation();
    }
    VoSample s;
    s.t_ns = pose.t_ns;
    s.agent = options.agent;
    s.x = p.x();
    s.y = p.y();
    s.yaw = std::atan2(r(1, 0), r(0, 0));
    s.keypoints = kDefaultKeypoints;
    if (keypoints != nullptr) {
      const std::vector<KeypointRow>& rows = *keypoints;
      while (k + 1 < rows.size() && rows[k + 1].t_ns <= pose.t_ns) ++k;
      // rows[k] is the last row at or before the pose (or the first row); rows[k + 1]
      // the next one.
      size_t best = k;
      if (k + 1 < rows.size() &&
          std::abs(rows[k + 1].t_ns - pose.t_ns) < std::abs(rows[k].t_ns - pose.t_ns)) {
        best = k + 1;
      }
      const int64_t dt = std::abs(rows[best].t_ns - pose.t_ns);
      if (dt > max_dt_ns) {
        throw DataError(keypoints_path, 0, 0, "",
                        "no keypoints row within " +
                            io::FormatFixed(options.keypoints_max_dt_s, 3) + " s of pose time " +
                            io::FormatSecondsNs(pose.t_ns) + " of " + trajectory.source +
                            " (nearest: line " + std::to_string(rows[best].line) + ", t " +
                            io::FormatSecondsNs(rows[best].t_ns) + ")");
      }
      s.keypoints = rows[best].keypoints;
      ++(dt == 0 ? rep.keypoints_exact : rep.keypoints_nearest);
    }
    out.push_back(s);
  }
  rep.path_length_m = 0.0;
  for (size_t i = 1; i < out.size(); ++i) {
    rep.path_length_m += std::hypot(out[i].x - out[i - 1].x, out[i].y - out[i - 1].y);
  }
  rep.duration_s = out.size() < 2 ? 0.0 : NsToSeconds(out.back().t_ns - out.front().t_ns);
  return out;
}

std::vector<VoSample> ImportVo(const std::string& tum_path,
                               const std::string& keypoints_path,
                               const VoImportOptions& options,
                               ImportReport* report) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  ImportReport local;
  ImportReport& rep = report != nullptr ? *report : local;
  const Trajectory3d trajectory = ReadTum3d(tum_path, options.tum, &rep.tum);
  if (trajectory.empty()) throw DataError(tum_path, 0, 0, "", "no poses in the TUM file");
  if (keypoints_path.empty()) {
    return ProjectToVoSamples(trajectory, nullptr, "", options, &rep);
  }
  const std::vector<KeypointRow> rows = ReadKeypoints(keypoints_path);
  return ProjectToVoSamples(trajectory, &rows, keypoints_path, options, &rep);
}

}  // namespace rovar::vo
