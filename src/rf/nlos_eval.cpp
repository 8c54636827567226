// NLoS identification: the feature sets, the options' checks, binary metrics, the
// JaronFontaine reader, and the benchmark.
//
// The benchmark's held-apart evaluation (IIoT_20 is all LoS, so "train on one campaign,
// test on the other" cannot measure F1; IIoT_19 holds both classes over 14 static tag
// locations):
//   - "west->east" / "east->west": IIoT_19's locations split into two sites by the tag
//     position, x_tag below / above the median x over the locations (7 + 7 locations:
//     the two halves of the hall); train on one, test on the other.
//   - "LOLO": leave one location out, 14 folds; the confusion is pooled over the folds
//     (every row is tested exactly once) and the per-fold accuracy is summarised.
//   - "IIoT_19->IIoT_20": train on all of IIoT_19, test on the other campaign, which is
//     LoS only: accuracy is the specificity and F1 is undefined (n/a).
// No location is ever in both the training and the test side (CHECKed); the model's own
// grid search also validates on held-out locations (see nlos_classifier.cpp).
#include <glog/logging.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string_view>

#include "io/table.hpp"
#include "rovar/error.hpp"
#include "rovar/rf/nlos_classifier.hpp"

namespace rovar::rf {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kOtherCampaignLocationOffset = 100;  // IIoT_20 location ids in the rows

double Ratio(int num, int den) { return den > 0 ? static_cast<double>(num) / den : kNaN; }

// An integer field that may be written as a float ("3" or "3.0"), |value| <= 1e9.
int IntegerField(const io::Row& row, int column) {
  const double v = row.Double(column);
  if (v != std::round(v) || std::abs(v) > 1e9) throw row.Error(column, "expected an integer");
  return static_cast<int>(v);
}

// The next row of a strict table (every row has the header's field count).
bool NextStrictRow(io::Table* table, io::Row* row) {
  if (!table->Next(row)) return false;
  row->CheckColumnCount(static_cast<int>(table->header().size()));
  return true;
}

bool ParseNlosLabel(std::string_view text, bool* nlos) {
  if (text == "LOS" || text == "los") {
    *nlos = false;
    return true;
  }
  if (text == "NLOS" || text == "nlos") {
    *nlos = true;
    return true;
  }
  return false;
}

}  // namespace

// ---- features ------------------------------------------------------------------------

const char* ToString(NlosFeatureSet set) {
  switch (set) {
    case NlosFeatureSet::kRangePower:
      return "range_power";
    case NlosFeatureSet::kAllDiagnostics:
      return "all_diagnostics";
  }
  return "?";
}

bool ParseNlosFeatureSet(const std::string& name, NlosFeatureSet* set, std::string* error) {
  for (NlosFeatureSet candidate : {NlosFeatureSet::kRangePower, NlosFeatureSet::kAllDiagnostics}) {
    if (name == ToString(candidate)) {
      *set = candidate;
      return true;
    }
  }
  if (error != nullptr) {
    *error = "unknown feature set '" + name + "' (valid: range_power, all_diagnostics)";
  }
  return false;
}

int FeatureDimension(NlosFeatureSet set) { return set == NlosFeatureSet::kRangePower ? 4 : 11; }

bool HasFeatures(const NlosFeatures& f, NlosFeatureSet set) {
  const bool core =
      std::isfinite(f.range_m) && std::isfinite(f.rx_power_dbm) && std::isfinite(f.fp_power_dbm);
  if (!core || set == NlosFeatureSet::kRangePower) return core;
  const auto positive = [](const std::optional<double>& v) {
    return v.has_value() && std::isfinite(*v) && *v > 0.0;
  };
  const auto finite = [](const std::optional<double>& v) {
    return v.has_value() && std::isfinite(*v);
  };
  return finite(f.cir_power) && *f.cir_power >= 0.0 && positive(f.preamble_count) &&
         positive(f.std_noise) && finite(f.fp_ampl1) && finite(f.fp_ampl2) && finite(f.fp_ampl3);
}

