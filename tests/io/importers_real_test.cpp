// The librsf, ntuviral and isas importers (include/rovar/io/importers.hpp) on the real data in
// ../shared/data (each test skipped when its folder is absent): counts, anchors, time
// order, GT / odometry overlap and agreement, the range geometry, the fitted frames,
// write -> strict read round trips, and malformed copies failing with file and line.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>

#include "rovar/error.hpp"
#include "rovar/io/importers.hpp"
#include "rovar/io/validate.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::io {
namespace {

namespace fs = std::filesystem;
using rovar::testing::ReadFile;
using rovar::testing::SharedDataAvailable;
using rovar::testing::SharedDataPath;
using rovar::testing::TempDir;
using rovar::testing::WriteFile;

constexpr const char* kLibrsf = "TUC-ProAut+libRSF/datasets/Indoor_UWB";
constexpr const char* kNtuUwb = "ntdathp+slam-uwb-calibration";
constexpr const char* kNtuGt = "ntu-aris+ntuviral_gt";

#define SKIP_WITHOUT(relative)                                           \
  if (!SharedDataAvailable(relative)) {                                  \
    GTEST_SKIP() << "real data not found: " << SharedDataPath(relative); \
  }

// ---- helpers ------------------------------------------------------------------------

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double Mad(const std::vector<double>& v) {
  const double m = Median(v);
  std::vector<double> dev;
  for (double x : v) dev.push_back(std::abs(x - m));
  return Median(dev);
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const DataError& e) {
    return e.what();
  }
  return "(no error)";
}

// GT position at t (linear within 0.2 s gaps; z 0 when the GT has none).
bool GtAt(const Recording& rec, int64_t t_ns, Eigen::Vector3d* p) {
  const auto it = std::lower_bound(rec.gt.begin(), rec.gt.end(), t_ns,
                                   [](const GtSample& s, int64_t t) { return s.t_ns < t; });
  if (it == rec.gt.end()) return false;
  if (it->t_ns == t_ns) {
    *p = {it->x, it->y, it->z.value_or(0.0)};
    return true;
  }
  if (it == rec.gt.begin() || it->t_ns - (it - 1)->t_ns > 200'000'000) return false;
  const GtSample& a = *(it - 1);
  const double w = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(it->t_ns - a.t_ns);
  *p = Eigen::Vector3d(a.x, a.y, a.z.value_or(0.0)) +
       w * Eigen::Vector3d(it->x - a.x, it->y - a.y, it->z.value_or(0.0) - a.z.value_or(0.0));
  return true;
}

// Structure every imported recording must have: one agent, known anchors, t >= 0 with
// t = 0 at the earliest parsed row, every stream sorted (GT and VO strictly).
// first_ns: the earliest kept row's time (0 unless the earliest parsed row was skipped).
void ExpectWellFormed(const Recording& rec,
                      const std::string& agent,
                      size_t anchors,
                      int64_t first_ns = 0) {
  EXPECT_EQ(rec.meta.agents, std::vector<std::string>{agent});
  EXPECT_EQ(rec.Agents(), std::vector<std::string>{agent});
  ASSERT_EQ(rec.anchors.size(), anchors);
  ASSERT_FALSE(rec.uwb.empty());
  ASSERT_FALSE(rec.vo.empty());
  ASSERT_FALSE(rec.gt.empty());
  int64_t first = rec.uwb.front().t_ns;
  for (size_t i = 0; i < rec.uwb.size(); ++i) {
    ASSERT_NE(rec.FindAnchor(rec.uwb[i].anchor), nullptr) << rec.uwb[i].anchor;
    ASSERT_GT(rec.uwb[i].range_m, 0.0);
    ASSERT_FALSE(rec.uwb[i].rx_power_dbm || rec.uwb[i].fp_power_dbm || rec.uwb[i].cir_power);
    if (i > 0) {
      ASSERT_GE(rec.uwb[i].t_ns, rec.uwb[i - 1].t_ns);
    }
  }
  for (size_t i = 0; i < rec.gt.size(); ++i) {
    if (i > 0) {
      ASSERT_GT(rec.gt[i].t_ns, rec.gt[i - 1].t_ns);
    }
    first = std::min(first, rec.gt[i].t_ns);
  }
  for (size_t i = 0; i < rec.vo.size(); ++i) {
    ASSERT_EQ(rec.vo[i].keypoints, kOdometryKeypoints);
    if (i > 0) {
      ASSERT_GT(rec.vo[i].t_ns, rec.vo[i - 1].t_ns);
    }
    first = std::min(first, rec.vo[i].t_ns);
  }
  EXPECT_EQ(first, first_ns) << "t = 0 at the earliest row";
  // GT and odometry overlap: the GT span lies within the VO span (up to one VO period).
  EXPECT_LE(rec.vo.front().t_ns, rec.gt.front().t_ns + 200'000'000);
  EXPECT_GE(rec.vo.back().t_ns + 200'000'000, rec.gt.back().t_ns);
}

