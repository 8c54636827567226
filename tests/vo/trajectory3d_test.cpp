// 3-D trajectory readers (rovar/vo/trajectory3d.hpp) and the TUM repeated-time recovery
// (rovar::TumReadOptions): synthetic files with known content, malformed lines with
// their file/line/column, and the real files of evo's test data.

#include "rovar/vo/trajectory3d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rovar/error.hpp"
#include "rovar/trajectory.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::vo {
namespace {

using testing::SharedDataAvailable;
using testing::SharedDataPath;
using testing::TempDir;
using testing::WriteFile;

const std::string kEvo = "MichaelGrupp+evo/test/data";

// Runs `read` and returns the DataError it throws (fails the test when none).
template <typename F>
DataError ErrorOf(F read) {
  try {
    read();
  } catch (const DataError& e) {
    return e;
  }
  ADD_FAILURE() << "no DataError";
  return DataError("none");
}

// ---- TUM: drop_repeated_times ------------------------------------------------------

const char kRepeatedTum[] =
    "# t x y z qx qy qz qw\n"
    "1.0 0 0 0 0 0 0 1\n"
    "1.5 1 0 0 0 0 0 1\n"
    "1.5 9 9 9 0 0 0 1\n"  // line 4: repeats 1.5, other pose
    "1.5 8 8 8 0 0 0 1\n"  // line 5: again
    "2.0 2 0 0 0 0 0 1\n";

TEST(TumReadOptions, StrictByDefault) {
  TempDir dir;
  WriteFile(dir.File("r.tum"), kRepeatedTum);
  const DataError e = ErrorOf([&] { ReadTum(dir.File("r.tum"), "a"); });
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.column(), 1);
  // The options overload with default options is the same strict reader.
  TumReadReport report;
  const DataError e2 = ErrorOf([&] { ReadTum(dir.File("r.tum"), "a", TumReadOptions{}, &report); });
  EXPECT_EQ(e2.line(), 4);
}