std::vector<double> FeatureVector(const NlosFeatures& f, NlosFeatureSet set) {
  CHECK(HasFeatures(f, set)) << "range lacks the fields of feature set " << ToString(set);
  std::vector<double> v = {f.range_m, f.rx_power_dbm, f.fp_power_dbm, f.RxMinusFpDb()};
  if (set == NlosFeatureSet::kAllDiagnostics) {
    const double max_ampl =
        std::max({std::abs(*f.fp_ampl1), std::abs(*f.fp_ampl2), std::abs(*f.fp_ampl3), 1e-9});
    v.push_back(*f.preamble_count);
    v.push_back(*f.cir_power);
    v.push_back(*f.std_noise);
    v.push_back(*f.fp_ampl1);
    v.push_back(*f.fp_ampl2);
    v.push_back(*f.fp_ampl3);
    v.push_back(20.0 * std::log10(max_ampl / *f.std_noise));
  }
  CHECK_EQ(static_cast<int>(v.size()), FeatureDimension(set));
  return v;
}

bool NlosClassifierOptions::IsValid(std::string* error) const {
  const auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (model != "auto" && model != "rule" && model != "svm" && model != "logreg" &&
      model != "rtrees") {
    return fail("model must be one of rule, svm, logreg, rtrees, auto; got '" + model + "'");
  }
  if (validation_folds < 2 || validation_folds > 20)
    return fail("validation_folds must be in [2, 20]");
  const auto bad_cap = [](int cap) { return cap < 0 || (cap > 0 && cap < 20); };
  if (bad_cap(grid_max_train_samples))
    return fail("grid_max_train_samples must be 0 (all) or >= 20");
  if (bad_cap(grid_max_validation_samples)) {
    return fail("grid_max_validation_samples must be 0 (all) or >= 20");
  }
  if (bad_cap(max_train_samples)) return fail("max_train_samples must be 0 (all) or >= 20");
  if (bad_cap(svm_max_train_samples)) return fail("svm_max_train_samples must be 0 (all) or >= 20");
  return true;
}

// ---- metrics -------------------------------------------------------------------------

void NlosConfusion::Add(bool truth_nlos, bool predicted_nlos) {
  if (truth_nlos) {
    ++(predicted_nlos ? tp : fn);
  } else {
    ++(predicted_nlos ? fp : tn);
  }
}

NlosConfusion& NlosConfusion::operator+=(const NlosConfusion& o) {
  tp += o.tp;
  fp += o.fp;
  tn += o.tn;
  fn += o.fn;
  return *this;
}

NlosMetrics ComputeNlosMetrics(const NlosConfusion& c) {
  NlosMetrics m;
  m.confusion = c;
  m.accuracy = Ratio(c.tp + c.tn, c.total());
  m.precision = Ratio(c.tp, c.tp + c.fp);
  m.recall = Ratio(c.tp, c.tp + c.fn);
  m.specificity = Ratio(c.tn, c.tn + c.fp);
  m.f1 = (c.tp + c.fn) > 0 ? Ratio(2 * c.tp, 2 * c.tp + c.fp + c.fn) : kNaN;
  return m;
}

NlosMetrics EvaluateNlos(const NlosClassifier& classifier, const std::vector<NlosSample>& samples) {
  std::vector<NlosFeatures> features;
  features.reserve(samples.size());
  for (const NlosSample& s : samples) features.push_back(s.features);
  const std::vector<NlosPrediction> predictions = classifier.Predict(features);
  NlosConfusion confusion;
  for (size_t i = 0; i < samples.size(); ++i) confusion.Add(samples[i].nlos, predictions[i].nlos);
  return ComputeNlosMetrics(confusion);
}

// ---- data ----------------------------------------------------------------------------