// WriteRecording -> strict ReadRecording gives the same streams.
void ExpectRoundTrip(const Recording& rec) {
  TempDir dir;
  WriteRecording(rec, dir.path());
  const Recording back = ReadRecording(dir.path());
  EXPECT_EQ(back.meta, rec.meta);
  ASSERT_EQ(back.anchors.size(), rec.anchors.size());
  ASSERT_EQ(back.uwb.size(), rec.uwb.size());
  ASSERT_EQ(back.vo.size(), rec.vo.size());
  ASSERT_EQ(back.gt.size(), rec.gt.size());
  for (size_t i = 0; i < rec.uwb.size(); ++i) {
    ASSERT_EQ(back.uwb[i].t_ns, rec.uwb[i].t_ns) << i;
    ASSERT_EQ(back.uwb[i].anchor, rec.uwb[i].anchor) << i;
    ASSERT_NEAR(back.uwb[i].range_m, rec.uwb[i].range_m, 1e-6) << i;
  }
  for (size_t i = 0; i < rec.vo.size(); ++i) {
    ASSERT_EQ(back.vo[i].t_ns, rec.vo[i].t_ns) << i;
    ASSERT_NEAR(back.vo[i].x, rec.vo[i].x, 1e-6) << i;
    ASSERT_NEAR(back.vo[i].yaw, rec.vo[i].yaw, 1e-6) << i;
    ASSERT_EQ(back.vo[i].keypoints, rec.vo[i].keypoints) << i;
    ASSERT_EQ(back.vo[i].z.has_value(), rec.vo[i].z.has_value()) << i;
    if (rec.vo[i].z) {
      ASSERT_NEAR(*back.vo[i].z, *rec.vo[i].z, 1e-6) << i;
    }
  }
  for (size_t i = 0; i < rec.gt.size(); ++i) {
    ASSERT_EQ(back.gt[i].t_ns, rec.gt[i].t_ns) << i;
    ASSERT_NEAR(back.gt[i].y, rec.gt[i].y, 1e-6) << i;
    ASSERT_EQ(back.gt[i].z.has_value(), rec.gt[i].z.has_value()) << i;
  }
}

// Replaces field `field` (0-based, split at `sep` runs) of 1-based line `line`.
std::string WithField(
    const std::string& text, int line, int field, char sep, const std::string& value) {
  size_t begin = 0;
  for (int l = 1; l < line; ++l) begin = text.find('\n', begin) + 1;
  const size_t end = text.find('\n', begin);
  std::string row = text.substr(begin, end - begin);
  size_t f = 0;
  for (int k = 0; k < field; ++k) {
    f = row.find(sep, f);
    while (f < row.size() && row[f] == sep) ++f;
  }
  const size_t g = std::min(row.find(sep, f), row.size());
  row.replace(f, g - f, value);
  return text.substr(0, begin) + row + text.substr(end);
}

// ---- librsf ---------------------------------------------------------------------------

