// External VO import (rovar/vo/vo_import.hpp) and `rovar import-vo`: the camera and
// body conventions on synthetic trajectories with known planar motion, keypoint
// matching, malformed files, and the real ORB-SLAM, S-PTAM and rgbdslam trajectories.

#include "rovar/vo/vo_import.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/recording.hpp"
#include "rovar/vo/camera.hpp"
#include "testing/run_rovar.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::vo {
namespace {

using testing::SharedDataAvailable;
using testing::SharedDataPath;
using testing::TempDir;
using testing::WriteFile;

const std::string kEvo = "MichaelGrupp+evo/test/data";

double Wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

struct Planar {
  double x, y, yaw;
};

// A curved walk of the body on the floor, 30 Hz.
std::vector<Planar> Walk(int n) {
  std::vector<Planar> out;
  double x = 2.0, y = -1.0, yaw = 0.7;
  for (int k = 0; k < n; ++k) {
    out.push_back({x, y, yaw});
    x += 0.045 * std::cos(yaw);
    y += 0.045 * std::sin(yaw);
    yaw = Wrap(yaw + 0.02 + 0.01 * std::sin(0.1 * k));
  }
  return out;
}

// body k expressed in body 0 (SE(2)).
Planar Relative(const Planar& a, const Planar& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {c * (b.x - a.x) + s * (b.y - a.y), -s * (b.x - a.x) + c * (b.y - a.y),
          Wrap(b.yaw - a.yaw)};
}

Trajectory3d CameraTrajectory(const std::vector<Planar>& walk, const Eigen::Isometry3d& T_v_w) {
  StereoCamera camera;
  Trajectory3d t;
  t.source = "synthetic";
  for (size_t k = 0; k < walk.size(); ++k) {
    t.poses.push_back({static_cast<int64_t>(k) * 33'333'333 + 1'000'000'000,
                       T_v_w * WorldFromLeftCamera(walk[k].x, walk[k].y, walk[k].yaw, camera)});
  }
  return t;
}

VoImportOptions Options(VoConvention convention = VoConvention::kCamera) {
  VoImportOptions options;
  options.agent = "a0";
  options.convention = convention;
  return options;
}

TEST(VoImport, CameraConventionGivesThePlanarMotionInTheFirstBodyFrame) {
  const std::vector<Planar> walk = Walk(200);
  // The file's world is arbitrary (here a rotated, shifted frame): only motion matters.
  Eigen::Isometry3d T_v_w = Eigen::Isometry3d::Identity();
  T_v_w.linear() = Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T_v_w.translation() = Eigen::Vector3d(5, -3, 7);
  ImportReport report;
  const std::vector<VoSample> samples =
      ProjectToVoSamples(CameraTrajectory(walk, T_v_w), nullptr, "", Options(), &report);
  ASSERT_EQ(samples.size(), walk.size());
  for (size_t k = 0; k < walk.size(); ++k) {
    const Planar expected = Relative(walk[0], walk[k]);
    EXPECT_NEAR(samples[k].x, expected.x, 1e-9) << k;
    EXPECT_NEAR(samples[k].y, expected.y, 1e-9) << k;
    EXPECT_NEAR(Wrap(samples[k].yaw - expected.yaw), 0.0, 1e-9) << k;
    EXPECT_EQ(samples[k].agent, "a0");
    EXPECT_EQ(samples[k].keypoints, kDefaultKeypoints);
  }
  EXPECT_EQ(report.poses, 200);
  EXPECT_NE(report.keypoints_source.find("default constant 570"), std::string::npos);
  EXPECT_NEAR(report.path_length_m, 199 * 0.045, 1e-6);
  // Forward motion is +x: the first steps go along body x (camera z).
  EXPECT_GT(samples[1].x, 0.04);
  EXPECT_NEAR(samples[1].y, 0.0, 1e-9);
}

TEST(VoImport, BodyConventionUsesTheWorldAsItIs) {
  const std::vector<Planar> walk = Walk(50);
  Trajectory3d t;
  t.source = "synthetic";
  for (size_t k = 0; k < walk.size(); ++k) {
    TimedPose p;
    p.t_ns = static_cast<int64_t>(k) * 10'000'000;
    // Heading yaw, then a pitch of 0.3 rad and roll of -0.2 about the body axes: the
    // projected heading is still yaw. Height 1.2 m is dropped.
    p.T_w_b.linear() = (Eigen::AngleAxisd(walk[k].yaw, Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) *
                        Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()))
                           .toRotationMatrix();
    p.T_w_b.translation() = Eigen::Vector3d(walk[k].x, walk[k].y, 1.2);
    t.poses.push_back(p);
  }
  const std::vector<VoSample> samples =
      ProjectToVoSamples(t, nullptr, "", Options(VoConvention::kBody));
  ASSERT_EQ(samples.size(), walk.size());
  for (size_t k = 0; k < walk.size(); ++k) {
    EXPECT_NEAR(samples[k].x, walk[k].x, 1e-12);
    EXPECT_NEAR(samples[k].y, walk[k].y, 1e-12);
    EXPECT_NEAR(Wrap(samples[k].yaw - walk[k].yaw), 0.0, 1e-12);
  }
  // The same poses read as camera poses give another (wrong) motion: the option matters.
  const std::vector<VoSample> as_camera = ProjectToVoSamples(t, nullptr, "", Options());
  EXPECT_GT(std::abs(as_camera.back().x - (walk.back().x - walk[0].x)) +
                std::abs(as_camera.back().y - (walk.back().y - walk[0].y)),
            0.1);
  EXPECT_EQ(ParseVoConvention("body"), VoConvention::kBody);
  EXPECT_EQ(VoConventionName(ParseVoConvention("camera")), "camera");
  EXPECT_THROW(ParseVoConvention("optical"), DataError);
}

