// End-to-end test of `rovar stream`: the first 20 s of the sample recording's uwb.csv and
// vo.csv (or a simulated walk's uwb.csv and imu.csv), merged in time order into
// measurement lines, go in on stdin; the estimate lines that come out parse, increase in
// time per agent and are close to gt.csv; a malformed line is reported with its line
// number and field and skipped.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "rovar/eval/metrics.hpp"
#include "rovar/recording.hpp"
#include "testing/run_rovar.hpp"
#include "testing/temp_dir.hpp"

namespace rovar {
namespace {

const char kSample[] = "data/sample/home-practical-walk";

// `rovar ARGS < stdin_file`, stdout and stderr apart.
struct StreamResult {
  int status = -1;
  std::string out, err;
};

StreamResult RunStream(const std::string& args,
                       const std::string& stdin_file,
                       const testing::TempDir& tmp) {
  const std::string err_file = tmp.File("stderr.txt");
  const std::string command =
      std::string(ROVAR_BINARY) + " " + args + " < " + stdin_file + " 2> " + err_file;
  StreamResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) result.out.append(buffer, n);
  const int status = pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.err = testing::ReadFile(err_file);
  return result;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) lines.push_back(line);
  return lines;
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

// The first `seconds` of a recording's `files` (uwb.csv, vo.csv, imu.csv) as stream
// lines, in time order (ties: in the order of `files`).
std::vector<std::string> RecordingStream(const std::string& dir,
                                         double seconds,
                                         const std::vector<std::string>& files) {
  struct Line {
    double t;
    int order;
    std::string text;
  };
  std::vector<Line> lines;
  int order = 0;
  for (const std::string& file : files) {
    const std::vector<std::string> rows = Lines(testing::ReadFile(dir + "/" + file));
    const std::string kind = file.substr(0, file.find('.')) + ",";
    for (size_t i = 1; i < rows.size(); ++i) {
      const double t = std::stod(rows[i].substr(0, rows[i].find(',')));
      if (t >= seconds) continue;
      lines.push_back({t, order++, kind + rows[i]});
    }
  }
  std::stable_sort(lines.begin(), lines.end(), [](const Line& a, const Line& b) {
    return a.t < b.t || (a.t == b.t && a.order < b.order);
  });
  std::vector<std::string> out;
  for (const Line& line : lines) out.push_back(line.text);
  return out;
}

std::vector<std::string> SampleStream(double seconds) {
  return RecordingStream(testing::SourcePath(kSample), seconds, {"uwb.csv", "vo.csv"});
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

std::string Flags() {
  const std::string sample = testing::SourcePath(kSample);
  return "stream --anchors " + sample + "/anchors.csv --meta " + sample + "/meta.yaml";
}

// Per estimate line, its time and its error against gt.csv at (t - shift for t > from).
struct Scored {
  double t = 0.0;
  std::string agent;
  double error = -1.0;  // -1: no GT at that time
};
std::vector<Scored> ScoreAgainstGt(const std::string& out,
                                   double from = 1e300,
                                   double shift = 0,
                                   const std::string& dir = testing::SourcePath(kSample)) {
  const Recording rec = ReadRecording(dir);
  std::vector<Scored> scored;
  for (const std::string& line : Lines(out)) {
    const std::vector<std::string> f = Split(line);
    Scored s;
    s.t = std::stod(f[0]);
    s.agent = f[1];
    Eigen::Vector2d p;
    std::optional<double> z;
    const double t_gt = s.t > from ? s.t - shift : s.t;
    if (eval::InterpolateGt(eval::GtOfAgent(rec, s.agent), SecondsToNs(t_gt), 0.1, &p, &z)) {
      s.error = std::hypot(std::stod(f[2]) - p.x(), std::stod(f[3]) - p.y());
    }
    scored.push_back(s);
  }
  return scored;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 1e300;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(StreamCli, TheSampleStreamGivesEstimatesCloseToTheTruth) {
  testing::TempDir tmp;
  const std::vector<std::string> input = SampleStream(20.0);
  ASSERT_GT(input.size(), 3000u);
  testing::WriteFile(tmp.File("in.txt"), Joined(input));
  const StreamResult r = RunStream(Flags(), tmp.File("in.txt"), tmp);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("0 malformed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("per line: median"), std::string::npos) << r.err;

  const Recording rec = ReadRecording(testing::SourcePath(kSample));
  const std::vector<std::string> agents = rec.Agents();
  std::map<std::string, double> last_t;
  int with_cov = 0;
  const std::vector<std::string> out = Lines(r.out);
  ASSERT_GT(out.size(), 300u) << r.err;
  for (const std::string& line : out) {
    const std::vector<std::string> f = Split(line);
    ASSERT_EQ(f.size(), 8u) << line;
    const double t = std::stod(f[0]);
    ASSERT_NE(std::find(agents.begin(), agents.end(), f[1]), agents.end()) << line;
    if (last_t.count(f[1])) {
      EXPECT_GT(t, last_t[f[1]]) << line;
    }
    last_t[f[1]] = t;
    const double x = std::stod(f[2]), y = std::stod(f[3]), yaw = std::stod(f[4]);
    EXPECT_TRUE(std::isfinite(x) && std::isfinite(y) && std::abs(yaw) <= M_PI + 1e-6) << line;
    if (!f[5].empty()) {
      const double cxx = std::stod(f[5]), cxy = std::stod(f[6]), cyy = std::stod(f[7]);
      EXPECT_GT(cxx, 0.0) << line;
      EXPECT_GT(cyy, 0.0) << line;
      EXPECT_LE(cxy * cxy, cxx * cyy * (1 + 1e-6)) << line;
      ++with_cov;
    }
  }
  std::vector<double> errors;
  for (const Scored& scored : ScoreAgainstGt(r.out)) {
    if (scored.error >= 0) errors.push_back(scored.error);
  }
  EXPECT_EQ(last_t.size(), 2u);  // a0 and a1
  EXPECT_GT(with_cov, static_cast<int>(out.size()) / 2);
  ASSERT_GT(errors.size(), out.size() / 2);
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  std::printf(
      "rovar stream on the first 20 s of %s: %zu estimates, median error %.3f m, p90 "
      "%.3f m\n%s",
      kSample, out.size(), median, errors[errors.size() * 9 / 10], r.err.c_str());
  EXPECT_LT(median, 0.3);
}

TEST(StreamCli, AMalformedLineIsReportedWithItsNumberAndSkipped) {
  testing::TempDir tmp;
  std::vector<std::string> input = SampleStream(3.0);
  ASSERT_GT(input.size(), 100u);
  // Line 5: a bad time; line 9: a missing field; line 12: an unknown kind; line 20: a
  // range to an unknown anchor (well-formed: rejected, not malformed); line 34: an imu
  // line one field short.
  input.insert(input.begin() + 4, "uwb,abc,a0,H0,2.0");
  input.insert(input.begin() + 8, "vo,1.0,a0,0.0,0.0,0.1");
  input.insert(input.begin() + 11, "odo,1.0,a0,0,0,0");
  input.insert(input.begin() + 19, "uwb,0.5,a0,H99,2.0");
  input.insert(input.begin() + 24, "peer,0.2,a0,a1,2.0");  // line 25: needs --joint
  input.insert(input.begin() + 30, "# a comment");
  input.insert(input.begin() + 33, "imu,1.0,a0,0.1,0.2,9.8,0,0");  // line 34: gz missing
  testing::WriteFile(tmp.File("in.txt"), Joined(input));
  const StreamResult r = RunStream(Flags(), tmp.File("in.txt"), tmp);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("stdin:5: field t (column 2)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stdin:9: field keypoints (column 7): missing"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stdin:12: field kind (column 1)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stdin:20: rejected"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown anchor 'H99'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line skipped"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stdin:25: rejected: inter-agent ranges need --joint"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("stdin:34: field gz (column 9): missing"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("4 malformed; 2 rejected"), std::string::npos) << r.err;
  EXPECT_GT(Lines(r.out).size(), 20u) << r.err;  // the rest went through

  // With --joint one window holds both agents and takes the inter-agent line.
  const StreamResult joint = RunStream(Flags() + " --joint", tmp.File("in.txt"), tmp);
  ASSERT_EQ(joint.status, 0) << joint.err;
  EXPECT_NE(joint.err.find("4 malformed; 1 rejected"), std::string::npos) << joint.err;
  EXPECT_NE(joint.err.find("1 peer accepted"), std::string::npos) << joint.err;
  EXPECT_EQ(Lines(joint.out).size(), Lines(r.out).size());

  // The format is in the help; setup errors are one line and exit 1.
  testing::RovarResult help = testing::RunRovar("stream --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.output.find("vo,t,agent,x,y,yaw,keypoints"), std::string::npos) << help.output;
  EXPECT_NE(help.output.find("imu,t,agent,ax,ay,az,gx,gy,gz"), std::string::npos) << help.output;
  const StreamResult missing = RunStream("stream", tmp.File("in.txt"), tmp);
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.err.find("--anchors"), std::string::npos) << missing.err;
}

// A walker with UWB, VO and a 100 Hz IMU at a known tag height: the window fuses the
// IMU lines. (Without VO an inertial walker's heading takes ~20 s of turns to be known,
// and the window holds every node until then: too slow for the sanitizer build.)
TEST(StreamCli, AnImuStreamIsFusedWhereTheTagHeightIsKnown) {
  testing::TempDir tmp;
  const std::string rec = tmp.File("rec");
  const testing::RovarResult sim = testing::RunRovar(
      "simulate --env config/environments/office-1.yaml --seed 5 --imu-rate 100 --out " + rec);
  ASSERT_EQ(sim.status, 0) << sim.output;
  const std::vector<std::string> input =
      RecordingStream(rec, 10.0, {"uwb.csv", "vo.csv", "imu.csv"});
  const long imu_lines = std::count_if(
      input.begin(), input.end(), [](const std::string& l) { return l.rfind("imu,", 0) == 0; });
  ASSERT_GT(imu_lines, 900);
  testing::WriteFile(tmp.File("in.txt"), Joined(input));
  const StreamResult r =
      RunStream("stream --anchors " + rec + "/anchors.csv --meta " + rec + "/meta.yaml",
                tmp.File("in.txt"), tmp);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("IMU fused"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" vo, " + std::to_string(imu_lines) +
                       " imu, 0 peer accepted; 0 malformed; 0 rejected"),
            std::string::npos)
      << r.err;
  // At most the last epoch, after the input's last IMU line, goes out without the IMU.
  const size_t at = r.err.find(" without the IMU in time");
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_LE(std::stoi(r.err.substr(r.err.rfind(' ', at - 1) + 1)), 1) << r.err;
  std::vector<double> errors;
  for (const Scored& s : ScoreAgainstGt(r.out, 1e300, 0, rec)) {
    if (s.error >= 0) errors.push_back(s.error);
  }
  ASSERT_GT(errors.size(), 100u) << r.err;
  std::printf("rovar stream, UWB + VO + IMU, first 10 s: %zu estimates, median error %.3f m\n%s",
              errors.size(), Median(errors), r.err.c_str());
  EXPECT_LT(Median(errors), 0.3);
}

TEST(StreamCli, AFarFutureTimestampIsRejectedAndStopsNoAgent) {
  testing::TempDir tmp;
  std::vector<std::string> input = SampleStream(20.0);
  const size_t at = input.size() / 4;  // about 5 s in
  input.insert(input.begin() + static_cast<long>(at), "uwb,1000000.0,a0,H0,3.0");
  input.insert(input.begin() + static_cast<long>(at) + 1, std::string(100000, 'x'));
  testing::WriteFile(tmp.File("in.txt"), Joined(input));
  const StreamResult r = RunStream(Flags(), tmp.File("in.txt"), tmp);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("ahead of the clock"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line longer than 4096 bytes"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0 clock jumps"), std::string::npos) << r.err;
  std::map<std::string, std::vector<double>> late_errors;  // after 10 s, per agent
  for (const Scored& s : ScoreAgainstGt(r.out)) {
    EXPECT_LT(s.t, 100.0) << "an estimate at the bad line's time";
    if (s.t > 10.0 && s.error >= 0) late_errors[s.agent].push_back(s.error);
  }
  ASSERT_EQ(late_errors.size(), 2u) << "an agent stopped: " << r.err;
  for (const auto& [agent, errors] : late_errors) {
    EXPECT_GT(errors.size(), 100u) << agent;
    EXPECT_LT(Median(errors), 0.3) << agent;
  }
}

TEST(StreamCli, APauseMakesNoPosesAndTheAgentsRestartFromTheirRanges) {
  testing::TempDir tmp;
  // The first 15 s, then a 60 s pause of every stream, then the rest (shifted by 60 s).
  std::vector<std::string> input;
  for (const std::string& line : SampleStream(43.0)) {
    const size_t a = line.find(',') + 1, b = line.find(',', a);
    const double t = std::stod(line.substr(a, b - a));
    if (t < 15.0) {
      input.push_back(line);
    } else {
      char time[32];
      std::snprintf(time, sizeof(time), "%.9f", t + 60.0);
      input.push_back(line.substr(0, a) + time + line.substr(b));
    }
  }
  testing::WriteFile(tmp.File("in.txt"), Joined(input));
  const StreamResult r = RunStream(Flags(), tmp.File("in.txt"), tmp);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("1 clock jumps"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2 restarts after a gap"), std::string::npos) << r.err;
  std::vector<double> after;
  for (const Scored& s : ScoreAgainstGt(r.out, 74.0, 60.0)) {
    EXPECT_FALSE(s.t > 15.5 && s.t < 75.0) << "a made-up pose inside the pause at " << s.t;
    ASSERT_GE(s.error, 0.0) << s.t;
    EXPECT_LT(s.error, 3.0) << s.agent << " at " << s.t << " (a jump)";
    if (s.t > 76.0) after.push_back(s.error);
  }
  EXPECT_GT(after.size(), 300u) << r.err;
  EXPECT_LT(Median(after), 0.3) << r.err;
}

}  // namespace
}  // namespace rovar