// A hand-made libRSF folder (no real data needed): blank runs and tabs as separators, an
// exact duplicate line, the integration convention.
TEST(ImportLibrsf, TinyFolderIntegratesTheOdometry) {
  TempDir dir;
  WriteFile(dir.File("Indoor_UWB_Input.txt"),
            "range2 1.0 2.0 0.01 0 0 105 0 \n"
            "range2\t1.5   2.1 0.01 3 0 107 0\n"
            "range2 1.5 2.1 0.01 3 0 107 0\n"
            "range2 2.0 -1.0 0.01 0 0 105 0\n"
            "odom2diff 1.0 0.9 1.1 0 0.1 1e-4 1e-4 1e-4\n"
            "odom2diff 1.5 1.0 1.0 0 0.1 1e-4 1e-4 1e-4\n"
            "odom2diff 2.0 1.0 1.0 0 0.1 1e-4 1e-4 1e-4\n");
  WriteFile(dir.File("Indoor_UWB_GT.txt"), "point2 0.5 0 0 0 0 0 0\npoint2 2.0 1 0 0 0 0 0\n");
  ImportReport report;
  const Recording rec = ImportLibrsf(dir.path(), {}, &report);
  EXPECT_EQ(report.origin_ns, 500'000'000);  // the GT's first row
  ASSERT_EQ(rec.uwb.size(), 2u);             // duplicate and range <= 0 skipped
  EXPECT_EQ(report.files.at("Indoor_UWB_Input.txt").skipped.size(), 2u);
  ASSERT_EQ(rec.anchors.size(), 2u);
  EXPECT_EQ(rec.anchors[1].p_w_anchor, Eigen::Vector3d(3, 0, 0));
  ASSERT_EQ(rec.vo.size(), 3u);
  EXPECT_EQ(rec.vo[0].t_ns, 500'000'000);
  // v = 1 m/s, omega = (1.1 - 0.9) / (2 * 0.1) = 1 rad/s over 0.5 s (mid-interval heading
  // 0.25 rad), then straight on at yaw 0.5.
  EXPECT_NEAR(rec.vo[1].yaw, 0.5, 1e-12);
  EXPECT_NEAR(rec.vo[1].x, 0.5 * std::cos(0.25), 1e-12);
  EXPECT_NEAR(rec.vo[1].y, 0.5 * std::sin(0.25), 1e-12);
  EXPECT_NEAR(rec.vo[2].x, 0.5 * std::cos(0.25) + 0.5 * std::cos(0.5), 1e-12);
  EXPECT_NEAR(rec.meta.vo_rate_hz, 3.0, 1e-9);  // samples per second of span (FinishRecording)
  ExpectRoundTrip(rec);
}

TEST(ImportLibrsf, RealRunCountsAnchorsAndOrder) {
  SKIP_WITHOUT(kLibrsf);
  ImportReport report;
  // Through the registry from the datasets root (DefaultImportFolder).
  const Recording rec = ImportDataset("librsf", SharedDataPath(""), {}, &report);
  ExpectWellFormed(rec, "a0", 4);
  EXPECT_EQ(rec.uwb.size(), 233u);
  EXPECT_EQ(rec.vo.size(), 233u);
  EXPECT_EQ(rec.gt.size(), 233u);
  const std::map<std::string, Eigen::Vector2d> anchors = {{"105", {-0.02, -0.01}},
                                                          {"107", {-0.02, 2.365}},
                                                          {"108", {2.385, 2.36}},
                                                          {"109", {2.385, -0.005}}};
  for (const Anchor& a : rec.anchors) {
    ASSERT_TRUE(anchors.count(a.id)) << a.id;
    EXPECT_EQ(a.p_w_anchor.head<2>(), anchors.at(a.id)) << a.id;
    EXPECT_EQ(a.p_w_anchor.z(), 0.0);
  }
  for (const GtSample& s : rec.gt) ASSERT_FALSE(s.z.has_value());
  EXPECT_EQ(report.files.at("Indoor_UWB_Input.txt").rows_read, 466);
  EXPECT_EQ(report.files.at("Indoor_UWB_Input.txt").kept, 466);
  EXPECT_EQ(report.files.at("Indoor_UWB_GT.txt").rows_read, 233);
  EXPECT_EQ(report.TotalSkipped(), 0);
  EXPECT_EQ(report.origin_ns, 127943993);  // 0.127943992614746 s, rounded at 1 ns
  EXPECT_EQ(rec.meta.tag_height_m, 0.0);
  EXPECT_NEAR(rec.meta.vo_rate_hz, 7.8, 0.1);
  EXPECT_NEAR(rec.meta.gt_rate_hz, 7.8, 0.1);
  EXPECT_NEAR(rec.meta.uwb_rate_hz, 1.95, 0.05);  // per anchor: round robin over 4
  EXPECT_EQ(rec.vo.front().x, 0.0);
  EXPECT_EQ(rec.vo.front().yaw, 0.0);
  ExpectRoundTrip(rec);
  // The same from the folder itself.
  EXPECT_EQ(ImportLibrsf(SharedDataPath(kLibrsf), {}).uwb.size(), 233u);
}

