// Readers of the 3-D trajectory formats of evo's test data (rovar/vo/trajectory3d.hpp).
//
// Lines may end in LF or CRLF and the file may start with a UTF-8 BOM. KITTI lines are
// split at runs of spaces/tabs; EuRoC lines at commas (spaces around a field trimmed;
// an empty field is an error). Numbers are finite decimals (an exponent allowed);
// times in seconds are converted to ns exactly (io::ParseSecondsToNs, lenient: digits
// beyond 1 ns rounded half up), EuRoC times are integers in ns.

#include "rovar/vo/trajectory3d.hpp"

#include <cmath>
#include <string_view>

#include "io/csv.hpp"
#include "rovar/error.hpp"

namespace rovar::vo {
namespace {

constexpr double kRotationTolerance = 1e-3;  // |R^T R - I| (max abs entry) and |q| - 1

// Iterates the lines of a text with 1-based numbers; strips CR and a leading BOM.
class Lines {
 public:
  explicit Lines(const std::string& text) : text_(text) {
    if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;
  }
  bool Next(std::string_view* line, int* number) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    *line = std::string_view(text_.data() + pos_, end - pos_);
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    pos_ = end + 1;
    *number = ++number_;
    return true;
  }

 private:
  const std::string& text_;
  size_t pos_ = 0;
  int number_ = 0;
};

std::string ReadText(const std::string& path) {
  std::string text;
  if (!io::ReadWholeFile(path, &text)) throw DataError(path, 0, 0, "", "cannot read file");
  return text;
}

std::vector<std::string_view> SplitWhitespace(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i == line.size()) break;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

std::vector<std::string_view> SplitComma(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    const size_t end = comma == std::string_view::npos ? line.size() : comma;
    fields.push_back(io::Trim(line.substr(start, end - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

// True when a line is blank (spaces/tabs only).
bool Blank(std::string_view line) { return io::Trim(line).empty(); }

// Checks that every line from `from` on is blank; throws naming the first that is not.
void OnlyBlankAfter(const std::string& path, Lines* lines, const std::string& why) {
  std::string_view line;
  int number = 0;
  while (lines->Next(&line, &number)) {
    if (!Blank(line)) throw DataError(path, number, 0, "", why);
  }
}

void CheckIncreasing(const std::string& path,
                     int line,
                     int column,
                     const std::string& field,
                     const std::vector<TimedPose>& poses,
                     int64_t t_ns) {
  if (!poses.empty() && t_ns <= poses.back().t_ns) {
    throw DataError(path, line, column, field,
                    "time " + io::FormatSecondsNs(t_ns) + " not after previous " +
                        io::FormatSecondsNs(poses.back().t_ns) + " (times must strictly increase)");
  }
}

}  // namespace

double Trajectory3d::PathLengthM() const {
  double length = 0.0;
  for (size_t i = 1; i < poses.size(); ++i) {
    length += (poses[i].T_w_b.translation() - poses[i - 1].T_w_b.translation()).norm();
  }
  return length;
}

double Trajectory3d::DurationS() const {
  return poses.size() < 2 ? 0.0 : NsToSeconds(poses.back().t_ns - poses.front().t_ns);
}

Trajectory3d FromTrajectory(const Trajectory& trajectory, const std::string& source) {
  Trajectory3d out;
  out.source = source;
  out.poses.reserve(trajectory.points.size());
  for (const TrajectoryPoint& p : trajectory.points) {
    TimedPose pose;
    pose.t_ns = p.t_ns;
    pose.T_w_b.linear() = p.q_w_b.normalized().toRotationMatrix();
    pose.T_w_b.translation() = p.p_w_b;
    out.poses.push_back(pose);
  }
  return out;
}

Trajectory3d ReadTum3d(const std::string& path,
                       const TumReadOptions& options,
                       TumReadReport* report) {
  return FromTrajectory(ReadTum(path, "vo", options, report), path);
}

Trajectory3d ReadKittiPoses(const std::string& poses_path, const std::string& times_path) {
  const std::string poses_text = ReadText(poses_path);
  const std::string times_text = ReadText(times_path);
  Lines pose_lines(poses_text), time_lines(times_text);
  Trajectory3d out;
  out.source = poses_path;
  std::string_view line, time_line;
  int number = 0, time_number = 0;
  std::string message;
  while (pose_lines.Next(&line, &number)) {
    if (Blank(line)) {
      OnlyBlankAfter(poses_path, &pose_lines,
                     "blank line inside a KITTI poses file (12 numbers per line expected)");
      break;
    }
    const std::vector<std::string_view> fields = SplitWhitespace(line);
    if (fields.size() != 12) {
      throw DataError(
          poses_path, number, 0, "",
          "expected 12 numbers (3x4 row-major [R | t]), got " + std::to_string(fields.size()));
    }
    double v[12];
    for (int c = 0; c < 12; ++c) {
      if (!io::ParseFiniteDouble(fields[c], &v[c], &message)) {
        throw DataError(poses_path, number, c + 1, "", message);
      }
    }
    Eigen::Matrix3d r;
    r << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    const double ortho = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (ortho > kRotationTolerance || r.determinant() <= 0.0) {
      throw DataError(poses_path, number, 1, "",
                      "rotation is not proper: max |R^T R - I| = " + io::FormatFixed(ortho, 6) +
                          ", det = " + io::FormatFixed(r.determinant(), 6) +
                          " (tolerance 1e-3, det > 0)");
    }
    // Re-orthonormalise (closest rotation through the quaternion).
    TimedPose pose;
    pose.T_w_b.linear() = Eigen::Quaterniond(r).normalized().toRotationMatrix();
    pose.T_w_b.translation() = Eigen::Vector3d(v[3], v[7], v[11]);

    // Its time: the next line of the times file.
    bool have_time = false;
    while (time_lines.Next(&time_line, &time_number)) {
      if (Blank(time_line)) {
        OnlyBlankAfter(times_path, &time_lines, "blank line inside a KITTI times file");
        break;
      }
      have_time = true;
      break;
    }
    if (!have_time) {
      throw DataError(poses_path, number, 0, "",
                      "no time for this pose: " + times_path + " has only " +
                          std::to_string(out.poses.size()) + " time(s)");
    }
    const std::vector<std::string_view> time_fields = SplitWhitespace(time_line);
    if (time_fields.size() != 1) {
      throw DataError(
          times_path, time_number, 0, "t",
          "expected one time in seconds, got " + std::to_string(time_fields.size()) + " fields");
    }
    if (!io::ParseSecondsToNs(time_fields[0], true, &pose.t_ns, &message)) {
      throw DataError(times_path, time_number, 1, "t", message);
    }
    CheckIncreasing(times_path, time_number, 1, "t", out.poses, pose.t_ns);
    out.poses.push_back(pose);
  }
  // Times left over.
  while (time_lines.Next(&time_line, &time_number)) {
    if (!Blank(time_line)) {
      throw DataError(times_path, time_number, 0, "",
                      "more times than poses: " + poses_path + " has " +
                          std::to_string(out.poses.size()) + " pose(s)");
    }
  }
  return out;
}

Trajectory3d ReadEurocGroundTruth(const std::string& path) {
  const std::string text = ReadText(path);
  Lines lines(text);
  Trajectory3d out;
  out.source = path;
  std::string_view line;
  int number = 0;
  if (!lines.Next(&line, &number) || line.empty() || line.front() != '#') {
    throw DataError(path, 1, 0, "",
                    "expected the EuRoC header '#timestamp, p_RS_R_x [m], ..., q_RS_w [], ...'");
  }
  const std::vector<std::string_view> header = SplitComma(line.substr(1));
  const int columns = static_cast<int>(header.size());
  if ((columns != 8 && columns != 17) || header[0].find("timestamp") == std::string_view::npos) {
    throw DataError(path, 1, 0, "",
                    "expected a '#timestamp,...' header of 8 (pose) or 17 (state) columns, got " +
                        std::to_string(columns) + " columns");
  }
  std::string message;
  while (lines.Next(&line, &number)) {
    if (Blank(line)) {
      OnlyBlankAfter(path, &lines, "blank line inside a EuRoC csv");
      break;
    }
    const std::vector<std::string_view> fields = SplitComma(line);
    if (static_cast<int>(fields.size()) != columns) {
      throw DataError(path, number, 0, "",
                      "expected " + std::to_string(columns) + " columns as the header, got " +
                          std::to_string(fields.size()));
    }
    auto field_name = [&](int c) { return std::string(header[c]); };
    for (int c = 0; c < columns; ++c) {
      if (fields[c].empty()) throw DataError(path, number, c + 1, field_name(c), "empty field");
    }
    TimedPose pose;
    int64_t t_ns = 0;
    if (!io::ParseInt64(fields[0], &t_ns, &message)) {
      throw DataError(path, number, 1, field_name(0), message + " (integer nanoseconds)");
    }
    if (t_ns < 0) throw DataError(path, number, 1, field_name(0), "negative time");
    pose.t_ns = t_ns;
    double v[8] = {};
    for (int c = 1; c < columns; ++c) {
      double value = 0.0;
      if (!io::ParseFiniteDouble(fields[c], &value, &message)) {
        throw DataError(path, number, c + 1, field_name(c), message);
      }
      if (c < 8) v[c] = value;
    }
    const Eigen::Quaterniond q(v[4], v[5], v[6], v[7]);
    if (std::abs(q.norm() - 1.0) > kRotationTolerance) {
      throw DataError(
          path, number, 5, field_name(4),
          "quaternion norm " + io::FormatFixed(q.norm(), 6) + " is not 1 (tolerance 1e-3)");
    }
    pose.T_w_b.linear() = q.normalized().toRotationMatrix();
    pose.T_w_b.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    CheckIncreasing(path, number, 1, field_name(0), out.poses, pose.t_ns);
    out.poses.push_back(pose);
  }
  return out;
}

}  // namespace rovar::vo
