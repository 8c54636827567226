// Dataset importers (include/rovar/io/importers.hpp): exact parsers, bookkeeping and
// errors on small hand-made folders, then each importer on the real data in
// ../shared/data (skipped when absent): agents, anchors, counts, time order, the median
// range bias of NOTES.md, the LIAS quaternion order and clock offset from the data, and
// write -> strict read round trips.

#include "rovar/io/importers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>

#include "io/import_common.hpp"
#include "rovar/error.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::io {
namespace {

using rovar::testing::SharedDataAvailable;
using rovar::testing::SharedDataPath;
using rovar::testing::TempDir;
using rovar::testing::WriteFile;

constexpr const char* kRcv = "cjhhalla+RCV_uwb_dataset";
constexpr const char* kLias =
    "LIAS-CUHKSZ+Efficient-Pose-Estimation-via-UWB-measurements/Planar_Dataset/Dynamic";
constexpr const char* kCucu = "cucudasluv+UWB-dataset/Dynamic_measurements";

#define SKIP_WITHOUT(relative)                                           \
  if (!SharedDataAvailable(relative)) {                                  \
    GTEST_SKIP() << "real data not found: " << SharedDataPath(relative); \
  }

// ---- helpers ------------------------------------------------------------------------

struct Spread {
  int count = 0;
  double median = 0.0;
  double mad = 0.0;  // median absolute deviation from the median
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

Spread SpreadOf(const std::vector<double>& values) {
  Spread s;
  s.count = static_cast<int>(values.size());
  s.median = Median(values);
  std::vector<double> dev;
  for (double v : values) dev.push_back(std::abs(v - s.median));
  s.mad = Median(dev);
  return s;
}

// Linear GT interpolation per agent; false outside the span or across a gap > 0.2 s.
class GtLookup {
 public:
  explicit GtLookup(const Recording& rec) {
    for (const GtSample& s : rec.gt) by_agent_[s.agent].push_back(&s);
  }
  bool At(const std::string& agent, int64_t t_ns, Eigen::Vector3d* p) const {
    const auto found = by_agent_.find(agent);
    if (found == by_agent_.end()) return false;
    const auto& v = found->second;
    auto it = std::lower_bound(v.begin(), v.end(), t_ns,
                               [](const GtSample* s, int64_t t) { return s->t_ns < t; });
    if (it == v.end() || it == v.begin()) return false;
    const GtSample* a = *(it - 1);
    const GtSample* b = *it;
    if (b->t_ns - a->t_ns > 200'000'000 || !a->z || !b->z) return false;
    const double w = static_cast<double>(t_ns - a->t_ns) / static_cast<double>(b->t_ns - a->t_ns);
    *p = Eigen::Vector3d(a->x, a->y, *a->z) +
         w * Eigen::Vector3d(b->x - a->x, b->y - a->y, *b->z - *a->z);
    return true;
  }