// The integrated odometry follows GT after one SE(2) alignment (NOTES.md: ~5 cm median).
TEST(ImportLibrsf, OdometryFollowsGt) {
  SKIP_WITHOUT(kLibrsf);
  const Recording rec = ImportLibrsf(SharedDataPath(kLibrsf), {});
  std::vector<Eigen::Vector2d> p, q;
  for (const VoSample& s : rec.vo) {
    Eigen::Vector3d g;
    ASSERT_TRUE(GtAt(rec, s.t_ns, &g)) << s.t_ns;  // same time stamps
    p.emplace_back(s.x, s.y);
    q.push_back(g.head<2>());
  }
  Eigen::Vector2d mp = Eigen::Vector2d::Zero(), mq = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < p.size(); ++i) mp += p[i], mq += q[i];
  mp /= p.size();
  mq /= q.size();
  double c = 0.0, s = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d a = p[i] - mp, b = q[i] - mq;
    c += a.dot(b);
    s += a.x() * b.y() - a.y() * b.x();
  }
  const Eigen::Rotation2Dd R(std::atan2(s, c));
  double sum = 0.0;
  for (size_t i = 0; i < p.size(); ++i) sum += (R * (p[i] - mp) - (q[i] - mq)).squaredNorm();
  const double rmse = std::sqrt(sum / p.size());
  std::printf("librsf: odometry vs GT after SE(2) alignment: RMSE %.3f m\n", rmse);
  EXPECT_LT(rmse, 0.1);
  // The odometry frame is not the GT frame: the alignment turns it by ~170 degrees.
  EXPECT_GT(std::abs(R.angle()), 2.5);
}

// The ranges fit the 2-D GT distances (tag height 0): a +0.10 m bias, and the vertical
// offset that fits them best (tightest residuals) is near 0.
TEST(ImportLibrsf, RangesArePlanar) {
  SKIP_WITHOUT(kLibrsf);
  const Recording rec = ImportLibrsf(SharedDataPath(kLibrsf), {});
  const auto residuals = [&](double h) {
    std::vector<double> e;
    for (const UwbRange& r : rec.uwb) {
      Eigen::Vector3d g;
      if (!GtAt(rec, r.t_ns, &g)) continue;
      const double d = (g.head<2>() - rec.FindAnchor(r.anchor)->p_w_anchor.head<2>()).norm();
      e.push_back(r.range_m - std::hypot(d, h));
    }
    return e;
  };
  const std::vector<double> planar = residuals(0.0);
  ASSERT_EQ(planar.size(), 233u);
  EXPECT_NEAR(Median(planar), 0.10, 0.03);
  double best_h = 0.0, best_mad = Mad(planar);
  for (double h = 0.05; h <= 1.5; h += 0.05) {
    const double mad = Mad(residuals(h));
    if (mad < best_mad) best_mad = mad, best_h = h;
  }
  std::printf("librsf: best vertical offset %.2f m (MAD %.3f m, planar %.3f m)\n", best_h, best_mad,
              Mad(planar));
  EXPECT_LT(best_h, 0.2);
}