TEST(TumReadOptions, DropsRepeatedTimesKeepingTheFirstAndReportsEachRow) {
  TempDir dir;
  WriteFile(dir.File("r.tum"), kRepeatedTum);
  TumReadOptions options;
  options.drop_repeated_times = true;
  TumReadReport report;
  const Trajectory t = ReadTum(dir.File("r.tum"), "a", options, &report);
  ASSERT_EQ(t.points.size(), 3u);
  EXPECT_EQ(t.points[1].t_ns, 1'500'000'000);
  EXPECT_EQ(t.points[1].p_w_b.x(), 1.0);  // the first row of the run is kept
  EXPECT_EQ(report.rows_read, 3);
  EXPECT_EQ(report.rows_dropped, 2);
  ASSERT_EQ(report.messages.size(), 2u);
  EXPECT_EQ(report.messages[0].rfind(dir.File("r.tum") + ":4:1 (t): dropped", 0), 0u)
      << report.messages[0];
  EXPECT_EQ(report.messages[1].rfind(dir.File("r.tum") + ":5:1 (t): dropped", 0), 0u)
      << report.messages[1];
}

TEST(TumReadOptions, OtherErrorsStayErrors) {
  TempDir dir;
  TumReadOptions options;
  options.drop_repeated_times = true;
  // A time that goes backwards.
  WriteFile(dir.File("b.tum"), "1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 0 1\n1.5 0 0 0 0 0 0 1\n");
  EXPECT_EQ(ErrorOf([&] { ReadTum(dir.File("b.tum"), "a", options); }).line(), 3);
  // A repeated row is still validated before it is dropped.
  WriteFile(dir.File("q.tum"), "1.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 2\n");
  const DataError e = ErrorOf([&] { ReadTum(dir.File("q.tum"), "a", options); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.column(), 8);
}

TEST(TumReadOptions, RealFilesWithRepeatedTimes) {
  if (!SharedDataAvailable(kEvo)) GTEST_SKIP() << "no shared data at " << SharedDataPath(kEvo);
  TumReadOptions options;
  options.drop_repeated_times = true;
  struct Case {
    std::string file;
    int rows;
    std::vector<int> lines;
  };
  // V102.txt repeats four times (the strict reader stops at the first, line 433).
  for (const Case& c : {Case{"V102.txt", 803, {433, 684, 736, 788}},
                        Case{"fr2_desk_groundtruth.txt", 20956, {10863}}}) {
    TumReadReport report;
    const Trajectory3d t = ReadTum3d(SharedDataPath(kEvo + "/" + c.file), options, &report);
    EXPECT_EQ(static_cast<int>(t.size()), c.rows) << c.file;
    EXPECT_EQ(report.rows_read, c.rows);
    ASSERT_EQ(report.rows_dropped, static_cast<int>(c.lines.size())) << c.file;
    for (size_t k = 0; k < c.lines.size(); ++k) {
      EXPECT_NE(report.messages[k].find(c.file + ":" + std::to_string(c.lines[k]) + ":1"),
                std::string::npos)
          << report.messages[k];
    }
  }
}

// ---- KITTI ---------------------------------------------------------------------------

// A pose line: rotation about z by `yaw`, translation t.
std::string KittiLine(double yaw, double x, double y, double z) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  char line[256];
  std::snprintf(line, sizeof(line), "%.9f %.9f 0 %.6f %.9f %.9f 0 %.6f 0 0 1 %.6f\n", c, -s, x, s,
                c, y, z);
  return line;
}

TEST(KittiPoses, ReadsPosesAndTimes) {
  TempDir dir;
  WriteFile(dir.File("p.txt"), KittiLine(0, 0, 0, 0) + KittiLine(0.5, 1, 2, 3) + "\n");
  WriteFile(dir.File("t.txt"), "0.000000e+00\r\n1.037359e-01\r\n");
  const Trajectory3d t = ReadKittiPoses(dir.File("p.txt"), dir.File("t.txt"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.poses[0].t_ns, 0);
  EXPECT_EQ(t.poses[1].t_ns, 103'735'900);
  EXPECT_NEAR((t.poses[1].T_w_b.translation() - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 1e-9);
  const Eigen::Matrix3d r = t.poses[1].T_w_b.linear();
  EXPECT_NEAR(std::atan2(r(1, 0), r(0, 0)), 0.5, 1e-8);
  EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(t.PathLengthM(), std::sqrt(14.0), 1e-9);
  EXPECT_NEAR(t.DurationS(), 0.1037359, 1e-12);
}

TEST(KittiPoses, MalformedLinesNameFileLineAndColumn) {
  TempDir dir;
  const std::string p = dir.File("p.txt"), times = dir.File("t.txt");
  WriteFile(times, "0\n0.1\n0.2\n");
  // Too few numbers on line 2.
  WriteFile(p, KittiLine(0, 0, 0, 0) + "1 0 0 0 0 1 0 0 0 0 1\n");
  DataError e = ErrorOf([&] { ReadKittiPoses(p, times); });
  EXPECT_EQ(e.file(), p);
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(e.message().find("expected 12 numbers"), std::string::npos) << e.what();
  // A non-number in column 4.
  WriteFile(p, KittiLine(0, 0, 0, 0) + "1 0 0 x 0 1 0 0 0 0 1 0\n");
  e = ErrorOf([&] { ReadKittiPoses(p, times); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.column(), 4);
  // Not a rotation (a scaled matrix).
  WriteFile(p, "2 0 0 0 0 2 0 0 0 0 2 0\n");
  e = ErrorOf([&] { ReadKittiPoses(p, times); });
  EXPECT_EQ(e.line(), 1);
  EXPECT_NE(e.message().find("not proper"), std::string::npos) << e.what();
  // A reflection.
  WriteFile(p, "1 0 0 0 0 1 0 0 0 0 -1 0\n");
  EXPECT_EQ(ErrorOf([&] { ReadKittiPoses(p, times); }).line(), 1);
  // A blank line inside.
  WriteFile(p, KittiLine(0, 0, 0, 0) + "\n" + KittiLine(0, 1, 0, 0));
  EXPECT_EQ(ErrorOf([&] { ReadKittiPoses(p, times); }).line(), 3);
}

TEST(KittiPoses, TimesMustMatchThePoses) {
  TempDir dir;
  const std::string p = dir.File("p.txt"), times = dir.File("t.txt");
  WriteFile(p, KittiLine(0, 0, 0, 0) + KittiLine(0, 1, 0, 0) + KittiLine(0, 2, 0, 0));
  WriteFile(times, "0\n0.1\n");  // one short
  DataError e = ErrorOf([&] { ReadKittiPoses(p, times); });
  EXPECT_EQ(e.file(), p);
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(e.message().find("no time"), std::string::npos) << e.what();
  WriteFile(times, "0\n0.1\n0.2\n0.3\n");  // one too many
  e = ErrorOf([&] { ReadKittiPoses(p, times); });
  EXPECT_EQ(e.file(), times);
  EXPECT_EQ(e.line(), 4);
  WriteFile(times, "0\n0.2\n0.1\n");  // backwards
  e = ErrorOf([&] { ReadKittiPoses(p, times); });
  EXPECT_EQ(e.file(), times);
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 1);
  WriteFile(times, "0\n0.1 7\n0.2\n");  // two fields
  EXPECT_EQ(ErrorOf([&] { ReadKittiPoses(p, times); }).line(), 2);
  WriteFile(times, "0\nabc\n0.2\n");
  e = ErrorOf([&] { ReadKittiPoses(p, times); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.field(), "t");
  EXPECT_THROW(ReadKittiPoses(p, dir.File("absent.txt")), DataError);
}

// ---- EuRoC ---------------------------------------------------------------------------

const char kEurocHeader[] =
    "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
    "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
    "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
    "b_a_RS_S_z [m s^-2]\n";
const char kEurocRow1[] = "1403715524907143168,0.5,2.0,0.9,1,0,0,0,0,0,0,0,0,0,0,0,0\n";
// A rotation of 90 degrees about z: q = (w, x, y, z) = (cos 45, 0, 0, sin 45).
const char kEurocRow2[] =
    "1403715524912143104,0.6,2.0,0.9,0.7071067811865476,0,0,0.7071067811865476,0,0,0,0,0,0,0,0,"
    "0\n";

TEST(EurocGroundTruth, ReadsStateCsv) {
  TempDir dir;
  WriteFile(dir.File("gt.csv"), std::string(kEurocHeader) + kEurocRow1 + kEurocRow2);
  const Trajectory3d t = ReadEurocGroundTruth(dir.File("gt.csv"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.poses[0].t_ns, 1403715524907143168);
  EXPECT_EQ(t.poses[1].t_ns, 1403715524912143104);
  EXPECT_NEAR((t.poses[1].T_w_b.translation() - Eigen::Vector3d(0.6, 2.0, 0.9)).norm(), 0, 1e-12);
  // q is w first: body x maps to world y.
  EXPECT_NEAR(
      (t.poses[1].T_w_b.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0,
      1e-12);
  // The 8-column pose csv too.
  WriteFile(dir.File("pose.csv"),
            "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y "
            "[],q_RS_z []\n10,1,2,3,1,0,0,0\n20,1,2,3,1,0,0,0\n");
  EXPECT_EQ(ReadEurocGroundTruth(dir.File("pose.csv")).size(), 2u);
}

TEST(EurocGroundTruth, MalformedLinesNameFileLineAndColumn) {
  TempDir dir;
  const std::string path = dir.File("gt.csv");
  WriteFile(path, std::string(kEurocRow1));  // no header
  EXPECT_EQ(ErrorOf([&] { ReadEurocGroundTruth(path); }).line(), 1);
  WriteFile(path, std::string(kEurocHeader) + kEurocRow1 + "1403715524912143104,0.6,2.0\n");
  DataError e = ErrorOf([&] { ReadEurocGroundTruth(path); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(e.message().find("expected 17 columns"), std::string::npos) << e.what();
  std::string bad = kEurocRow2;
  bad.replace(bad.find("0.6"), 3, "0.x");
  WriteFile(path, std::string(kEurocHeader) + kEurocRow1 + bad);
  e = ErrorOf([&] { ReadEurocGroundTruth(path); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 2);
  EXPECT_EQ(e.field(), "p_RS_R_x [m]");
  // A quaternion far from unit norm.
  WriteFile(path, std::string(kEurocHeader) +
                      "1403715524907143168,0.5,2.0,0.9,2,0,0,0,0,0,0,0,0,0,0,0,0\n");
  e = ErrorOf([&] { ReadEurocGroundTruth(path); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.column(), 5);
  // A time written in seconds instead of ns, and times that do not increase.
  WriteFile(path,
            std::string(kEurocHeader) + "1403715524.9,0.5,2.0,0.9,1,0,0,0,0,0,0,0,0,0,0,0,0\n");
  EXPECT_EQ(ErrorOf([&] { ReadEurocGroundTruth(path); }).column(), 1);
  WriteFile(path, std::string(kEurocHeader) + kEurocRow2 + kEurocRow1);
  EXPECT_EQ(ErrorOf([&] { ReadEurocGroundTruth(path); }).line(), 3);
  // An empty field.
  std::string empty = kEurocRow1;
  empty.replace(empty.find(",2.0,"), 5, ",,");
  WriteFile(path, std::string(kEurocHeader) + empty);
  e = ErrorOf([&] { ReadEurocGroundTruth(path); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.column(), 3);
}

// ---- the real files ------------------------------------------------------------------

TEST(Trajectory3d, ReadsTheRealFilesOfEvo) {
  if (!SharedDataAvailable(kEvo)) GTEST_SKIP() << "no shared data at " << SharedDataPath(kEvo);
  const std::string base = SharedDataPath(kEvo) + "/";
  const std::string times = base + "KITTI_00_gt_times.txt";
  for (const std::string name : {"KITTI_00_gt.txt", "KITTI_00_ORB.txt", "KITTI_00_SPTAM.txt"}) {
    const Trajectory3d t = ReadKittiPoses(base + name, times);
    EXPECT_EQ(t.size(), 4541u) << name;
    EXPECT_NEAR(t.DurationS(), 470.5816, 1e-3) << name;
    EXPECT_GT(t.PathLengthM(), 3600.0) << name;  // KITTI 00 is ~3.7 km
    EXPECT_LT(t.PathLengthM(), 3800.0) << name;
  }
  const Trajectory3d euroc = ReadEurocGroundTruth(base + "V102_groundtruth.csv");
  EXPECT_EQ(euroc.size(), 16702u);
  EXPECT_EQ(euroc.poses.front().t_ns, 1403715524907143168);
  EXPECT_EQ(euroc.poses.back().t_ns, 1403715608412143104);
  EXPECT_GT(euroc.PathLengthM(), 60.0);
  const Trajectory3d orb = ReadTum3d(base + "fr2_desk_ORB.txt");
  EXPECT_EQ(orb.size(), 2893u);
  EXPECT_EQ(orb.source, base + "fr2_desk_ORB.txt");
  // TUM files are not KITTI files: 8 columns, not 12.
  EXPECT_THROW(ReadKittiPoses(base + "fr2_desk_ORB.txt", times), DataError);
}

}  // namespace
}  // namespace rovar::vo