 private:
  std::map<std::string, std::vector<const GtSample*>> by_agent_;
};

// range - |p_tag(t) - p_anchor| over the ranges with GT.
Spread RangeBias(const Recording& rec) {
  const GtLookup gt(rec);
  std::vector<double> residuals;
  for (const UwbRange& r : rec.uwb) {
    Eigen::Vector3d p;
    if (!gt.At(r.agent, r.t_ns, &p)) continue;
    residuals.push_back(r.range_m - (p - rec.FindAnchor(r.anchor)->p_w_anchor).norm());
  }
  return SpreadOf(residuals);
}

// Structure every imported recording must have (what ReadRecording will check, and
// more): known anchors, t >= 0, UWB non-decreasing and GT strictly increasing per agent.
void ExpectWellFormed(const Recording& rec,
                      const std::vector<std::string>& agents,
                      size_t anchors) {
  EXPECT_EQ(rec.meta.agents, agents);
  EXPECT_EQ(rec.Agents(), agents);
  EXPECT_EQ(rec.anchors.size(), anchors);
  std::map<std::string, int64_t> last_uwb, last_gt;
  for (const UwbRange& r : rec.uwb) {
    ASSERT_NE(rec.FindAnchor(r.anchor), nullptr) << r.anchor;
    ASSERT_GE(r.t_ns, 0);
    ASSERT_GT(r.range_m, 0.0);
    if (last_uwb.count(r.agent)) {
      ASSERT_GE(r.t_ns, last_uwb[r.agent]);
    }
    last_uwb[r.agent] = r.t_ns;
  }
  for (const GtSample& s : rec.gt) {
    ASSERT_GE(s.t_ns, 0);
    ASSERT_TRUE(s.z.has_value());
    if (last_gt.count(s.agent)) {
      ASSERT_GT(s.t_ns, last_gt[s.agent]);
    }
    last_gt[s.agent] = s.t_ns;
  }
  int64_t first = rec.uwb.empty() ? 0 : rec.uwb.front().t_ns;
  for (const GtSample& s : rec.gt) first = std::min(first, s.t_ns);
  EXPECT_EQ(first, 0) << "t = 0 at the earliest row";
}

// WriteRecording -> strict ReadRecording gives the same streams.
void ExpectRoundTrip(const Recording& rec) {
  TempDir dir;
  WriteRecording(rec, dir.path());
  const Recording back = ReadRecording(dir.path());
  EXPECT_EQ(back.meta, rec.meta);
  ASSERT_EQ(back.anchors.size(), rec.anchors.size());
  ASSERT_EQ(back.uwb.size(), rec.uwb.size());
  ASSERT_EQ(back.gt.size(), rec.gt.size());
  for (size_t i = 0; i < rec.uwb.size(); ++i) {
    ASSERT_EQ(back.uwb[i].t_ns, rec.uwb[i].t_ns) << i;
    ASSERT_EQ(back.uwb[i].agent, rec.uwb[i].agent) << i;
    ASSERT_EQ(back.uwb[i].anchor, rec.uwb[i].anchor) << i;
    ASSERT_NEAR(back.uwb[i].range_m, rec.uwb[i].range_m, 1e-6) << i;
    ASSERT_EQ(back.uwb[i].rx_power_dbm.has_value(), rec.uwb[i].rx_power_dbm.has_value()) << i;
  }
  for (size_t i = 0; i < rec.gt.size(); ++i) {
    ASSERT_EQ(back.gt[i].t_ns, rec.gt[i].t_ns) << i;
    ASSERT_NEAR(back.gt[i].x, rec.gt[i].x, 1e-6) << i;
  }
}

int Skipped(const ImportReport& report, const std::string& file, const std::string& reason) {
  const auto f = report.files.find(file);
  if (f == report.files.end()) return -1;
  const auto r = f->second.skipped.find(reason);
  return r == f->second.skipped.end() ? 0 : r->second;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const DataError& e) {
    return e.what();
  }
  return "(no error)";
}

// ---- exact parsers ------------------------------------------------------------------

TEST(ImportParsers, DateTimeIsExactNaiveTime) {
  int64_t t = 0;
  std::string error;
  ASSERT_TRUE(import::ParseDateTimeNs("1970-01-01 00:00:00", &t, &error)) << error;
  EXPECT_EQ(t, 0);
  ASSERT_TRUE(import::ParseDateTimeNs("2024-06-09 19:39:13.438740", &t, &error)) << error;
  EXPECT_EQ(t, 1717961953438740000);  // as if UTC
  ASSERT_TRUE(import::ParseDateTimeNs("2022-08-15 9:42:24.766", &t, &error)) << error;
  int64_t t2 = 0;
  ASSERT_TRUE(import::ParseDateTimeNs("2022-08-15T09:42:24.766000001", &t2, &error)) << error;
  EXPECT_EQ(t2 - t, 1);
  ASSERT_TRUE(import::ParseDateTimeNs("2024-02-29 23:59:59.9", &t, &error)) << error;
  for (const char* bad :
       {"2023-02-29 00:00:00", "2024-06-09 24:00:00", "2024-13-01 00:00:00", "2024-06-09 19:39",
        "2024-06-09 19:39:13.", "2024-06-09 19:39:13.1234567891", "2024-06-09  19:39:13",
        "24-06-09 19:39:13", "2024-06-09 19:39:13x"}) {
    EXPECT_FALSE(import::ParseDateTimeNs(bad, &t, &error)) << bad;
  }
}

TEST(ImportParsers, DecimalIntegerFromItsDigits) {
  int64_t v = 0;
  std::string error;
  ASSERT_TRUE(import::ParseDecimalInteger("1.7345014855003267e+18", &v, &error)) << error;
  EXPECT_EQ(v, 1734501485500326700);
  ASSERT_TRUE(import::ParseDecimalInteger("1734501485318454633", &v, &error)) << error;
  EXPECT_EQ(v, 1734501485318454633);
  ASSERT_TRUE(import::ParseDecimalInteger("2.5", &v, &error));
  EXPECT_EQ(v, 3);
  ASSERT_TRUE(import::ParseDecimalInteger("15e-1", &v, &error));
  EXPECT_EQ(v, 2);
  ASSERT_TRUE(import::ParseDecimalInteger("-42", &v, &error));
  EXPECT_EQ(v, -42);
  for (const char* bad : {"", "e5", "1e", "1.5.2", "abc", "1e19", "9223372036854775808"}) {
    EXPECT_FALSE(import::ParseDecimalInteger(bad, &v, &error)) << bad;
  }
}

// ---- hand-made folders --------------------------------------------------------------

// An RCV-like sequence: two anchors, a duplicate row, a repeated time with another
// value, a negative range, rows out of order, and a GT row before every UWB row.
void WriteTinyRcv(const TempDir& dir, const std::string& extra_row = "") {
  WriteFile(dir.File("anchor.yaml"),
            "anchor1:\n  - position:\n      data: [1.0, 0.0, 0.5]\n  - orientation:\n"
            "      data: [0, 0, 0, 1]\n"
            "anchor2:\n  - position:\n      data: [0.0, 2.0, 0.5]\n  - orientation:\n"
            "      data: [0, 0, 0, 1]\n");
  const std::string header =
      "Time,Address,Range,Rxpower,Position X,Position Y,Position Z,Orientation X,"
      "Orientation Y,Orientation Z,Orientation W\n";
  WriteFile(dir.File("anchor_1.csv"),
            header + "2024-06-09 10:00:01.200000,81,1.20,-70.5,0,0,0,0,0,0,1\n" +
                "2024-06-09 10:00:01.000000,81,1.10,-70.0,0,0,0,0,0,0,1\n" +
                "2024-06-09 10:00:01.000000,81,1.10,-70.0,0,0,0,0,0,0,1\n" +
                "2024-06-09 10:00:01.000000,81,1.15,-70.0,0,0,0,0,0,0,1\n" +
                "2024-06-09 10:00:01.400000,81,-12.6,-70.0,0,0,0,0,0,0,1\n" + extra_row);
  WriteFile(dir.File("anchor_2.csv"),
            header + "2024-06-09 10:00:01.100000,82,2.10,-80.0,0,0,0,0,0,0,1\n");
  WriteFile(dir.File("gt.csv"),
            "Time,Position X,Position Y,Position Z,Orientation X,Orientation Y,Orientation Z,"
            "Orientation W\n"
            "2024-06-09 10:00:00.500000,0,0,0.5,0,0,0,1\n"
            "2024-06-09 10:00:01.500000,0,0,0.5,0,0,0,1\n");
}

TEST(ImportParsers, NumberedNames) {
  using import::NumberedName;
  EXPECT_EQ(NumberedName("anchor_12.csv", "anchor_", ".csv", 1, 9), 12);
  EXPECT_EQ(NumberedName("A0007.csv", "A", ".csv", 1, 4), 7);
  EXPECT_EQ(NumberedName("anchor9", "anchor", "", 1, 2, true), 9);
  EXPECT_FALSE(NumberedName("anchor09", "anchor", "", 1, 2, true)) << "leading zero";
  EXPECT_FALSE(NumberedName("anchor100", "anchor", "", 1, 2, true)) << "three digits";
  EXPECT_FALSE(NumberedName("anchor_.csv", "anchor_", ".csv", 1, 9)) << "no digits";
  EXPECT_FALSE(NumberedName("anchor_1x.csv", "anchor_", ".csv", 1, 9));
  EXPECT_FALSE(NumberedName("A12345.csv", "A", ".csv", 1, 4));
  EXPECT_FALSE(NumberedName("B12.csv", "A", ".csv", 1, 4));
  EXPECT_FALSE(NumberedName("A12.txt", "A", ".csv", 1, 4));
  EXPECT_FALSE(NumberedName("A", "A", ".csv", 1, 4));
}

TEST(ImportRcv, TinyFolderBookkeeping) {
  TempDir dir;
  WriteTinyRcv(dir);
  ImportReport report;
  const Recording rec = ImportRcv(dir.path(), {}, &report);
  ExpectWellFormed(rec, {"drone"}, 2);
  ASSERT_EQ(rec.uwb.size(), 3u);            // a1 at 1.0 (first kept) and 1.2, a2 at 1.1
  EXPECT_EQ(rec.uwb[0].t_ns, 500'000'000);  // t = 0 at the GT row 10:00:00.5
  EXPECT_EQ(rec.uwb[0].anchor, "a1");
  EXPECT_DOUBLE_EQ(rec.uwb[0].range_m, 1.10);
  EXPECT_DOUBLE_EQ(*rec.uwb[0].rx_power_dbm, -70.0);
  EXPECT_FALSE(rec.uwb[0].cir_power.has_value());
  EXPECT_EQ(rec.uwb[1].anchor, "a2");
  EXPECT_EQ(rec.uwb[2].t_ns, 700'000'000);
  EXPECT_EQ(rec.gt.size(), 2u);
  EXPECT_EQ(rec.meta.source, "rcv/" + std::filesystem::path(dir.path()).filename().string());
  EXPECT_FALSE(rec.meta.tag_height_m.has_value());
  EXPECT_EQ(report.files.at("anchor_1.csv").rows_read, 5);
  EXPECT_EQ(report.files.at("anchor_1.csv").kept, 2);
  EXPECT_EQ(Skipped(report, "anchor_1.csv", import::kReasonDuplicate), 1);
  EXPECT_EQ(Skipped(report, "anchor_1.csv", import::kReasonRepeatedKey), 1);
  EXPECT_EQ(Skipped(report, "anchor_1.csv", import::kReasonNonPositive), 1);
  EXPECT_EQ(report.TotalSkipped(), 3);
  EXPECT_EQ(report.TotalKept(), 5);
  const std::string text = FormatImportReport(report);
  EXPECT_NE(text.find("anchor_1.csv: 5 rows read, 2 kept, 3 skipped"), std::string::npos) << text;
  ExpectRoundTrip(rec);
}

TEST(ImportRcv, ParseErrorsNameFileLineColumn) {
  {
    TempDir dir;
    WriteTinyRcv(dir, "2024-06-09 10:00:01.600000,81,1.2x,-70.0,0,0,0,0,0,0,1\n");
    const std::string error = ErrorOf([&] { ImportRcv(dir.path()); });
    EXPECT_NE(error.find("anchor_1.csv:7:3 (Range)"), std::string::npos) << error;
  }
  {
    TempDir dir;
    WriteTinyRcv(dir, "2024-06-09 10:00:01.600000,82,1.2,-70.0,0,0,0,0,0,0,1\n");
    const std::string error = ErrorOf([&] { ImportRcv(dir.path()); });
    EXPECT_NE(error.find("anchor_1.csv:7:2 (Address)"), std::string::npos) << error;
  }
  {
    TempDir dir;
    WriteTinyRcv(dir, "2024-06-31 10:00:01.600000,81,1.2,-70.0,0,0,0,0,0,0,1\n");
    const std::string error = ErrorOf([&] { ImportRcv(dir.path()); });
    EXPECT_NE(error.find("anchor_1.csv:7:1 (Time)"), std::string::npos) << error;
  }
  {
    TempDir dir;
    WriteTinyRcv(dir, "2024-06-09 10:00:01.600000,81,1.2\n");
    const std::string error = ErrorOf([&] { ImportRcv(dir.path()); });
    EXPECT_NE(error.find("anchor_1.csv:7"), std::string::npos) << error;
    EXPECT_NE(error.find("expected 11 columns"), std::string::npos) << error;
  }
  {
    TempDir dir;
    WriteTinyRcv(dir);
    WriteFile(dir.File("anchor.yaml"), "anchor1:\n  - position:\n      data: [1.0, 0.0]\n");
    const std::string error = ErrorOf([&] { ImportRcv(dir.path()); });
    EXPECT_NE(error.find("anchor.yaml:"), std::string::npos) << error;
  }
  {
    TempDir dir;
    WriteTinyRcv(dir);
    std::filesystem::remove(dir.File("gt.csv"));
    const std::string error = ErrorOf([&] { ImportRcv(dir.path()); });
    EXPECT_NE(error.find("missing file gt.csv"), std::string::npos) << error;
  }
}

TEST(ImportRegistry, KindsOptionsAndRuns) {
  EXPECT_EQ(ImportKinds(),
            (std::vector<std::string>{"rcv", "lias", "cucudasluv", "librsf", "ntuviral", "isas"}));
  const std::string unknown = ErrorOf([] { ImportDataset("euroc", "/nonexistent", {}); });
  EXPECT_NE(unknown.find("rcv, lias, cucudasluv"), std::string::npos) << unknown;

  ImportOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.lias_orientation = "xyzw";
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(ErrorOf([&] { ImportDataset("lias", "/nonexistent", options); }).find("ImportOptions"),
            std::string::npos);

  TempDir dir;
  WriteFile(dir.File("motion_capture_dynamic_exp_slow.csv"), "time,x,y,z,rotation,,,\n");
  ImportOptions lias;
  lias.run = "slow";
  const std::string slow = ErrorOf([&] { ImportLias(dir.path(), lias); });
  EXPECT_NE(slow.find("UWB_dynamic_exp_slow.csv"), std::string::npos) << slow;
  EXPECT_NE(slow.find("not in this snapshot"), std::string::npos) << slow;
  lias.run = "";
  EXPECT_NE(ErrorOf([&] { ImportLias(dir.path(), lias); }).find("fast or mid"), std::string::npos);
}

// A LIAS-like run: two UWB rows (one empty and one zero value), mocap at yaw 90 degrees
// (c1 = cos 45, c2 = sin 45) with a repeated time.
TEST(ImportLias, TinyFolderGeometryAndCounts) {
  TempDir dir;
  std::string uwb;
  for (int row = 0; row < 2; ++row) {
    uwb += row == 0 ? "2022-08-15 9:42:24.000" : "2022-08-15 9:42:24.010";
    for (int i = 0; i < 24; ++i) {
      // Row 0: a7-t1 is 0 and a7-t2 empty.
      uwb += row == 0 && i == 23 ? "," : row == 0 && i == 22 ? ",0" : ",4.5";
    }
    uwb += "\n";
  }
  WriteFile(dir.File("UWB_dynamic_exp_fast.csv"), uwb);
  const double c = std::sqrt(0.5);
  const std::string q = "0," + std::to_string(c) + "," + std::to_string(c) + ",0\n";
  WriteFile(dir.File("motion_capture_dynamic_exp_fast.csv"),
            "time,x,y,z,rotation,,,\n"
            "2022-08-15 9:42:23.990,1,2,0.96," +
                q + "2022-08-15 9:42:24.005,1,2,0.96," + q + "2022-08-15 9:42:24.005,1.1,2,0.96," +
                q + "2022-08-15 9:42:24.020,1,2,0.96," + q);
  ImportOptions options;
  options.run = "fast";
  ImportReport report;
  const Recording rec = ImportLias(dir.path(), options, &report);
  ExpectWellFormed(rec, {"t0", "t1", "t2"}, 8);
  EXPECT_EQ(rec.uwb.size(), 46u);
  EXPECT_EQ(rec.uwb.front().t_ns, 10'000'000);  // t = 0 at the first mocap row
  const ImportFileReport& file = report.files.at("UWB_dynamic_exp_fast.csv");
  EXPECT_EQ(file.rows_read, 2);
  EXPECT_EQ(file.kept, 46);
  EXPECT_EQ(file.skipped.at("empty range value (link not measured)"), 1);
  EXPECT_EQ(file.skipped.at(import::kReasonNonPositive), 1);
  EXPECT_EQ(Skipped(report, "motion_capture_dynamic_exp_fast.csv", import::kReasonRepeatedKey), 1);
  ASSERT_EQ(rec.gt.size(), 9u);  // 3 mocap times x 3 tags
  // Tag t0 (-0.0689, -0.1423, 0.0011) turned by 90 degrees: (0.1423, -0.0689).
  const GtSample& t0 = rec.gt[0];
  EXPECT_EQ(t0.agent, "t0");
  EXPECT_NEAR(t0.x, 1.0 + 0.1423, 1e-9);
  EXPECT_NEAR(t0.y, 2.0 - 0.0689, 1e-9);
  EXPECT_NEAR(*t0.z, 0.96 + 0.0011, 1e-9);
  EXPECT_NEAR(*rec.meta.tag_height_m, 0.961, 1e-9);
  ExpectRoundTrip(rec);
}

// A cucudasluv-like case: float-written GT times, a GT row over the |z| filter, and
// the errors for an anchor that moves or a file whose id differs from its name.
void WriteTinyCucu(const TempDir& dir, const std::string& extra_a3_row = "") {
  const std::string header =
      "%time,field.stamp,field.id,field.x,field.y,field.z,field.distanceFromTag,field.rssi,"
      "field.rssi_fp\n";
  WriteFile(dir.File("A3.csv"), header +
                                    "1734501485318454633,1734501485318213939,3,2.5,0.8,1.9,"
                                    "7.30,-79.7,-80.7\n" +
                                    extra_a3_row);
  WriteFile(dir.File("A12.csv"), header +
                                     "1734501485418454633,1734501485418213939,12,0.6,0.8,0.5,"
                                     "6.05,-79.0,-80.4\n");
  WriteFile(dir.File("trajectory.csv"),
            "timestamp,x,y,z,heading_degrees\n"
            "1.7345014853003267e+18,-2.5,-4.25,0.0,0.0\n"
            "1.7345014854253268e+18,-2.4,-4.25,0.6,0.1\n"
            "1.7345014855503268e+18,-2.3,-4.25,0.1,0.1\n");
  WriteFile(dir.File("LS.csv"), "timestamp,x,y,z\n1734501485464849980,-2.4,-4.2,1.0\n");
  WriteFile(dir.File("ESKF.csv"),
            "timestamp,x,y,z\n1734501485464849980,-2.4,-4.2,1.0\n"
            "1734501485464849980,-2.4,-4.2,1.0\n1734501485200000000,-2.4,-4.2,1.0\n");
}

TEST(ImportCucudasluv, TinyFolder) {
  TempDir dir;
  WriteTinyCucu(dir);
  ImportReport report;
  const Recording rec = ImportCucudasluv(dir.path(), {}, &report);
  ExpectWellFormed(rec, {"tag"}, 2);
  EXPECT_EQ(rec.anchors[0].id, "A3");
  EXPECT_EQ(rec.anchors[1].id, "A12");
  EXPECT_EQ(report.origin_ns, 1734501485300326700);
  ASSERT_EQ(rec.uwb.size(), 2u);
  EXPECT_EQ(rec.uwb[0].t_ns, 1734501485318213939 - 1734501485300326700);
  EXPECT_DOUBLE_EQ(*rec.uwb[0].fp_power_dbm, -80.7);
  ASSERT_EQ(rec.gt.size(), 2u);
  EXPECT_DOUBLE_EQ(*rec.gt[1].z, 1.1);
  EXPECT_EQ(rec.gt[1].t_ns, 250'000'100);
  EXPECT_EQ(Skipped(report, "trajectory.csv", "|z| >= 0.50 m (authors' filter)"), 1);
  ImportReport baseline_report;
  const Trajectories baselines = ImportCucudasluvBaselines(dir.path(), "", &baseline_report);
  EXPECT_EQ(baselines.at("LS").points.size(), 1u);
  ASSERT_EQ(baselines.at("ESKF").points.size(), 1u);
  EXPECT_EQ(baselines.at("ESKF").points[0].t_ns, 1734501485464849980 - report.origin_ns);
  EXPECT_EQ(Skipped(baseline_report, "ESKF.csv", import::kReasonDuplicate), 1);
  EXPECT_EQ(Skipped(baseline_report, "ESKF.csv", "before t = 0 of the recording"), 1);

  TempDir moved;
  WriteTinyCucu(moved, "1734501485418454633,1734501485418213939,3,2.5,0.9,1.9,7.3,-79.7,-80.7\n");
  std::string error = ErrorOf([&] { ImportCucudasluv(moved.path(), {}); });
  EXPECT_NE(error.find("A3.csv:3:5 (field.y)"), std::string::npos) << error;
  TempDir renamed;
  WriteTinyCucu(renamed, "1734501485418454633,1734501485418213939,5,2.5,0.8,1.9,7.3,-79.7,-80.7\n");
  error = ErrorOf([&] { ImportCucudasluv(renamed.path(), {}); });
  EXPECT_NE(error.find("A3.csv:3:3 (field.id)"), std::string::npos) << error;
}

// ---- real data ----------------------------------------------------------------------

TEST(ImportRcv, RealSequences) {
  SKIP_WITHOUT(kRcv);
  for (int n = 1; n <= 6; ++n) {
    SCOPED_TRACE("sequence" + std::to_string(n));
    ImportOptions options;
    options.run = "sequence" + std::to_string(n);
    ImportReport report;
    const Recording rec = ImportDataset("rcv", SharedDataPath(kRcv), options, &report);
    ExpectWellFormed(rec, {"drone"}, 4);
    EXPECT_EQ(rec.meta.source, "rcv/sequence" + std::to_string(n));
    EXPECT_GT(rec.uwb.size(), 2000u);
    EXPECT_LT(rec.uwb.size(), 6000u);
    EXPECT_GT(rec.gt.size(), 9000u);
    EXPECT_LT(report.TotalSkipped(), 40);  // negative and > 200 m ranges
    EXPECT_TRUE(std::all_of(rec.uwb.begin(), rec.uwb.end(),
                            [](const UwbRange& r) { return r.rx_power_dbm.has_value(); }));
    const Spread bias = RangeBias(rec);
    std::printf(
        "[ measured ] rcv sequence%d: %zu ranges, %zu gt, %d skipped, range bias "
        "median %+.3f m (MAD %.3f, n %d)\n",
        n, rec.uwb.size(), rec.gt.size(), report.TotalSkipped(), bias.median, bias.mad, bias.count);
    EXPECT_GT(bias.count, static_cast<int>(rec.uwb.size()) / 2);
    EXPECT_GT(bias.median, 0.10);  // NOTES.md: +0.16..+0.35 m
    EXPECT_LT(bias.median, 0.40);
    if (n == 1) ExpectRoundTrip(rec);
  }
}

Recording ImportLiasRun(const std::string& run,
                        ImportOptions options = {},
                        ImportReport* report = nullptr) {
  options.run = run;
  return ImportDataset("lias", SharedDataPath(kLias), options, report);
}

// The default imports of the two LIAS runs, made once for the tests that share them.
struct LiasImport {
  Recording recording;
  ImportReport report;
};
const LiasImport& DefaultLias(const std::string& run) {
  static std::map<std::string, LiasImport> cache;
  auto it = cache.find(run);
  if (it == cache.end()) {
    LiasImport imported;
    imported.recording = ImportLiasRun(run, {}, &imported.report);
    it = cache.emplace(run, std::move(imported)).first;
  }
  return it->second;
}

TEST(ImportLias, RealRuns) {
  SKIP_WITHOUT(kLias);
  for (const std::string run : {"fast", "mid"}) {
    SCOPED_TRACE(run);
    const Recording& rec = DefaultLias(run).recording;
    const ImportReport& report = DefaultLias(run).report;
    ExpectWellFormed(rec, {"t0", "t1", "t2"}, 8);
    const ImportFileReport& uwb = report.files.at("UWB_dynamic_exp_" + run + ".csv");
    EXPECT_GT(uwb.rows_read, 12000);
    int uwb_skipped = 0;
    for (const auto& [reason, count] : uwb.skipped) uwb_skipped += count;
    EXPECT_EQ(uwb.kept, static_cast<int>(rec.uwb.size()));
    EXPECT_EQ(uwb.kept + uwb_skipped, uwb.rows_read * 24);  // every range value accounted for
    EXPECT_LT(uwb_skipped, 100);
    EXPECT_GT(rec.gt.size(), 3u * 15000u);
    ASSERT_TRUE(rec.meta.tag_height_m.has_value());
    EXPECT_NEAR(*rec.meta.tag_height_m, 0.965, 0.02);
    const Spread bias = RangeBias(rec);
    std::printf(
        "[ measured ] lias %s: %zu ranges, %zu gt, %d skipped, range bias median "
        "%+.3f m (MAD %.3f, n %d)\n",
        run.c_str(), rec.uwb.size(), rec.gt.size(), report.TotalSkipped(), bias.median, bias.mad,
        bias.count);
    EXPECT_GT(bias.median, 0.15);  // NOTES.md: ~+0.17..+0.19 m
    EXPECT_LT(bias.median, 0.21);
    if (run == "mid") ExpectRoundTrip(rec);
  }
}

// Residual spread with each link's own bias removed: range - |p_tag - p_anchor| minus the
// median of its (agent, anchor) link, median absolute value; UWB times shifted by
// shift_ns first (as a different clock offset would); every stride-th range.
double LinkMad(const Recording& rec, int64_t shift_ns = 0, size_t stride = 1) {
  const GtLookup gt(rec);
  std::map<std::pair<std::string, std::string>, std::vector<double>> by_link;
  for (size_t i = 0; i < rec.uwb.size(); i += stride) {
    const UwbRange& r = rec.uwb[i];
    Eigen::Vector3d p;
    if (!gt.At(r.agent, r.t_ns + shift_ns, &p)) continue;
    by_link[{r.agent, r.anchor}].push_back(r.range_m -
                                           (p - rec.FindAnchor(r.anchor)->p_w_anchor).norm());
  }
  std::vector<double> dev;
  for (const auto& [link, residuals] : by_link) {
    const double median = Median(residuals);
    for (double v : residuals) dev.push_back(std::abs(v - median));
  }
  return Median(dev);
}

// The quaternion order and the clock offset, decided from the data: the default
// orientation gives much tighter tag range residuals than the README order or none,
// and the default UWB clock offset is at the minimum of the residual spread.
TEST(ImportLias, OrientationAndClockOffsetFromData) {
  SKIP_WITHOUT(kLias);
  const ImportOptions defaults;
  const Recording& fast = DefaultLias("fast").recording;
  const double mad_default = LinkMad(fast);
  for (const std::string orientation : {"readme_wxyz", "none"}) {
    ImportOptions options;
    options.lias_orientation = orientation;
    const double mad = LinkMad(ImportLiasRun("fast", options));
    std::printf("[ measured ] lias fast link residual MAD: orientation yaw %.4f m, %s %.4f m\n",
                mad_default, orientation.c_str(), mad);
    EXPECT_LT(mad_default, 0.75 * mad) << orientation;
  }

  // A clock offset is a shift of the UWB times against the mocap (checked once against
  // a real import with another offset).
  ImportOptions shifted;
  shifted.lias_uwb_clock_offset_s = defaults.lias_uwb_clock_offset_s - 0.1;
  EXPECT_DOUBLE_EQ(LinkMad(ImportLiasRun("fast", shifted), 0, 7), LinkMad(fast, -100'000'000, 7));

  constexpr size_t kStride = 7;
  for (const std::string run : {"fast", "mid"}) {
    const Recording& rec = DefaultLias(run).recording;
    std::map<double, double> by_offset;  // absolute offset [s] -> link MAD
    for (int i = -6; i <= 3; ++i) {
      const double offset = 0.05 * i;
      by_offset[offset] =
          LinkMad(rec, SecondsToNs(offset - defaults.lias_uwb_clock_offset_s), kStride);
    }
    double best = 1e9;
    std::printf("[ measured ] lias %s link residual MAD by UWB clock offset:", run.c_str());
    for (const auto& [offset, mad] : by_offset) {
      std::printf(" %+.2f s %.4f", offset, mad);
      best = std::min(best, mad);
    }
    std::printf("\n");
    EXPECT_LT(LinkMad(rec, 0, kStride), 1.03 * best)
        << run << ": the default offset is not at the minimum";
    if (run == "fast") {
      // NOTES.md's -0.2 s (found with the quaternion order unresolved) is clearly worse
      // on the fast run, where a time error costs most.
      EXPECT_GT(LinkMad(rec, SecondsToNs(-0.2 - defaults.lias_uwb_clock_offset_s), kStride),
                1.2 * LinkMad(rec, 0, kStride));
    }
  }
}

TEST(ImportCucudasluv, RealRuns) {
  SKIP_WITHOUT(kCucu);
  for (const std::string run :
       {"LOS/Trajectory_A/Case_1", "LOS/Trajectory_A/Case_2", "LOS/Trajectory_B/Case_3",
        "LOS/Trajectory_B/Case_4", "NLOS/Trajectory_A/Case_1", "NLOS/Trajectory_A/Case_2",
        "NLOS/Trajectory_B/Case_3", "NLOS/Trajectory_B/Case_4"}) {
    SCOPED_TRACE(run);
    ImportOptions options;
    options.run = run;
    ImportReport report;
    const Recording rec = ImportDataset("cucudasluv", SharedDataPath(kCucu), options, &report);
    ExpectWellFormed(rec, {"tag"}, 4);
    EXPECT_EQ(rec.anchors[0].id, "A3");
    EXPECT_EQ(rec.anchors[3].id, "A12");
    EXPECT_EQ(rec.meta.source.rfind("cucudasluv/" + run + " (gt z = trajectory z + 1.00 m", 0), 0u)
        << rec.meta.source;
    ASSERT_TRUE(rec.meta.tag_height_m.has_value());
    EXPECT_EQ(*rec.meta.tag_height_m, 1.0);
    EXPECT_GT(rec.uwb.size(), 5000u);
    EXPECT_GT(rec.gt.size(), 1300u);
    // Powers everywhere, except one rssi = -inf row in NLOS/A/Case_2 (left empty).
    const int64_t without_power =
        std::count_if(rec.uwb.begin(), rec.uwb.end(), [](const UwbRange& r) {
          return !r.rx_power_dbm.has_value() || !r.fp_power_dbm.has_value();
        });
    EXPECT_EQ(without_power, run == "NLOS/Trajectory_A/Case_2" ? 1 : 0);
    if (run == "NLOS/Trajectory_A/Case_2") {
      EXPECT_EQ(report.files.at("A5.csv").adjusted.at("rssi = -inf: left empty (range kept)"), 1);
    }
    const Spread bias = RangeBias(rec);
    std::printf(
        "[ measured ] cucudasluv %s: %zu ranges, %zu gt, %d skipped, range bias "
        "median %+.3f m (MAD %.3f, n %d)\n",
        run.c_str(), rec.uwb.size(), rec.gt.size(), report.TotalSkipped(), bias.median, bias.mad,
        bias.count);
    EXPECT_GT(bias.median, -0.05);
    EXPECT_LT(bias.median, 0.20);
    if (run.rfind("LOS/Trajectory_A", 0) == 0) {
      EXPECT_GT(bias.median, 0.04);  // NOTES.md: ~+0.06..+0.16 m
      EXPECT_LT(bias.median, 0.18);
    }
    if (run == "LOS/Trajectory_A/Case_2") {
      EXPECT_EQ(Skipped(report, "trajectory.csv", "|z| >= 0.50 m (authors' filter)"), 118);
    }
    if (run == "LOS/Trajectory_A/Case_1") ExpectRoundTrip(rec);
  }
}

// LS / ESKF on the recording's clock. With the authors' association (each GT sample
// against the nearest estimate in time) the LS 2-D RMSE reproduces their
// RMSD_results.txt (1.038 m on LOS/A/Case_1), which checks clock and frame. ESKF.csv
// does not reproduce their ESKF figure (1.116 m) with any association tried; it is
// checked for plausibility only.
TEST(ImportCucudasluv, BaselinesOnTheSameClock) {
  SKIP_WITHOUT(kCucu);
  const std::string run = "LOS/Trajectory_A/Case_1";
  ImportOptions options;
  options.run = run;
  ImportReport recording_report;
  const Recording rec = ImportCucudasluv(SharedDataPath(kCucu), options, &recording_report);
  ImportReport report;
  const Trajectories baselines = ImportCucudasluvBaselines(SharedDataPath(kCucu), run, &report);
  ASSERT_EQ(baselines.size(), 2u);
  EXPECT_EQ(report.origin_ns, recording_report.origin_ns);
  EXPECT_EQ(Skipped(report, "ESKF.csv", import::kReasonDuplicate), 19);
  std::map<std::string, double> rmse;
  for (const auto& [name, trajectory] : baselines) {
    EXPECT_EQ(trajectory.agent, "tag");
    const auto& pts = trajectory.points;
    ASSERT_GT(pts.size(), 2000u);
    for (size_t i = 1; i < pts.size(); ++i) {
      ASSERT_GT(pts[i].t_ns, pts[i - 1].t_ns);
    }
    double sum = 0.0;
    for (const GtSample& g : rec.gt) {
      auto it = std::lower_bound(pts.begin(), pts.end(), g.t_ns,
                                 [](const TrajectoryPoint& p, int64_t t) { return p.t_ns < t; });
      if (it == pts.end() || (it != pts.begin() && g.t_ns - (it - 1)->t_ns < it->t_ns - g.t_ns)) {
        --it;
      }
      sum += (it->p_w_b.head<2>() - Eigen::Vector2d(g.x, g.y)).squaredNorm();
    }
    rmse[name] = std::sqrt(sum / rec.gt.size());
    std::printf("[ measured ] cucudasluv %s %s: %zu points, 2-D RMSE %.3f m at the GT times\n",
                run.c_str(), name.c_str(), pts.size(), rmse[name]);
  }
  EXPECT_NEAR(rmse["LS"], 1.038, 0.03);
  EXPECT_LT(rmse["ESKF"], 2.0);
}

}  // namespace
}  // namespace rovar::io