TEST(ImportLibrsf, MalformedCopyNamesFileAndLine) {
  SKIP_WITHOUT(kLibrsf);
  const std::string input = ReadFile(SharedDataPath(kLibrsf) + "/Indoor_UWB_Input.txt");
  const std::string gt = ReadFile(SharedDataPath(kLibrsf) + "/Indoor_UWB_GT.txt");
  const auto import_with = [&](const std::string& in, const std::string& g) {
    TempDir dir;
    WriteFile(dir.File("Indoor_UWB_Input.txt"), in);
    WriteFile(dir.File("Indoor_UWB_GT.txt"), g);
    return ErrorOf([&] { ImportLibrsf(dir.path(), {}); });
  };
  EXPECT_EQ(import_with(input, gt), "(no error)");
  std::string error = import_with(WithField(input, 10, 2, ' ', "x1.5"), gt);
  EXPECT_NE(error.find("Indoor_UWB_Input.txt:10:3"), std::string::npos) << error;
  error = import_with(WithField(input, 7, 0, ' ', "range3"), gt);
  EXPECT_NE(error.find("Indoor_UWB_Input.txt:7:1"), std::string::npos) << error;
  EXPECT_NE(error.find("unknown measurement type"), std::string::npos) << error;
  error = import_with(WithField(input, 9, 4, ' ', "-0.5"), gt);  // anchor 105 moved
  EXPECT_NE(error.find("Indoor_UWB_Input.txt:9:5"), std::string::npos) << error;
  EXPECT_NE(error.find("line 1"), std::string::npos) << error;
  error = import_with(input, WithField(gt, 20, 3, ' ', "nan"));
  EXPECT_NE(error.find("Indoor_UWB_GT.txt:20:4"), std::string::npos) << error;
  error = import_with(WithField(input, 300, 0, ' ', "odom2diff 1.0"), gt);  // 10 fields
  EXPECT_NE(error.find("Indoor_UWB_Input.txt:300"), std::string::npos) << error;
  ImportOptions options;
  options.run = "Indoor_UWB";
  EXPECT_NE(ErrorOf([&] { ImportLibrsf(SharedDataPath(kLibrsf), options); }).find("one run"),
            std::string::npos);
}

// ---- ntuviral -------------------------------------------------------------------------

#define SKIP_WITHOUT_NTU() \
  SKIP_WITHOUT(kNtuUwb);   \
  SKIP_WITHOUT(kNtuGt)

// range - |GT - anchor| over the ranges with GT; `height`: the GT z replaced by it.
std::vector<double> RangeResiduals(const Recording& rec, std::optional<double> height = {}) {
  std::vector<double> e;
  for (const UwbRange& r : rec.uwb) {
    Eigen::Vector3d g;
    if (!GtAt(rec, r.t_ns, &g)) continue;
    if (height) g.z() = *height;
    e.push_back(r.range_m - (g - rec.FindAnchor(r.anchor)->p_w_anchor).norm());
  }
  return e;
}

TEST(ImportNtuviral, Eee01CountsAnchorsAndOrder) {
  SKIP_WITHOUT_NTU();
  ImportReport report;
  const Recording rec = ImportDataset("ntuviral", SharedDataPath(""), {}, &report);  // eee_01
  // t = 0 at the earliest distance row (tag 201), 24.3 ms before the agent's first range.
  EXPECT_EQ(report.origin_ns, 1609059013127379832);
  ExpectWellFormed(rec, "drone", 3, 24264202);
  EXPECT_EQ(rec.anchors[0].id, "100");
  EXPECT_EQ(rec.anchors[0].p_w_anchor, Eigen::Vector3d(-3.68286, -28.7447, 1.39796));
  EXPECT_EQ(rec.anchors[2].id, "102");
  const ImportFileReport& uwb = report.files.at("data/distance/eee_01_distance.csv");
  EXPECT_EQ(uwb.rows_read, 23436);
  EXPECT_EQ(uwb.skipped.at("another antenna (not the agent's)"), 23436 - 5827);
  EXPECT_EQ(uwb.kept, static_cast<int>(rec.uwb.size()));
  EXPECT_GT(rec.uwb.size(), 5800u);
  EXPECT_EQ(rec.vo.size(), 3976u);
  EXPECT_EQ(report.files.at("eee_01/ground_truth.csv").rows_read, 6616);
  EXPECT_GT(rec.gt.size(), 6500u);
  for (const GtSample& s : rec.gt) ASSERT_TRUE(s.z.has_value());
  // The height is a state (no GT median read into meta.yaml); the odometry gives z.
  EXPECT_FALSE(rec.meta.tag_height_m.has_value());
  for (const VoSample& s : rec.vo) ASSERT_TRUE(s.z.has_value());
  EXPECT_NEAR(rec.meta.vo_rate_hz, 10.0, 0.5);
  EXPECT_EQ(rec.meta.p_b_tag, Eigen::Vector3d::Zero());
  ExpectRoundTrip(rec);
}

