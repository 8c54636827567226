// TUM trajectories: round trips, lenient separators, validation errors, the real TUM
// files of evo's test data.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "io/io_test_util.hpp"
#include "rovar/trajectory.hpp"

namespace rovar {
namespace {

using testing::Has;
using testing::ReadFile;
using testing::SharedDataAvailable;
using testing::SharedDataPath;
using testing::TempDir;
using testing::WriteFile;

std::string TumError(const std::string& text) {
  TempDir dir;
  WriteFile(dir.File("t.tum"), text);
  try {
    ReadTum(dir.File("t.tum"), "a");
  } catch (const DataError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no DataError for:\n" << text;
  return "";
}

Trajectory TwoAgentTrajectory(const std::string& agent, double offset) {
  Trajectory trajectory;
  trajectory.agent = agent;
  for (int i = 0; i < 20; ++i) {
    trajectory.points.push_back(MakePlanarPoint(1'000'000'000 + i * 33'333'333, offset + 0.1 * i,
                                                -0.05 * i, 1.2, -3.0 + 0.3 * i));
  }
  return trajectory;
}

TEST(Tum, PlanarPointAndYaw) {
  for (double yaw : {0.0, 0.5, -1.0, 3.0, -3.1}) {
    EXPECT_NEAR(MakePlanarPoint(0, 1, 2, 3, yaw).Yaw(), yaw, 1e-12);
  }
  const TrajectoryPoint p = MakePlanarPoint(5, 1, 2, 3, M_PI / 2);
  EXPECT_EQ(p.t_ns, 5);
  EXPECT_EQ(p.p_w_b, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR((p.q_w_b * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
}

TEST(Tum, WriteReadRoundTrip) {
  TempDir dir;
  const Trajectory original = TwoAgentTrajectory("p1", 0.0);
  WriteTum(original, dir.File("p1.tum"));
  const std::string text = ReadFile(dir.File("p1.tum"));
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "1.000000000 0.000000 0.000000 1.200000 0.000000 0.000000 -0.997495 0.070737");
  const Trajectory back = ReadTum(dir.File("p1.tum"), "p1");
  ASSERT_EQ(back.points.size(), original.points.size());
  for (size_t i = 0; i < back.points.size(); ++i) {
    EXPECT_EQ(back.points[i].t_ns, original.points[i].t_ns);
    EXPECT_NEAR((back.points[i].p_w_b - original.points[i].p_w_b).norm(), 0.0, 1e-6);
    EXPECT_NEAR(back.points[i].Yaw(), original.points[i].Yaw(), 2e-6);
    EXPECT_NEAR(back.points[i].q_w_b.norm(), 1.0, 1e-12);
  }
}

TEST(Tum, WriteAndReadTrajectoriesFolder) {
  TempDir dir;
  Trajectories trajectories;
  trajectories["p2"] = TwoAgentTrajectory("p2", 5.0);
  trajectories["p1"] = TwoAgentTrajectory("p1", 0.0);
  WriteTrajectories(trajectories, dir.File("est"));
  WriteFile(dir.File("est/notes.txt"), "not a trajectory\n");
  const Trajectories back = ReadTrajectories(dir.File("est"));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back.begin()->first, "p1");
  EXPECT_EQ(back.at("p2").agent, "p2");
  EXPECT_NEAR(back.at("p2").points[3].p_w_b.x(), 5.3, 1e-9);
  // A second write/read cycle agrees to the written precision. (It is not always
  // byte-identical: re-normalising a 6-decimal quaternion can move its last digit.)
  WriteTrajectories(back, dir.File("again"));
  const Trajectory again = ReadTum(dir.File("again/p2.tum"), "p2");
  for (size_t i = 0; i < again.points.size(); ++i) {
    EXPECT_EQ(again.points[i].t_ns, back.at("p2").points[i].t_ns);
    EXPECT_NEAR(again.points[i].q_w_b.angularDistance(back.at("p2").points[i].q_w_b), 0.0, 4e-6);
  }

  Trajectories bad;
  bad["../evil"] = {};
  EXPECT_THROW(WriteTrajectories(bad, dir.File("bad")), DataError);
  EXPECT_THROW(ReadTrajectories(dir.File("missing")), DataError);
}

TEST(Tum, CommentsBlankLinesCommasAndCrlf) {
  TempDir dir;
  WriteFile(dir.File("t.tum"),
            "\xEF\xBB\xBF# timestamp tx ty tz qx qy qz qw\r\n"
            "\r\n"
            "1305031102.160407 1.344379 0.627206 1.661754 0.658249 0.611043 -0.294444 -0.326553\r\n"
            "   # indented comment\n"
            "1305031102.194330,1.0,2.0,3.0,0,0,0,1\n"
            "1305031102.3, 1.0 ,2.0,\t3.0, 0, 0, 0.0001, 1.0002\n"
            "1.403715529412143469e+09\t0\t0\t0\t0\t0\t0\t1");
  const Trajectory t = ReadTum(dir.File("t.tum"), "x");
  ASSERT_EQ(t.points.size(), 4u);
  EXPECT_EQ(t.agent, "x");
  EXPECT_EQ(t.points[0].t_ns, 1305031102160407000);
  EXPECT_EQ(t.points[1].p_w_b, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(t.points[2].q_w_b.norm(), 1.0, 1e-12);  // normalised
  EXPECT_EQ(t.points[3].t_ns, 1403715529412143469);
}

TEST(Tum, ValidationErrors) {
  const std::string ok = "1.0 0 0 0 0 0 0 1\n";
  EXPECT_TRUE(
      Has(TumError(ok + "2.0 0 0 0 0 0 0.5 1\n"), ":2:8 (qw): quaternion norm 1.118034 is not 1"));
  EXPECT_TRUE(
      Has(TumError(ok + "0.5 0 0 0 0 0 0 1\n"), ":2:1 (t): time 0.500000000 not after previous"));
  EXPECT_TRUE(Has(TumError(ok + "1.0 0 0 0 0 0 0 1\n"), ":2:1 (t): time 1.000000000 not after"));
  EXPECT_TRUE(Has(TumError(ok + "2.0 0 0 0 0 0 1\n"),
                  ":2: expected 8 columns (t x y z qx qy qz qw), got 7"));
  EXPECT_TRUE(Has(TumError(ok + "2.0 0 0 0 0 0 0 1 5\n"), "got 9"));
  EXPECT_TRUE(Has(TumError(ok + "2.0 0 nan 0 0 0 0 1\n"), ":2:3 (y): expected a finite number"));
  EXPECT_TRUE(
      Has(TumError(ok + "2.0 0 0 zero 0 0 0 1\n"), ":2:4 (z): expected a number, got 'zero'"));
  EXPECT_TRUE(Has(TumError(ok + "-2.0 0 0 0 0 0 0 1\n"), ":2:1 (t): time must be >= 0"));
  EXPECT_TRUE(Has(TumError(ok + "2.0,,0,0,0,0,0,1\n"), ":2:2 (x): empty field"));
  EXPECT_TRUE(Has(TumError(ok + "2.0,0,0,0,0,0,0,1,\n"), ":2:9: empty field"));
  EXPECT_TRUE(Has(TumError(ok + ",2.0,0,0,0,0,0,0,1\n"), ":2:1 (t): empty field"));
  EXPECT_TRUE(Has(TumError("1 0 0 0 0 0 0 0\n"), ":1:8 (qw): quaternion norm 0.000000"));
  EXPECT_THROW(ReadTum("/nonexistent/x.tum", "a"), DataError);
}

TEST(Tum, EmptyFileIsAnEmptyTrajectory) {
  TempDir dir;
  WriteFile(dir.File("e.tum"), "# nothing yet\n");
  EXPECT_TRUE(ReadTum(dir.File("e.tum"), "a").points.empty());
}

// The TUM-format files of evo's test data (NOTES.md there lists the formats; KITTI and
// EuRoC files are left out).
TEST(Tum, ReadsRealTumFilesFromEvo) {
  const std::string base = "MichaelGrupp+evo/test/data/";
  if (!SharedDataAvailable(base)) GTEST_SKIP() << "no shared data at " << SharedDataPath(base);
  const std::pair<const char*, size_t> files[] = {
      {"fr2_desk_ORB.txt", 2893},
      {"fr2_desk_ORB_kf_mono.txt", 157},
      {"freiburg1_xyz-groundtruth.txt", 3000},
      {"freiburg1_xyz-rgbdslam.txt", 788},
      {"freiburg1_xyz-rgbdslam_drift.txt", 788},
      {"freiburg1_xyz-rgbdslam_drift_short.txt", 40},
      {"freiburg1_xyz-ORB_kf_mono.txt", 32},
      {"georeferenced.tum", 1000},
  };
  for (const auto& [name, rows] : files) {
    SCOPED_TRACE(name);
    const Trajectory t = ReadTum(SharedDataPath(base + name), "a");
    EXPECT_EQ(t.points.size(), rows);
    for (const TrajectoryPoint& p : t.points) ASSERT_NEAR(p.q_w_b.norm(), 1.0, 1e-12);
  }
  const Trajectory fr1 = ReadTum(SharedDataPath(base + "freiburg1_xyz-groundtruth.txt"), "a");
  EXPECT_EQ(fr1.points[0].t_ns, 1305031098665900000);
  EXPECT_NEAR(fr1.points[0].p_w_b.x(), 1.3563, 1e-12);
  const Trajectory geo = ReadTum(SharedDataPath(base + "georeferenced.tum"), "a");
  EXPECT_EQ(geo.points[0].t_ns, 1706282470098386526);
  EXPECT_NEAR(geo.points[0].p_w_b.y(), 5.429380172093272209e+06, 1e-6);
}

// Two of evo's TUM files repeat a timestamp; times must strictly increase, so reading
// them fails and names the repeated line.
TEST(Tum, RealFilesWithRepeatedTimestampsAreRejected) {
  const std::string base = "MichaelGrupp+evo/test/data/";
  if (!SharedDataAvailable(base)) GTEST_SKIP() << "no shared data at " << SharedDataPath(base);
  const std::pair<const char*, const char*> files[] = {
      {"V102.txt", "V102.txt:433:1 (t): time 1403715572.212143183 not after previous"},
      {"fr2_desk_groundtruth.txt",
       "fr2_desk_groundtruth.txt:10863:1 (t): time 1311868229.576000000"},
  };
  for (const auto& [name, message] : files) {
    try {
      ReadTum(SharedDataPath(base + name), "a");
      ADD_FAILURE() << name << " read without error";
    } catch (const DataError& e) {
      EXPECT_TRUE(Has(e.what(), message));
    }
  }
  // KITTI poses (12 columns) are not TUM: a clear error, not garbage.
  EXPECT_THROW(ReadTum(SharedDataPath(base + "KITTI_00_gt.txt"), "a"), DataError);
}

}  // namespace
}  // namespace rovar