NlosDataset ReadJaronFontaineNlos(const std::string& dataset_dir, const std::string& campaign) {
  io::Table features(dataset_dir + "/features_" + campaign + ".csv");
  io::Table meta(dataset_dir + "/meta_" + campaign + ".csv");
  features.ReadHeader();
  meta.ReadHeader();
  const int c_a1 = features.Column("fp_ampl1"), c_a2 = features.Column("fp_ampl2"),
            c_a3 = features.Column("fp_ampl3"), c_noise = features.Column("std_noise"),
            c_cir = features.Column("CIRpower"), c_pacc = features.Column("RXPACC"),
            c_rx = features.Column("RX_power"), c_fp = features.Column("FP_power"),
            c_range = features.Column("estimated_range"), c_label = features.Column("label");
  const int m_loc = meta.Column("location_ID");
  const int m_anchor = meta.Column(meta.Has("anchorNumber") ? "anchorNumber" : "anchor_ID");
  const int m_range = meta.Column(meta.Has("estimated_range") ? "estimated_range" : "distance_UWB");
  const int m_nlos = meta.Column("NLOS");
  const bool has_tag = meta.Has("x_tag") && meta.Has("y_tag");
  const int m_x = has_tag ? meta.Column("x_tag") : 0, m_y = has_tag ? meta.Column("y_tag") : 0;

  NlosDataset data;
  data.name = campaign;
  io::Row row, meta_row;
  while (NextStrictRow(&features, &row)) {
    if (!NextStrictRow(&meta, &meta_row)) {
      throw DataError(meta.path(), 0, 0, "",
                      "fewer rows than " + features.path() + " (which goes on at line " +
                          std::to_string(row.line()) + ")");
    }
    NlosSample s;
    NlosFeatures& f = s.features;
    f.range_m = row.Double(c_range) / 1000.0;
    f.rx_power_dbm = row.Double(c_rx);
    f.fp_power_dbm = row.Double(c_fp);
    f.fp_ampl1 = row.Double(c_a1);
    f.fp_ampl2 = row.Double(c_a2);
    f.fp_ampl3 = row.Double(c_a3);
    f.std_noise = row.Double(c_noise);
    f.cir_power = row.Double(c_cir);
    f.preamble_count = row.Double(c_pacc);
    const int label = IntegerField(row, c_label);
    if (label != 0 && label != 1) throw row.Error(c_label, "expected 0 (LoS) or 1 (NLoS)");
    s.nlos = label == 1;
    bool meta_nlos = false;
    if (!ParseNlosLabel(meta_row.Raw(m_nlos), &meta_nlos)) {
      throw meta_row.Error(m_nlos, "expected LOS or NLOS");
    }
    if (meta_nlos != s.nlos) {
      throw meta_row.Error(m_nlos, "label disagrees with line " + std::to_string(row.line()) +
                                       " of " + features.path());
    }
    if (std::abs(meta_row.Double(m_range) / 1000.0 - f.range_m) > 0.0015) {
      throw meta_row.Error(m_range, "range disagrees with line " + std::to_string(row.line()) +
                                        " of " + features.path() + " (files not row-aligned)");
    }
    s.location_id = IntegerField(meta_row, m_loc);
    s.anchor_id = IntegerField(meta_row, m_anchor);
    if (has_tag) {
      s.x_tag_m = meta_row.Double(m_x) / 1000.0;
      s.y_tag_m = meta_row.Double(m_y) / 1000.0;
    }
    ++(s.nlos ? data.n_nlos : data.n_los);
    data.samples.push_back(std::move(s));
  }
  if (NextStrictRow(&meta, &meta_row)) {
    throw DataError(meta.path(), meta_row.line(), 0, "", "more rows than " + features.path());
  }
  if (data.samples.empty()) throw DataError(features.path(), 2, 0, "", "no data rows");
  return data;
}

// ---- benchmark -----------------------------------------------------------------------