// On _01 the odometry, the GT and the ranges share the anchor frame: the odometry's x-y
// matches GT without any alignment, and the ranges match GT's distances.
TEST(ImportNtuviral, Eee01GtAgreesWithOdometryAndRanges) {
  SKIP_WITHOUT_NTU();
  ImportOptions options;
  options.run = "eee_01";
  const Recording rec = ImportNtuviral(SharedDataPath(kNtuUwb), options);
  std::vector<double> d;
  for (const VoSample& s : rec.vo) {
    Eigen::Vector3d g;
    if (GtAt(rec, s.t_ns, &g)) d.push_back(std::hypot(s.x - g.x(), s.y - g.y()));
  }
  ASSERT_GT(d.size(), 3000u);
  double sum = 0.0;
  for (double x : d) sum += x * x;
  const double rms = std::sqrt(sum / d.size());
  const std::vector<double> e = RangeResiduals(rec);
  std::printf(
      "ntuviral eee_01: odometry vs GT x-y RMS %.3f m; ranges - GT: median %.3f, MAD %.3f m\n", rms,
      Median(e), Mad(e));
  EXPECT_LT(rms, 0.2);
  EXPECT_LT(std::abs(Median(e)), 0.15);
  EXPECT_LT(Mad(e), 0.25);
}

// The range-based anchor-frame fit (used on _02/_03) recovers the README's frame on _01.
TEST(ImportNtuviral, AnchorFrameFitRecoversTheReadmeFrame) {
  SKIP_WITHOUT_NTU();
  ImportOptions options;
  options.run = "eee_01";
  const Recording plain = ImportNtuviral(SharedDataPath(kNtuUwb), options);
  options.ntuviral_fit_anchor_frame = true;
  ImportReport report;
  const Recording fitted = ImportNtuviral(SharedDataPath(kNtuUwb), options, &report);
  ASSERT_EQ(fitted.gt.size(), plain.gt.size());
  double worst = 0.0;
  for (size_t i = 0; i < plain.gt.size(); ++i) {
    worst =
        std::max(worst, std::hypot(fitted.gt[i].x - plain.gt[i].x, fitted.gt[i].y - plain.gt[i].y));
  }
  std::printf("ntuviral eee_01: fitted vs README anchor frame, GT moves by <= %.3f m\n", worst);
  EXPECT_LT(worst, 0.3);
  bool noted = false;
  for (const std::string& note : report.notes) noted |= note.find("fitted to") != std::string::npos;
  EXPECT_TRUE(noted);
}

// _02 has its own SLAM frame: fitted to the anchors through the ranges.
TEST(ImportNtuviral, LaterRunIsFittedToTheAnchorFrame) {
  SKIP_WITHOUT_NTU();
  ImportOptions options;
  options.run = "nya_02";
  ImportReport report;
  const Recording rec = ImportNtuviral(SharedDataPath(kNtuUwb), options, &report);
  ExpectWellFormed(rec, "drone", 3);
  const std::vector<double> e = RangeResiduals(rec);
  std::printf("ntuviral nya_02: ranges - GT: median %.3f, MAD %.3f m (n %zu)\n", Median(e), Mad(e),
              e.size());
  EXPECT_GT(e.size(), 3000u);
  EXPECT_LT(std::abs(Median(e)), 0.2);
  EXPECT_LT(Mad(e), 0.3);
}

// "reduced": the ranges as if the antenna flew at tag_height_m.
TEST(ImportNtuviral, ReducedRangesMatchTheConstantHeight) {
  SKIP_WITHOUT_NTU();
  ImportOptions options;
  options.ntuviral_ranges = "reduced";
  const Recording rec = ImportNtuviral(SharedDataPath(kNtuUwb), options);
  ASSERT_TRUE(rec.meta.tag_height_m);
  const std::vector<double> at_height = RangeResiduals(rec, rec.meta.tag_height_m);
  const Recording slant = ImportNtuviral(SharedDataPath(kNtuUwb), {});
  const std::vector<double> slant_at_height = RangeResiduals(slant, rec.meta.tag_height_m);
  std::printf("ntuviral eee_01: ranges - GT at the tag height: reduced MAD %.3f m, slant %.3f m\n",
              Mad(at_height), Mad(slant_at_height));
  EXPECT_LT(std::abs(Median(at_height)), 0.15);
  EXPECT_LT(Mad(at_height), 0.25);
  EXPECT_LT(Mad(at_height), Mad(slant_at_height));
  EXPECT_LE(rec.uwb.size(), slant.uwb.size());
}