std::string TumText(const Trajectory3d& t) {
  std::string out = "# t x y z qx qy qz qw\n";
  for (const TimedPose& p : t.poses) {
    const Eigen::Quaterniond q(p.T_w_b.linear());
    char line[256];
    const Eigen::Vector3d v = p.T_w_b.translation();
    std::snprintf(line, sizeof(line), "%lld.%09lld %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n",
                  static_cast<long long>(p.t_ns / 1'000'000'000),
                  static_cast<long long>(p.t_ns % 1'000'000'000), v.x(), v.y(), v.z(), q.x(), q.y(),
                  q.z(), q.w());
    out += line;
  }
  return out;
}

TEST(VoImport, KeypointsMatchedByExactOrNearestTime) {
  TempDir dir;
  const Trajectory3d t = CameraTrajectory(Walk(4), Eigen::Isometry3d::Identity());
  WriteFile(dir.File("vo.tum"), TumText(t));
  // Poses at 1.000000000, 1.033333333, 1.066666666, 1.099999999 s.
  WriteFile(dir.File("kp.txt"),
            "# t keypoints\n1.000000000 600\n1.0333 550\n\n1.066666666, 120\n1.104 80\n");
  ImportReport report;
  std::vector<VoSample> s = ImportVo(dir.File("vo.tum"), dir.File("kp.txt"), Options(), &report);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].keypoints, 600);
  EXPECT_EQ(s[1].keypoints, 550);
  EXPECT_EQ(s[2].keypoints, 120);
  EXPECT_EQ(s[3].keypoints, 80);
  EXPECT_EQ(report.keypoints_exact, 2);
  EXPECT_EQ(report.keypoints_nearest, 2);
  EXPECT_EQ(report.keypoints_source, dir.File("kp.txt"));
  // A pose without a keypoints row within the tolerance: the error names the pose time
  // and the nearest row.
  WriteFile(dir.File("kp2.txt"), "1.0 600\n1.0333 550\n1.2 100\n");
  try {
    ImportVo(dir.File("vo.tum"), dir.File("kp2.txt"), Options());
    ADD_FAILURE() << "no error";
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), dir.File("kp2.txt"));
    EXPECT_NE(what.find("1.066666666"), std::string::npos) << what;
    EXPECT_NE(what.find("nearest: line 2"), std::string::npos) << what;
  }
  // A wider tolerance accepts it.
  VoImportOptions wide = Options();
  wide.keypoints_max_dt_s = 0.2;
  s = ImportVo(dir.File("vo.tum"), dir.File("kp2.txt"), wide);
  EXPECT_EQ(s[2].keypoints, 550);  // 1.0333 is 0.033 s away, 1.2 is 0.133 s
  EXPECT_EQ(s[3].keypoints, 550);  // 1.0333 is 0.067 s away, 1.2 is 0.100 s
}

