#include "rovar/rf/rf_report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "testing/temp_dir.hpp"

namespace rovar::rf {
namespace {

using testing::SharedDataAvailable;
using testing::SharedDataPath;
using testing::SourcePath;
using testing::TempDir;

// ---- ComputeSimRfFigures on a hand-made recording ----------------------------------

// 6 anchors around a 10 x 8 m room: A0-A2 LoS (exact ranges + 2 cm noise), N0-N2 NLoS
// (+0.8 m bias, 0.3 m noise). The tag walks along x at 1 m/s; one epoch per 0.1 s, the six
// ranges 5 ms apart.
Recording TwoClassRecording(bool with_truth) {
  Recording rec;
  rec.meta.tag_height_m = 1.0;
  rec.meta.agents = {"a"};
  const std::vector<std::pair<std::string, Eigen::Vector3d>> anchors = {
      {"A0", {0.0, 0.0, 2.5}}, {"A1", {10.0, 0.0, 2.4}}, {"A2", {5.0, 8.0, 2.6}},
      {"N0", {0.0, 8.0, 2.5}}, {"N1", {10.0, 8.0, 2.4}}, {"N2", {5.0, -1.0, 2.2}}};
  for (const auto& [id, p] : anchors) rec.anchors.push_back({id, p});
  std::mt19937_64 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  auto position = [](int64_t t_ns) { return Eigen::Vector3d(2.0 + NsToSeconds(t_ns), 4.0, 1.0); };
  for (int64_t t = 0; t <= 6 * kNsPerSecond; t += kNsPerSecond / 50) {
    const Eigen::Vector3d p = position(t);
    rec.gt.push_back({t, "a", p.x(), p.y(), std::nullopt});
  }
  for (int e = 1; e < 55; ++e) {
    for (size_t j = 0; j < anchors.size(); ++j) {
      const int64_t t = e * kNsPerSecond / 10 + static_cast<int64_t>(j) * 5'000'000;
      const bool nlos = anchors[j].first[0] == 'N';
      const double truth = (position(t) - anchors[j].second).norm();
      const double range = truth + (nlos ? 0.8 + 0.3 * unit(rng) : 0.02 * unit(rng));
      UwbRange r;
      r.t_ns = t;
      r.agent = "a";
      r.anchor = anchors[j].first;
      r.range_m = std::max(0.1, range);
      rec.uwb.push_back(r);
      if (with_truth)
        rec.uwb_truth.push_back({t, "a", anchors[j].first, nlos, nlos ? 1 : 0, truth});
    }
  }
  return rec;
}

TEST(ComputeSimRfFigures, SeparatesLosAndNlosRanges) {
  const Recording rec = TwoClassRecording(true);
  const SimRfFigures f = ComputeSimRfFigures({&rec});
  EXPECT_EQ(f.epochs, 54);
  EXPECT_EQ(f.epochs_without_truth, 0);
  EXPECT_EQ(f.los_only.count, 54);
  EXPECT_EQ(f.nlos_only.count, 54);
  EXPECT_EQ(f.mixed.count, 54);
  EXPECT_EQ(f.best3.count, 54);
  EXPECT_LT(f.los_only.median, 0.1);
  EXPECT_GT(f.nlos_only.median, 0.3);
  EXPECT_LT(f.los_only.median, f.mixed.median);
  EXPECT_LT(f.mixed.median, f.nlos_only.median);
  // The oracle may pick any 3, the LoS three included: never worse than them.
  EXPECT_LE(f.best3.median, f.los_only.median + 1e-9);
}

TEST(ComputeSimRfFigures, RecordingWithoutTruthCountsItsEpochs) {
  const Recording rec = TwoClassRecording(false);
  const SimRfFigures f = ComputeSimRfFigures({&rec});
  EXPECT_EQ(f.epochs, 0);
  EXPECT_EQ(f.epochs_without_truth, 54);
  EXPECT_EQ(f.mixed.count, 0);
  EXPECT_TRUE(std::isnan(f.mixed.median));
}

TEST(RfReportOptions, IsValid) {
  RfReportOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.config_dir.clear();
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("config_dir"), std::string::npos);
}

TEST(RealDataRfRows, MissingDatasetsGiveNoteRows) {
  TempDir empty;
  RfReportOptions options;
  options.data_dir = empty.path();
  options.quick = true;
  std::vector<std::string> notes;
  const std::vector<RfReportRow> rows = RealDataRfRows(options, &notes);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].table, kRfTableRcv);
  EXPECT_EQ(rows[1].table, kRfTableLias);
  EXPECT_EQ(rows[2].table, kRfTableCucudasluv);
  for (const RfReportRow& row : rows) {
    EXPECT_EQ(row.n, 0);
    EXPECT_NE(row.note.find("dataset missing"), std::string::npos) << row.note;
  }
}

// ---- Formatting ----------------------------------------------------------------------

