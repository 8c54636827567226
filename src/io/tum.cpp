// TUM trajectories (include/rovar/trajectory.hpp): `t x y z qx qy qz qw` per line,
// time in seconds, position in metres, unit quaternion (Hamilton, w last), world frame.
//
// Reading accepts '#' comment lines, blank lines, CRLF, a UTF-8 BOM, and spaces, tabs
// or commas as separators (an empty field between two commas is an error). Times may
// use an exponent (1.403715529112143517e+09, as evo writes them) and are converted to
// nanoseconds exactly, digits beyond 1 ns rounded half up. Writing prints the time with
// exactly 9 decimals (integer arithmetic) and %.6f for the other seven columns, with
// the quaternion normalised.
//
// TumReadOptions::drop_repeated_times is the one recovery: a row whose time equals the
// previous kept row's is skipped (first kept) and reported with its file:line; every
// other check stays as strict.

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "io/csv.hpp"
#include "rovar/error.hpp"
#include "rovar/limits.hpp"
#include "rovar/trajectory.hpp"

namespace rovar {
namespace {

namespace fs = std::filesystem;

constexpr const char* kColumns[8] = {"t", "x", "y", "z", "qx", "qy", "qz", "qw"};
constexpr double kUnitNormTolerance = 1e-3;

}  // namespace

double TrajectoryPoint::Yaw() const {
  const Eigen::Quaterniond& q = q_w_b;
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                    1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

TrajectoryPoint MakePlanarPoint(int64_t t_ns, double x, double y, double z, double yaw) {
  TrajectoryPoint point;
  point.t_ns = t_ns;
  point.p_w_b = {x, y, z};
  point.q_w_b = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return point;
}

Trajectory ReadTum(const std::string& path, const std::string& agent) {
  return ReadTum(path, agent, TumReadOptions{}, nullptr);
}

Trajectory ReadTum(const std::string& path,
                   const std::string& agent,
                   const TumReadOptions& options,
                   TumReadReport* report) {
  TumReadReport local_report;
  TumReadReport& out_report = report != nullptr ? *report : local_report;
  out_report = TumReadReport{};
  io::LineReader lines = io::OpenLines(path);  // line by line: memory stays at one line
  Trajectory trajectory;
  trajectory.agent = agent;
  std::vector<std::string_view> fields;
  std::string line;
  while (lines.Next(&line)) {
    const int line_number = lines.line_number();
    const std::string_view trimmed = io::Trim(line);
    if (trimmed.empty() || trimmed.front() == '#') continue;

    auto error = [&](int column, const std::string& message) {
      const std::string field = column >= 0 && column < 8 ? kColumns[column] : "";
      return DataError(path, line_number, column + 1, field, message);
    };
    int bad_field = 0;
    if (!io::SplitSpaceFields(trimmed, &fields, &bad_field)) throw error(bad_field, "empty field");
    if (fields.size() != 8) {
      throw DataError(
          path, line_number, 0, "",
          "expected 8 columns (t x y z qx qy qz qw), got " + std::to_string(fields.size()));
    }
    TrajectoryPoint point;
    std::string message;
    if (!io::ParseSecondsToNs(fields[0], true, &point.t_ns, &message)) throw error(0, message);
    double v[8] = {};
    for (int c = 1; c < 8; ++c) {
      if (!io::ParseFiniteDouble(fields[c], &v[c], &message)) throw error(c, message);
      if (c <= 3 && std::abs(v[c]) > limits::kMaxCoordinateM) {
        throw error(c, io::OutsideBounds(v[c], -limits::kMaxCoordinateM, limits::kMaxCoordinateM));
      }
    }
    point.p_w_b = {v[1], v[2], v[3]};
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    const double norm = q.norm();
    if (std::abs(norm - 1.0) > kUnitNormTolerance) {
      throw error(7, "quaternion norm " + io::FormatFixed(norm, 6) + " is not 1 (tolerance 1e-3)");
    }
    point.q_w_b = q.normalized();
    if (options.drop_repeated_times && !trajectory.points.empty() &&
        point.t_ns == trajectory.points.back().t_ns) {
      ++out_report.rows_dropped;
      out_report.messages.push_back(
          DataError(path, line_number, 1, kColumns[0],
                    "dropped: time " + io::FormatSecondsNs(point.t_ns) +
                        " repeats the previous row's (drop_repeated_times keeps the first)")
              .what());
      continue;
    }
    if (!trajectory.points.empty() && point.t_ns <= trajectory.points.back().t_ns) {
      throw error(0, "time " + io::FormatSecondsNs(point.t_ns) + " not after previous " +
                         io::FormatSecondsNs(trajectory.points.back().t_ns) +
                         " (times must strictly increase)");
    }
    trajectory.points.push_back(point);
  }
  out_report.rows_read = static_cast<int>(trajectory.points.size());
  return trajectory;
}

void WriteTum(const Trajectory& trajectory, const std::string& path) {
  std::string out;
  out.reserve(trajectory.points.size() * 96);
  for (const TrajectoryPoint& p : trajectory.points) {
    const Eigen::Quaterniond q = p.q_w_b.normalized();
    out += io::FormatSecondsNs(p.t_ns);
    for (double v : {p.p_w_b.x(), p.p_w_b.y(), p.p_w_b.z(), q.x(), q.y(), q.z(), q.w()}) {
      out += ' ';
      out += io::FormatFixed(v, 6);
    }
    out += '\n';
  }
  io::WriteWholeFile(path, out);
}

void WriteTrajectories(const Trajectories& trajectories, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw DataError(dir, 0, 0, "", "cannot create trajectory folder: " + ec.message());
  }
  for (const auto& [agent, trajectory] : trajectories) {
    if (!io::IsValidId(agent)) {
      throw DataError(dir, 0, 0, "", "agent id '" + agent + "' is not usable as a file name");
    }
    WriteTum(trajectory, (fs::path(dir) / (agent + ".tum")).string());
  }
}

Trajectories ReadTrajectories(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw DataError(dir, 0, 0, "", "not a trajectory folder");
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().extension() == ".tum" && entry.is_regular_file())
      files.push_back(entry.path());
  }
  if (ec) throw DataError(dir, 0, 0, "", "cannot list folder: " + ec.message());
  std::sort(files.begin(), files.end());
  Trajectories out;
  for (const fs::path& file : files) {
    const std::string agent = file.stem().string();
    out[agent] = ReadTum(file.string(), agent);
  }
  return out;
}

}  // namespace rovar