TEST(VoImport, MalformedKeypointsFiles) {
  TempDir dir;
  const std::string path = dir.File("kp.txt");
  auto line_of = [&](const std::string& text) {
    WriteFile(path, text);
    try {
      ReadKeypoints(path);
    } catch (const DataError& e) {
      EXPECT_EQ(e.file(), path);
      return std::make_pair(e.line(), e.column());
    }
    ADD_FAILURE() << "no error for " << text;
    return std::make_pair(0, 0);
  };
  EXPECT_EQ(line_of("1.0 500\n1.1 500 3\n"), std::make_pair(2, 0));
  EXPECT_EQ(line_of("1.0 500\n1.1 -4\n"), std::make_pair(2, 2));
  EXPECT_EQ(line_of("1.0 500\n1.1 12.5\n"), std::make_pair(2, 2));
  EXPECT_EQ(line_of("1.0 500\n0.9 500\n"), std::make_pair(2, 1));
  EXPECT_EQ(line_of("# c\nt keypoints\n"), std::make_pair(2, 1));
  EXPECT_EQ(line_of("1.0,,500\n"), std::make_pair(1, 2)) << "the empty field is column 2";
  EXPECT_THROW(ReadKeypoints(dir.File("absent.txt")), DataError);
}

TEST(VoImport, MalformedTumFilesGiveTheLine) {
  TempDir dir;
  const std::string path = dir.File("vo.tum");
  const std::string good = "1.0 0 0 0 0 0 0 1\n1.1 0.1 0 0 0 0 0 1\n";
  struct Case {
    std::string text;
    int line, column;
  };
  for (const Case& c : {Case{good + "1.2 0.2 0 0 0 0 1\n", 3, 0},        // 7 columns
                        Case{good + "1.2 0.2 0 zero 0 0 0 1\n", 3, 4},   // not a number
                        Case{good + "1.2 0.2 0 0 0 0 0.5 0.5\n", 3, 8},  // |q| != 1
                        Case{good + "1.1 0.2 0 0 0 0 0 1\n", 3, 1}}) {   // repeated time
    WriteFile(path, c.text);
    try {
      ImportVo(path, "", Options());
      ADD_FAILURE() << "no error for\n" << c.text;
    } catch (const DataError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_EQ(e.column(), c.column) << e.what();
    }
  }
  // The repeated time is recoverable on request.
  VoImportOptions recover = Options();
  recover.tum.drop_repeated_times = true;
  ImportReport report;
  EXPECT_EQ(ImportVo(path, "", recover, &report).size(), 2u);
  EXPECT_EQ(report.tum.rows_dropped, 1);
  WriteFile(path, "# only a comment\n");
  EXPECT_THROW(ImportVo(path, "", Options()), DataError);
  VoImportOptions bad_agent = Options();
  bad_agent.agent = "a b";
  EXPECT_THROW(ImportVo(path, "", bad_agent), DataError);
}

// Median planar distance between two imported streams at equal indices.
double MedianDistance(const std::vector<VoSample>& a, const std::vector<VoSample>& b) {
  std::vector<double> d;
  for (size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    d.push_back(std::hypot(a[k].x - b[k].x, a[k].y - b[k].y));
  }
  return eval::ComputeStats(d).median;
}

TEST(VoImport, RealOrbSlamSptamAndRgbdslamTrajectories) {
  if (!SharedDataAvailable(kEvo)) GTEST_SKIP() << "no shared data at " << SharedDataPath(kEvo);
  const std::string base = SharedDataPath(kEvo) + "/";
  // TUM: ORB-SLAM2 on fr2_desk, rgbdslam on fr1_xyz (camera optical frames).
  for (const std::string name : {"fr2_desk_ORB.txt", "freiburg1_xyz-rgbdslam.txt"}) {
    ImportReport report;
    const std::vector<VoSample> s = ImportVo(base + name, "", Options(), &report);
    const Trajectory3d t = ReadTum3d(base + name);
    ASSERT_EQ(s.size(), t.size()) << name;
    EXPECT_EQ(s.front().x, 0.0);
    EXPECT_EQ(s.front().y, 0.0);
    EXPECT_NEAR(s.front().yaw, 0.0, 1e-12);
    // The planar path is the 3-D path without its vertical part: shorter, not by much
    // for a handheld camera moving mostly horizontally.
    EXPECT_LT(report.path_length_m, t.PathLengthM()) << name;
    EXPECT_GT(report.path_length_m, 0.3 * t.PathLengthM()) << name;
  }
  // KITTI 00 (camera poses in the first camera frame): the imported ORB-SLAM2 and S-PTAM
  // streams follow the imported GT within a few metres over 3.7 km.
  const std::string times = base + "KITTI_00_gt_times.txt";
  const std::vector<VoSample> gt =
      ProjectToVoSamples(ReadKittiPoses(base + "KITTI_00_gt.txt", times), nullptr, "", Options());
  ImportReport gt_report;
  ProjectToVoSamples(ReadKittiPoses(base + "KITTI_00_gt.txt", times), nullptr, "", Options(),
                     &gt_report);
  EXPECT_GT(gt_report.path_length_m, 3600.0);  // a car on the ground: planar ~ 3-D path
  for (const std::string name : {"KITTI_00_ORB.txt", "KITTI_00_SPTAM.txt"}) {
    const std::vector<VoSample> s =
        ProjectToVoSamples(ReadKittiPoses(base + name, times), nullptr, "", Options());
    ASSERT_EQ(s.size(), gt.size());
    const double median = MedianDistance(s, gt);
    std::cout << name << ": median planar distance to GT " << median << " m\n";
    EXPECT_LT(median, 15.0) << name;
    // With the body convention (wrong for these files) the motion is vertical: far off.
    const std::vector<VoSample> wrong = ProjectToVoSamples(
        ReadKittiPoses(base + name, times), nullptr, "", Options(VoConvention::kBody));
    EXPECT_GT(MedianDistance(wrong, gt), 100.0) << name;
  }
}