TEST(FormatRfReport, OneBlockPerTableWithItsColumns) {
  RfReport report;
  RfReportRow a;
  a.table = kRfTableRcv;
  a.case_name = "sequence1";
  a.method = "rf all-4 raw";
  a.n = 10;
  a.median_m = 0.25;
  a.p90_m = 0.5;
  a.bias_m = 0.2;
  a.note = "note, with \"quotes\"";
  RfReportRow b;
  b.table = kRfTableSimSelection;
  b.case_name = "n=4 available";
  b.method = "chain (rtrees)";
  b.n = 3;
  b.subset_accuracy = 0.5;
  b.per_anchor_accuracy = 0.75;
  report.rows = {a, b};
  report.notes = {"a note"};
  const std::string text = FormatRfReport(report);
  const size_t rcv = text.find(std::string("== ") + kRfTableRcv);
  const size_t sel = text.find(std::string("== ") + kRfTableSimSelection);
  ASSERT_NE(rcv, std::string::npos);
  ASSERT_NE(sel, std::string::npos);
  EXPECT_LT(rcv, sel);
  const std::string rcv_block = text.substr(rcv, sel - rcv);
  EXPECT_NE(rcv_block.find("bias"), std::string::npos);
  EXPECT_EQ(rcv_block.find("subset"), std::string::npos);
  EXPECT_NE(rcv_block.find("0.250"), std::string::npos);
  const std::string sel_block = text.substr(sel);
  EXPECT_NE(sel_block.find("subset"), std::string::npos);
  EXPECT_NE(sel_block.find("0.750"), std::string::npos);
  EXPECT_NE(text.find("- a note"), std::string::npos);

  const std::string csv = FormatRfReportCsv(report);
  EXPECT_EQ(
      csv,
      "table,case,method,n,median_m,p90_m,bias_m,target_median_m,subset_accuracy,"
      "per_anchor_accuracy,note\n" +
          std::string(kRfTableRcv) +
          ",sequence1,rf all-4 raw,10,0.2500,0.5000,0.2000,,,,\"note, with \"\"quotes\"\"\"\n" +
          kRfTableSimSelection + ",n=4 available,chain (rtrees),3,,,,,0.5000,0.7500,\n");
}

// ---- The quick report ------------------------------------------------------------------
// Each part runs once per test process (ctest runs every test in its own process).

// The row, which must exist and have a finite median <= p90 over n > 0 errors.
const RfReportRow& Measured(const std::vector<RfReportRow>& rows,
                            const std::string& table,
                            const std::string& case_name,
                            const std::string& method) {
  static const RfReportRow kEmpty;
  for (const RfReportRow& row : rows) {
    if (row.table == table && row.case_name == case_name && row.method == method) {
      EXPECT_GT(row.n, 0) << case_name << " / " << method;
      EXPECT_TRUE(std::isfinite(row.median_m)) << case_name << " / " << method;
      EXPECT_TRUE(std::isfinite(row.p90_m)) << case_name << " / " << method;
      EXPECT_LE(row.median_m, row.p90_m) << case_name << " / " << method;
      return row;
    }
  }
  ADD_FAILURE() << "no row " << table << " / " << case_name << " / " << method;
  return kEmpty;
}

RfReportOptions QuickOptions() {
  RfReportOptions options;
  options.data_dir = SharedDataPath("");
  options.config_dir = SourcePath("config");
  options.quick = true;
  return options;
}

TEST(QuickRfReport, SimulatorTablesArePlausible) {
  int progress_lines = 0;
  std::vector<std::string> notes;
  const std::vector<RfReportRow> rows = SimulatorRfRows(
      QuickOptions(), &notes, [&progress_lines](const std::string&) { ++progress_lines; });
  EXPECT_GT(progress_lines, 5);
  EXPECT_FALSE(notes.empty());

  // Fig. 4 (quick: office-3 only).
  const std::string env = "office-3";
  const RfReportRow& los = Measured(rows, kRfTableSimFig4, env, "LoS ranges only (>= 3)");
  const RfReportRow& nlos = Measured(rows, kRfTableSimFig4, env, "NLoS ranges only (>= 3)");
  const RfReportRow& mixed = Measured(rows, kRfTableSimFig4, env, "all ranges (mixed)");
  const RfReportRow& best = Measured(rows, kRfTableSimFig4, env, "best 3 of all by GT");
  EXPECT_LT(los.median_m, nlos.median_m);
  EXPECT_LE(best.median_m, mixed.median_m);
  EXPECT_LE(best.median_m, los.median_m);
  EXPECT_GT(los.median_m, 0.01);
  EXPECT_LT(nlos.median_m, 3.0);
  EXPECT_DOUBLE_EQ(los.target_median_m, kPaperLosOnlyMedianM);
  EXPECT_DOUBLE_EQ(best.target_median_m, kPaperBest3MedianM);

  // Figs. 7-8.
  for (int n = 4; n <= 7; ++n) {
    const std::string c = "n=" + std::to_string(n) + " available";
    const RfReportRow* chain = nullptr;
    for (const RfReportRow& row : rows) {
      if (row.table == kRfTableSimSelection && row.case_name == c &&
          row.method.rfind("chain", 0) == 0) {
        chain = &row;
      }
    }
    ASSERT_NE(chain, nullptr) << c;
    EXPECT_GT(chain->n, 50) << c;
    EXPECT_GE(chain->subset_accuracy, 0.0) << c;
    EXPECT_LE(chain->subset_accuracy, 1.0) << c;
    EXPECT_GE(chain->per_anchor_accuracy, chain->subset_accuracy - 1e-12) << c;
    EXPECT_LE(chain->per_anchor_accuracy, 1.0) << c;
    const RfReportRow& oracle = Measured(rows, kRfTableSimSelection, c, "oracle best 3");
    const RfReportRow& all = Measured(rows, kRfTableSimSelection, c, "all " + std::to_string(n));
    EXPECT_LE(oracle.median_m, chain->median_m) << c;
    EXPECT_LE(oracle.median_m, all.median_m) << c;
  }
  const RfReportRow& oracle = Measured(rows, kRfTableSimSelection, env, "rf ATE, oracle best 3");
  const RfReportRow& all = Measured(rows, kRfTableSimSelection, env, "rf ATE, all anchors");
  const RfReportRow& chain = Measured(rows, kRfTableSimSelection, env, "rf ATE, chain");
  EXPECT_LE(oracle.median_m, all.median_m);
  EXPECT_LT(chain.median_m, 1.0);
}