bool NlosBenchmarkOptions::IsValid(std::string* error) const {
  const auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!std::isfinite(rule_threshold_db)) return fail("rule_threshold_db must be finite");
  if (feature_sets.empty()) return fail("feature_sets is empty");
  for (const std::string& m : models) {
    if (m != "svm" && m != "logreg" && m != "rtrees") {
      return fail("models may hold svm, logreg, rtrees; got '" + m + "'");
    }
  }
  if (!site_split && !leave_one_location_out && !los_only_site) return fail("no split selected");
  NlosClassifierOptions c = classifier;
  c.model = "auto";
  return c.IsValid(error);
}

namespace {

struct Split {
  std::string name;
  std::vector<std::vector<NlosSample>> train, test;  // one entry per fold
  bool all_feature_sets = true;                      // false: only the first feature set
};

std::vector<int> Locations(const std::vector<NlosSample>& samples) {
  std::set<int> ids;
  for (const NlosSample& s : samples) ids.insert(s.location_id);
  return {ids.begin(), ids.end()};
}

// "a x3, b x2" by decreasing count (ties: alphabetical); a single value as is.
std::string Summarise(const std::vector<std::string>& values) {
  std::map<std::string, int> counts;
  for (const std::string& v : values) ++counts[v];
  if (counts.size() == 1) return counts.begin()->first;
  std::vector<std::pair<std::string, int>> sorted(counts.begin(), counts.end());
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string out;
  for (const auto& [value, count] : sorted) {
    out += (out.empty() ? "" : ", ") + value + " x" + std::to_string(count);
  }
  return out;
}

// Accumulates one row over the folds of a split.
struct RowBuilder {
  NlosBenchmarkRow row;
  NlosConfusion pooled;
  std::vector<double> fold_accuracy;
  std::vector<std::string> params;
  std::set<int> train_locations, test_locations;