#ifdef ROVAR_BINARY
using Result = testing::RovarResult;
using testing::RunRovar;

TEST(ImportVoCli, WritesVoCsvNextToAnExistingRecording) {
  TempDir dir;
  const std::string rec = dir.File("rec");
  WriteRecording(Recording{}, rec);  // an empty recording: meta, anchors, uwb
  const Trajectory3d t = CameraTrajectory(Walk(30), Eigen::Isometry3d::Identity());
  WriteFile(dir.File("vo.tum"), TumText(t));
  Result r = RunRovar("import-vo --tum " + dir.File("vo.tum") + " --agent p1 --out " + rec);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("wrote " + rec + "/vo.csv: 30 poses of agent p1"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("keypoints: default constant 570"), std::string::npos) << r.output;
  const Recording back = ReadRecording(rec);
  ASSERT_EQ(back.vo.size(), 30u);
  EXPECT_TRUE(std::filesystem::exists(rec + "/uwb.csv"));  // the rest is left alone
  const std::vector<VoSample> direct = ImportVo(dir.File("vo.tum"), "", Options());
  for (size_t k = 0; k < direct.size(); ++k) {
    EXPECT_EQ(back.vo[k].agent, "p1");
    EXPECT_NEAR(back.vo[k].x, direct[k].x, 1e-6);
    EXPECT_NEAR(back.vo[k].yaw, direct[k].yaw, 1e-6);
    EXPECT_EQ(back.vo[k].t_ns, direct[k].t_ns);
  }
  // A malformed file: one clear line naming file, line and column, exit status 1.
  WriteFile(dir.File("bad.tum"), "1.0 0 0 0 0 0 0 1\n1.1 0 0 0 0 0 x 1\n");
  r = RunRovar("import-vo --tum " + dir.File("bad.tum") + " --agent p1 --out " + rec);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("rovar import-vo: error: " + dir.File("bad.tum") + ":2:7 (qz)"),
            std::string::npos)
      << r.output;
  r = RunRovar("import-vo --tum " + dir.File("vo.tum") + " --agent p1 --out " + rec +
               " --convention optical");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("valid: camera"), std::string::npos) << r.output;
}

TEST(ImportVoCli, RealTrajectories) {
  if (!SharedDataAvailable(kEvo)) GTEST_SKIP() << "no shared data at " << SharedDataPath(kEvo);
  TempDir dir;
  const std::string base = SharedDataPath(kEvo) + "/";
  Result r =
      RunRovar("import-vo --tum " + base + "fr2_desk_ORB.txt --agent orb --out " + dir.File("orb"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("2893 poses"), std::string::npos) << r.output;
  r = RunRovar("import-vo --kitti " + base + "KITTI_00_SPTAM.txt --times " + base +
               "KITTI_00_gt_times.txt --agent sptam --out " + dir.File("sptam"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("4541 poses"), std::string::npos) << r.output;
  // V102.txt repeats times: strict by default, recoverable with the flag.
  r = RunRovar("import-vo --tum " + base + "V102.txt --agent v --out " + dir.File("v"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("V102.txt:433:1 (t)"), std::string::npos) << r.output;
  r = RunRovar("import-vo --tum " + base + "V102.txt --drop-repeated-times --agent v --out " +
               dir.File("v"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("dropped 4 TUM row(s)"), std::string::npos) << r.output;
  r = RunRovar("vo-drift --evo " + SharedDataPath(kEvo));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("fr2_desk ORB-SLAM2 RGB-D"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sim3"), std::string::npos) << r.output;
}
#endif

}  // namespace
}  // namespace rovar::vo