TEST(ImportNtuviral, MalformedCopyNamesFileAndLine) {
  SKIP_WITHOUT_NTU();
  TempDir dir;
  const std::string src = dir.File("calib"), gt = dir.File("gt");
  for (const char* sub : {"/data/distance", "/data/opt_odom", "/param"}) {
    fs::create_directories(src + sub);
  }
  fs::create_directories(gt + "/eee_01");
  const std::string uwb_src = SharedDataPath(kNtuUwb);
  for (const char* file :
       {"/data/distance/eee_01_distance.csv", "/param/anchor_estimator_params.yaml"}) {
    fs::copy_file(uwb_src + file, src + file);
  }
  const std::string odom = ReadFile(uwb_src + "/data/opt_odom/eee_01_opt_odom.csv");
  fs::copy_file(SharedDataPath(kNtuGt) + "/eee_01/ground_truth.csv",
                gt + "/eee_01/ground_truth.csv");
  ImportOptions options;
  options.ntuviral_gt_dir = gt;
  const auto import_with = [&](const std::string& odometry) {
    WriteFile(src + "/data/opt_odom/eee_01_opt_odom.csv", odometry);
    return ErrorOf([&] { ImportNtuviral(src, options); });
  };
  EXPECT_EQ(import_with(odom), "(no error)");
  std::string error = import_with(WithField(odom, 100, 4, ',', "abc"));
  EXPECT_NE(error.find("eee_01_opt_odom.csv:100:5 (field.pose.pose.position.y)"), std::string::npos)
      << error;
  error = import_with(WithField(odom, 50, 9, ',', "0.5"));  // quaternion norm
  EXPECT_NE(error.find("eee_01_opt_odom.csv:50:7"), std::string::npos) << error;
  options.run = "eee_02";  // not in the copy
  error = ErrorOf([&] { ImportNtuviral(src, options); });
  EXPECT_NE(error.find("known: eee_01"), std::string::npos) << error;
  options.run = "";
  options.ntuviral_antenna = "202.0";
  EXPECT_NE(ErrorOf([&] { ImportNtuviral(src, options); }).find("ntuviral_antenna"),
            std::string::npos);
}

// ---- isas ---------------------------------------------------------------------------

constexpr const char* kIsas = "KIT-ISAS+SFUISE/dataset/csv";