  void AddFold(const NlosMetrics& m,
               const std::string& p,
               int n_train,
               double seconds,
               const std::vector<int>& train_ids,
               const std::vector<int>& test_ids) {
    pooled += m.confusion;
    fold_accuracy.push_back(m.accuracy);
    params.push_back(p);
    row.n_train += n_train;
    row.train_seconds += seconds;
    train_locations.insert(train_ids.begin(), train_ids.end());
    test_locations.insert(test_ids.begin(), test_ids.end());
  }
  NlosBenchmarkRow Finish() {
    row.metrics = ComputeNlosMetrics(pooled);
    row.params = Summarise(params);
    row.train_locations.assign(train_locations.begin(), train_locations.end());
    row.test_locations.assign(test_locations.begin(), test_locations.end());
    if (fold_accuracy.size() > 1) {
      row.n_train /= static_cast<int>(fold_accuracy.size());
      double sum = 0.0;
      for (double a : fold_accuracy) sum += a;
      row.fold_accuracy_mean = sum / fold_accuracy.size();
      row.fold_accuracy_min = *std::min_element(fold_accuracy.begin(), fold_accuracy.end());
    }
    return row;
  }
};

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void RunSplit(const Split& split,
              const NlosBenchmarkOptions& options,
              std::vector<NlosBenchmarkRow>* rows) {
  const size_t folds = split.train.size();
  std::vector<std::vector<int>> train_ids(folds), test_ids(folds);
  for (size_t k = 0; k < folds; ++k) {
    train_ids[k] = Locations(split.train[k]);
    test_ids[k] = Locations(split.test[k]);
    for (int id : test_ids[k]) {
      CHECK(!std::binary_search(train_ids[k].begin(), train_ids[k].end(), id))
          << split.name << ": location " << id << " is in both train and test (leak)";
    }
  }
  const auto start_row = [&](const std::string& model, const std::string& features) {
    RowBuilder b;
    b.row.split = split.name;
    b.row.model = model;
    b.row.feature_set = features;
    return b;
  };
  // The rules (no feature-set dependence).
  char rule_name[32];
  std::snprintf(rule_name, sizeof(rule_name), "rule@%gdB", options.rule_threshold_db);
  RowBuilder fixed = start_row(rule_name, "rx-fp"), fitted = start_row("rule-fit", "rx-fp");
  const NlosClassifier rule = NlosClassifier::Rule(options.rule_threshold_db);
  for (size_t k = 0; k < folds; ++k) {
    fixed.AddFold(EvaluateNlos(rule, split.test[k]), rule.params(), 0, 0.0, train_ids[k],
                  test_ids[k]);
    NlosClassifierOptions o = options.classifier;
    o.model = "rule";
    const auto t0 = std::chrono::steady_clock::now();
    const NlosClassifier fit = NlosClassifier::Train(split.train[k], o);
    fitted.AddFold(EvaluateNlos(fit, split.test[k]), fit.params(),
                   static_cast<int>(split.train[k].size()), Seconds(t0), train_ids[k], test_ids[k]);
  }
  rows->push_back(fixed.Finish());
  rows->push_back(fitted.Finish());

  std::vector<NlosFeatureSet> feature_sets = options.feature_sets;
  if (!split.all_feature_sets) feature_sets.resize(1);
  for (NlosFeatureSet set : feature_sets) {
    const auto t_set = std::chrono::steady_clock::now();
    std::vector<RowBuilder> per_model;
    for (const std::string& model : options.models)
      per_model.push_back(start_row(model, ToString(set)));
    RowBuilder best = start_row("auto", ToString(set));
    for (size_t k = 0; k < folds; ++k) {
      double best_validation = -1.0;
      NlosMetrics best_metrics;
      std::string best_params;
      double fold_seconds = 0.0;
      for (size_t m = 0; m < options.models.size(); ++m) {
        NlosClassifierOptions o = options.classifier;
        o.model = options.models[m];
        o.feature_set = set;
        NlosTrainReport report;
        const auto t0 = std::chrono::steady_clock::now();
        const NlosClassifier c = NlosClassifier::Train(split.train[k], o, &report);
        const double seconds = Seconds(t0);
        fold_seconds += seconds;
        const NlosMetrics metrics = EvaluateNlos(c, split.test[k]);
        per_model[m].AddFold(metrics, report.params, report.train_samples, seconds, train_ids[k],
                             test_ids[k]);
        // As Train(model = "auto"): the first model of the best validation accuracy.
        if (report.validation_accuracy > best_validation) {
          best_validation = report.validation_accuracy;
          best_metrics = metrics;
          best_params = report.model;
        }
      }
      best.AddFold(best_metrics, best_params, static_cast<int>(split.train[k].size()), fold_seconds,
                   train_ids[k], test_ids[k]);
    }
    for (RowBuilder& b : per_model) rows->push_back(b.Finish());
    if (!options.models.empty()) rows->push_back(best.Finish());
    if (options.progress) {
      char line[160];
      std::snprintf(line, sizeof(line), "nlos-benchmark: %s, %s done (%zu fold%s, %.1f s)",
                    split.name.c_str(), ToString(set), folds, folds == 1 ? "" : "s",
                    Seconds(t_set));
      options.progress(line);
    }
  }
}

}  // namespace