TEST(QuickRfReport, RealDataTablesArePlausible) {
  const char* kRcv = "cjhhalla+RCV_uwb_dataset/sequence3";
  const char* kLias =
      "LIAS-CUHKSZ+Efficient-Pose-Estimation-via-UWB-measurements/Planar_Dataset/Dynamic";
  const char* kCucudasluv = "cucudasluv+UWB-dataset/Dynamic_measurements/NLOS/Trajectory_A/Case_1";
  for (const char* dataset : {kRcv, kLias, kCucudasluv}) {
    if (!SharedDataAvailable(dataset)) GTEST_SKIP() << dataset << " not in ../shared/data";
  }
  const std::vector<RfReportRow> rows = RealDataRfRows(QuickOptions());

  // RCV: a positive bias of a few decimetres (NOTES.md); removing it helps.
  const RfReportRow& residual = Measured(rows, kRfTableRcv, "sequence3", "range - |gt - anchor|");
  EXPECT_GT(residual.bias_m, 0.1);
  EXPECT_LT(residual.bias_m, 0.4);
  const RfReportRow& raw = Measured(rows, kRfTableRcv, "sequence3", "rf all-4 raw");
  const RfReportRow& loso = Measured(rows, kRfTableRcv, "sequence3", "rf all-4 loso-bias");
  EXPECT_LT(loso.median_m, raw.median_m);
  EXPECT_LT(raw.median_m, 0.5);
  // The leave-one-out bias comes from sequence 1, not from sequence 3 itself.
  const RfReportRow& other = Measured(rows, kRfTableRcv, "sequence1", "range - |gt - anchor|");
  EXPECT_DOUBLE_EQ(loso.bias_m, other.bias_m);

  // LIAS: the bias correction helps; the oracle K-subset beats nearest-K and all.
  const RfReportRow& all = Measured(rows, kRfTableLias, "fast", "rf all-8 raw");
  const RfReportRow& corrected = Measured(rows, kRfTableLias, "fast", "rf all-8 oracle-bias");
  EXPECT_LT(corrected.median_m, all.median_m);
  for (int k = 3; k <= 5; ++k) {
    const std::string ks = std::to_string(k);
    const RfReportRow& nearest = Measured(rows, kRfTableLias, "fast", "rf nearest-" + ks + " raw");
    const RfReportRow& oracle =
        Measured(rows, kRfTableLias, "fast", "rf oracle best-" + ks + " raw");
    EXPECT_LT(oracle.median_m, nearest.median_m) << k;
    EXPECT_LT(oracle.median_m, all.median_m) << k;
  }

  // cucudasluv: rf and the authors' estimates on the same runs and metric.
  for (const std::string run : {"LOS/Trajectory_A/Case_1", "NLOS/Trajectory_A/Case_1"}) {
    const RfReportRow& rf = Measured(rows, kRfTableCucudasluv, run, "rf all-4 raw");
    const RfReportRow& ls = Measured(rows, kRfTableCucudasluv, run, "LS (authors)");
    const RfReportRow& eskf = Measured(rows, kRfTableCucudasluv, run, "ESKF (authors)");
    const RfReportRow& ls_at_rf = Measured(rows, kRfTableCucudasluv, run, "LS (authors) @rf");
    EXPECT_LE(ls_at_rf.n, ls.n);
    // Poor far-field geometry: decimetres to metres, for every estimator.
    for (const RfReportRow* row : {&rf, &ls, &eskf}) {
      EXPECT_GT(row->median_m, 0.05) << run << " " << row->method;
      EXPECT_LT(row->median_m, 2.0) << run << " " << row->method;
    }
  }
}

}  // namespace
}  // namespace rovar::rf