TEST(ImportIsas, Walk1RangesImuGtAndTheDevicesFix) {
  SKIP_WITHOUT(kIsas);
  ImportReport report;
  Trajectories baselines;
  const Recording rec = ImportIsas(SharedDataPath(kIsas), ImportOptions{}, &report, &baselines);
  EXPECT_EQ(rec.meta.agents, std::vector<std::string>{"a0"});
  ASSERT_EQ(rec.anchors.size(), 5u);
  EXPECT_FALSE(rec.meta.tag_height_m.has_value()) << "the tag height varies";
  // 4,850 rows: 584 stale slots (ra = 0); of the 4,266 valid ones about half re-sent.
  const ImportFileReport& uwb = report.files.at("uwb_ranges.csv");
  EXPECT_EQ(uwb.rows_read, 4850);
  EXPECT_EQ(uwb.skipped.at("ra = 0 (stale slot)"), 584);
  EXPECT_GT(uwb.skipped.at("the anchor's previous range re-sent"), 1500);
  EXPECT_EQ(static_cast<size_t>(uwb.kept), rec.uwb.size());
  EXPECT_GT(rec.uwb.size(), 1800u);
  EXPECT_GT(rec.imu.size(), 4500u);
  EXPECT_TRUE(
      std::is_sorted(rec.imu.begin(), rec.imu.end(),
                     [](const ImuSample& a, const ImuSample& b) { return a.t_ns < b.t_ns; }));
  EXPECT_GE(rec.imu.front().t_ns, 0);
  // At rest the accelerometer reads gravity.
  EXPECT_NEAR(rec.imu.front().acc.norm(), 9.81, 0.5);

  // The anchor frame has z down (the IMU's specific force against the GT's
  // acceleration says so): the recording is turned to rovar's z up, heights >= 0.
  const auto has_note = [&](const std::string& text) {
    return std::any_of(report.notes.begin(), report.notes.end(),
                       [&](const std::string& n) { return n.find(text) != std::string::npos; });
  };
  EXPECT_TRUE(has_note("anchor frame up: -z")) << "the up test";
  EXPECT_TRUE(has_note("turned by pi about x"));
  for (const Anchor& a : rec.anchors) EXPECT_GE(a.p_w_anchor.z(), 0.0) << a.id;

  // The fitted GT explains the ranges (NOTES.md: ~0.08 m without lever arm or offsets)
  // and spans the walk's heights (0.8 to 1.8 m in the source's frame).
  std::vector<double> e, z;
  for (const UwbRange& r : rec.uwb) {
    Eigen::Vector3d p;
    if (!GtAt(rec, r.t_ns, &p)) continue;
    e.push_back(r.range_m - (p - rec.FindAnchor(r.anchor)->p_w_anchor).norm());
  }
  for (const GtSample& s : rec.gt) z.push_back(*s.z);
  ASSERT_GT(e.size(), 1500u);
  std::vector<double> abs_e;
  for (double v : e) abs_e.push_back(std::abs(v));
  EXPECT_LT(Median(abs_e), 0.12);
  EXPECT_GT(*std::max_element(z.begin(), z.end()) - *std::min_element(z.begin(), z.end()), 0.8);
  EXPECT_GE(*std::min_element(z.begin(), z.end()), 0.0);

  ASSERT_EQ(baselines.count("device"), 1u);
  EXPECT_EQ(baselines.at("device").agent, "a0");
  EXPECT_GT(baselines.at("device").points.size(), 900u);

  TempDir dir;
  WriteRecording(rec, dir.path());
  const Recording back = ReadRecording(dir.path());
  EXPECT_EQ(back.meta, rec.meta);
  EXPECT_EQ(back.uwb.size(), rec.uwb.size());
  EXPECT_EQ(back.imu.size(), rec.imu.size());
  EXPECT_EQ(back.gt.size(), rec.gt.size());
  EXPECT_FALSE(HasError(CheckRecording(back, dir.path())));
}

TEST(ImportIsas, MalformedCopyNamesFileAndLine) {
  SKIP_WITHOUT(kIsas);
  TempDir dir;
  const std::string run = dir.File("ISAS-Walk1");
  fs::create_directories(run);
  const std::string src = SharedDataPath(kIsas) + "/ISAS-Walk1";
  for (const auto& entry : fs::directory_iterator(src)) {
    fs::copy_file(entry.path(), fs::path(run) / entry.path().filename());
  }
  const std::string ranges = ReadFile(src + "/uwb_ranges.csv");
  const auto import_with = [&](const std::string& text) {
    WriteFile(run + "/uwb_ranges.csv", text);
    return ErrorOf([&] { ImportIsas(dir.path(), ImportOptions{}); });
  };
  EXPECT_EQ(import_with(ranges), "(no error)");
  std::string error = import_with(WithField(ranges, 10, 9, ',', "abc"));
  EXPECT_NE(error.find("uwb_ranges.csv:10:10 (range)"), std::string::npos) << error;
  error = import_with(WithField(ranges, 12, 17, ',', "2"));
  EXPECT_NE(error.find("uwb_ranges.csv:12:18 (ra): expected ra 0 or 1"), std::string::npos)
      << error;
  error = import_with(WithField(ranges, 20, 4, ',', "1234"));
  EXPECT_NE(error.find("anchor not in anchor_list.csv"), std::string::npos) << error;
  ImportOptions walk2;
  walk2.run = "ISAS-Walk2";  // not there: named, not replaced by the source folder
  error = ErrorOf([&] { ImportIsas(dir.path(), walk2); });
  EXPECT_NE(error.find("ISAS-Walk2"), std::string::npos) << error;
}

}  // namespace
}  // namespace rovar::io