std::vector<NlosBenchmarkRow> RunNlosBenchmark(const std::string& dataset_dir,
                                               const NlosBenchmarkOptions& options) {
  std::string error;
  CHECK(options.IsValid(&error)) << error;
  const NlosDataset iiot19 = ReadJaronFontaineNlos(dataset_dir, "IIoT_19");
  std::vector<Split> splits;
  if (options.site_split) {
    // Sites: the locations west / east of the median tag x over the locations.
    std::map<int, double> x_of_location;
    for (const NlosSample& s : iiot19.samples) x_of_location[s.location_id] = s.x_tag_m;
    std::vector<double> xs;
    for (const auto& [id, x] : x_of_location) {
      if (!std::isfinite(x))
        throw DataError(dataset_dir, 0, 0, "x_tag", "IIoT_19 lacks tag positions");
      xs.push_back(x);
    }
    std::sort(xs.begin(), xs.end());
    const double median = 0.5 * (xs[(xs.size() - 1) / 2] + xs[xs.size() / 2]);
    std::vector<NlosSample> west, east;
    for (const NlosSample& s : iiot19.samples) (s.x_tag_m < median ? west : east).push_back(s);
    if (west.empty() || east.empty()) {
      throw DataError(dataset_dir, 0, 0, "x_tag", "cannot split the locations into two sites");
    }
    splits.push_back({"west->east", {west}, {east}});
    splits.push_back({"east->west", {east}, {west}});
  }
  if (options.leave_one_location_out) {
    Split lolo{"LOLO", {}, {}, options.lolo_all_feature_sets};
    for (int id : Locations(iiot19.samples)) {
      std::vector<NlosSample> train, test;
      for (const NlosSample& s : iiot19.samples) (s.location_id == id ? test : train).push_back(s);
      lolo.train.push_back(std::move(train));
      lolo.test.push_back(std::move(test));
    }
    splits.push_back(std::move(lolo));
  }
  if (options.los_only_site) {
    NlosDataset iiot20 = ReadJaronFontaineNlos(dataset_dir, "IIoT_20");
    for (NlosSample& s : iiot20.samples) s.location_id += kOtherCampaignLocationOffset;
    splits.push_back({"IIoT_19->IIoT_20", {iiot19.samples}, {std::move(iiot20.samples)}});
  }
  std::vector<NlosBenchmarkRow> rows;
  for (const Split& split : splits) RunSplit(split, options, &rows);
  return rows;
}

std::string FormatNlosBenchmark(const std::vector<NlosBenchmarkRow>& rows) {
  const auto pct = [](double v) {
    char buf[16];
    if (std::isnan(v)) return std::string("n/a");
    std::snprintf(buf, sizeof(buf), "%.1f", 100.0 * v);
    return std::string(buf);
  };
  std::ostringstream out;
  out << "# NLoS identification on JaronFontaine IIoT (DW1000 diagnostics; positive = NLoS).\n"
      << "# west->east / east->west: IIoT_19 tag locations split at the median tag x (7 + 7);\n"
      << "# LOLO: leave one of 14 locations out, confusion pooled, fold acc mean/min;\n"
      << "# IIoT_19->IIoT_20: other campaign, LoS only (acc = specificity, F1 n/a).\n"
      << "# No location is in both train and test. Figures in %.\n";
  char line[512];
  std::snprintf(line, sizeof(line), "%-17s %-9s %-15s %6s %6s %6s %6s %6s %11s %6s %7s  %s\n",
                "split", "model", "features", "acc", "F1", "prec", "recall", "spec", "fold mn/min",
                "n_test", "train_s", "params");
  out << line;
  for (const NlosBenchmarkRow& r : rows) {
    const std::string folds = std::isnan(r.fold_accuracy_mean)
                                  ? std::string("-")
                                  : pct(r.fold_accuracy_mean) + "/" + pct(r.fold_accuracy_min);
    std::snprintf(line, sizeof(line), "%-17s %-9s %-15s %6s %6s %6s %6s %6s %11s %6d %7.2f  %s\n",
                  r.split.c_str(), r.model.c_str(), r.feature_set.c_str(),
                  pct(r.metrics.accuracy).c_str(), pct(r.metrics.f1).c_str(),
                  pct(r.metrics.precision).c_str(), pct(r.metrics.recall).c_str(),
                  pct(r.metrics.specificity).c_str(), folds.c_str(), r.metrics.confusion.total(),
                  r.train_seconds, r.params.c_str());
    out << line;
  }
  return out.str();
}

}  // namespace rovar::rf
