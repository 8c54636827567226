#include "rf/selector_chain.hpp"

// Slot features, per-slot cv::ml classifiers and the classifier chain of the anchor
// selector. The design is documented at the top of src/rf/anchor_selector.cpp.

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>

#include "rovar/error.hpp"

namespace rovar::rf::selector {
namespace {

constexpr float kConstantMargin = 1000.0f;  // beats any SVM / LR / RTrees margin
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool IsMaskColumn(const FeatureLayout& layout, int column) {
  return column % layout.PerSlot() == 0;
}

void NormaliseInPlace(const std::vector<float>& mean,
                      const std::vector<float>& stddev,
                      float* row) {
  for (size_t c = 0; c < mean.size(); ++c) {
    row[c] = std::isfinite(row[c]) ? (row[c] - mean[c]) / stddev[c] : 0.0f;
  }
}

cv::FileNode Require(const cv::FileNode& node, const char* key, const std::string& file) {
  const cv::FileNode child = node[key];
  if (child.empty()) throw DataError(file, 0, 0, key, "missing in the anchor selector model");
  return child;
}

double RequireReal(const cv::FileNode& node, const char* key, const std::string& file) {
  const cv::FileNode child = Require(node, key, file);
  if (!child.isReal() && !child.isInt()) {
    throw DataError(file, 0, 0, key, "expected a number in the anchor selector model");
  }
  return static_cast<double>(child);
}

std::vector<float> ReadVector(const cv::FileNode& node,
                              const char* key,
                              size_t size,
                              const std::string& file) {
  cv::Mat m;
  Require(node, key, file) >> m;
  if (m.type() != CV_32F || m.total() != size) {
    throw DataError(file, 0, 0, key,
                    "expected " + std::to_string(size) + " floats in the anchor selector model");
  }
  return std::vector<float>(m.begin<float>(), m.end<float>());
}

}  // namespace

const char* ToString(ClassifierKind kind) {
  switch (kind) {
    case ClassifierKind::kSvm:
      return "svm";
    case ClassifierKind::kLogReg:
      return "logreg";
    case ClassifierKind::kRTrees:
      return "rtrees";
  }
  return "?";
}

std::optional<ClassifierKind> ParseClassifierKind(const std::string& text) {
  if (text == "svm") return ClassifierKind::kSvm;
  if (text == "logreg") return ClassifierKind::kLogReg;
  if (text == "rtrees") return ClassifierKind::kRTrees;
  return std::nullopt;
}

std::string Hyper::Describe(ClassifierKind kind) const {
  std::ostringstream out;
  switch (kind) {
    case ClassifierKind::kSvm:
      out << "C=" << c << " gamma=" << gamma_scale << "/dim";
      break;
    case ClassifierKind::kLogReg:
      out << "learning_rate=" << learning_rate << " iterations=" << iterations;
      break;
    case ClassifierKind::kRTrees:
      out << "max_depth=" << max_depth << " min_samples=" << min_samples << " trees=" << trees;
      break;
  }
  return out.str();
}

std::vector<Hyper> HyperGrid(ClassifierKind kind) {
  std::vector<Hyper> grid;
  switch (kind) {
    case ClassifierKind::kSvm:
      for (double c : {1.0, 10.0, 100.0}) {
        for (double g : {0.5, 2.0}) {
          Hyper h;
          h.c = c;
          h.gamma_scale = g;
          grid.push_back(h);
        }
      }
      break;
    case ClassifierKind::kLogReg:
      for (double lr : {0.3, 1.0}) {
        for (int it : {100, 300}) {
          Hyper h;
          h.learning_rate = lr;
          h.iterations = it;
          grid.push_back(h);
        }
      }
      break;
    case ClassifierKind::kRTrees:
      for (int depth : {6, 12}) {
        for (int min_samples : {2, 10}) {
          for (int trees : {20, 50}) {
            Hyper h;
            h.max_depth = depth;
            h.min_samples = min_samples;
            h.trees = trees;
            grid.push_back(h);
          }
        }
      }
      break;
  }
  return grid;
}

std::vector<int> SlotOrder(const std::vector<AnchorReading>& readings, int max_slots) {
  std::vector<int> order(readings.size());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](int i) {
    const double r = readings[i].range.range_m;
    return std::isfinite(r) ? r : std::numeric_limits<double>::infinity();
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (key(a) != key(b)) return key(a) < key(b);
    if (readings[a].range.anchor != readings[b].range.anchor) {
      return readings[a].range.anchor < readings[b].range.anchor;
    }
    return a < b;
  });
  if (static_cast<int>(order.size()) > max_slots) order.resize(max_slots);
  return order;
}

bool HasPower(const std::vector<AnchorReading>& readings, const std::vector<int>& order) {
  for (int i : order) {
    if (!readings[i].rx_power_dbm || !std::isfinite(*readings[i].rx_power_dbm)) return false;
  }
  return true;
}

void RawFeatures(const FeatureLayout& layout,
                 const std::vector<AnchorReading>& readings,
                 const std::vector<int>& order,
                 float* out) {
  const int per_slot = layout.PerSlot();
  for (int s = 0; s < layout.max_slots; ++s) {
    float* f = out + s * per_slot;
    std::fill(f, f + per_slot, kNaN);
    if (s >= static_cast<int>(order.size())) {
      f[0] = -1.0f;
      continue;
    }
    const AnchorReading& r = readings[order[s]];
    auto put = [&f](int column, const std::optional<double>& value) {
      if (value) f[column] = static_cast<float>(*value);
    };
    f[0] = 1.0f;
    f[1] = static_cast<float>(r.range.range_m);
    int column = 2;
    if (layout.power) put(column++, r.rx_power_dbm);
    if (layout.fp) {
      put(column++, r.fp_power_dbm);
      if (r.rx_power_dbm && r.fp_power_dbm)
        f[column] = static_cast<float>(*r.rx_power_dbm - *r.fp_power_dbm);
      ++column;
    }
    if (layout.context) {
      put(column++, r.fit_residual_m);
      put(column++, r.loo_residual_m);
      put(column++, r.leverage);
    }
    if (layout.los) put(column++, r.walls_predicted);
    DCHECK_EQ(column, per_slot);
  }
}

// ---------------------------------------------------------------- SlotClassifier

SlotClassifier SlotClassifier::Train(
    ClassifierKind kind, const Hyper& hyper, const cv::Mat& x, const cv::Mat& y, uint64_t seed) {
  CHECK_EQ(x.type(), CV_32F);
  CHECK_EQ(y.type(), CV_32S);
  CHECK_EQ(x.rows, y.rows);
  SlotClassifier c;
  c.kind_ = kind;
  c.dim_ = x.cols;
  const int n = x.rows;
  const int positives = n > 0 ? cv::countNonZero(y) : 0;
  if (n < 4 || positives == 0 || positives == n) {
    c.constant_ = true;
    c.constant_margin_ = (n > 0 && 2 * positives >= n) ? kConstantMargin : -kConstantMargin;
    return c;
  }
  c.constant_ = false;
  cv::theRNG().state = seed;
  switch (kind) {
    case ClassifierKind::kSvm: {
      c.svm_ = cv::ml::SVM::create();
      c.svm_->setType(cv::ml::SVM::C_SVC);
      c.svm_->setKernel(cv::ml::SVM::RBF);
      c.svm_->setC(hyper.c);
      c.svm_->setGamma(hyper.gamma_scale / std::max(1, x.cols));
      c.svm_->setTermCriteria(
          cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 20000, 1e-3));
      c.svm_->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y));
      // The sign of OpenCV's two-class decision value: positive votes for the first
      // class label (0 here). Calibrate it against the predicted labels, not by faith.
      const cv::Mat probe = x.rowRange(0, std::min(n, 200));
      cv::Mat raw, cls;
      c.svm_->predict(probe, raw, cv::ml::StatModel::RAW_OUTPUT);
      c.svm_->predict(probe, cls, 0);
      int agree = 0;
      for (int i = 0; i < probe.rows; ++i) {
        agree += ((raw.at<float>(i) < 0.0f) == (cls.at<float>(i) > 0.5f)) ? 1 : 0;
      }
      c.svm_sign_ = 2 * agree >= probe.rows ? -1.0f : 1.0f;
      break;
    }
    case ClassifierKind::kLogReg: {
      c.lr_ = cv::ml::LogisticRegression::create();
      // OpenCV's batch step is (alpha / n) times the mean gradient: alpha = rate * n.
      c.lr_->setLearningRate(hyper.learning_rate * n);
      c.lr_->setIterations(hyper.iterations);
      c.lr_->setRegularization(cv::ml::LogisticRegression::REG_L2);
      c.lr_->setTrainMethod(cv::ml::LogisticRegression::BATCH);
      c.lr_->setMiniBatchSize(1);
      c.lr_->setTermCriteria(cv::TermCriteria(cv::TermCriteria::COUNT, hyper.iterations, 0.0));
      cv::Mat yf;
      y.convertTo(yf, CV_32F);
      c.lr_->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, yf));
      c.lr_->get_learnt_thetas().convertTo(c.lr_theta_, CV_32F);
      CHECK_EQ(c.lr_theta_.total(), static_cast<size_t>(x.cols + 1));
      break;
    }
    case ClassifierKind::kRTrees: {
      c.rtrees_ = cv::ml::RTrees::create();
      c.rtrees_->setMaxDepth(hyper.max_depth);
      c.rtrees_->setMinSampleCount(hyper.min_samples);
      c.rtrees_->setCVFolds(0);
      c.rtrees_->setUseSurrogates(false);
      c.rtrees_->setMaxCategories(2);
      c.rtrees_->setRegressionAccuracy(0.0f);
      c.rtrees_->setActiveVarCount(0);  // sqrt(dim)
      c.rtrees_->setCalculateVarImportance(false);
      c.rtrees_->setTermCriteria(cv::TermCriteria(cv::TermCriteria::COUNT, hyper.trees, 0.0));
      cv::Mat var_type(x.cols + 1, 1, CV_8U, cv::Scalar(cv::ml::VAR_ORDERED));
      var_type.at<uchar>(x.cols) = cv::ml::VAR_CATEGORICAL;
      c.rtrees_->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y, cv::noArray(),
                                                 cv::noArray(), cv::noArray(), var_type));
      c.rtrees_trees_ = static_cast<float>(c.rtrees_->getRoots().size());
      CHECK_GT(c.rtrees_trees_, 0.0f);
      break;
    }
  }
  return c;
}

float SlotClassifier::Margin(const cv::Mat& row) const {
  if (constant_) return constant_margin_;
  DCHECK_EQ(row.cols, dim_);
  switch (kind_) {
    case ClassifierKind::kSvm:
      return svm_sign_ * svm_->predict(row, cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
    case ClassifierKind::kLogReg: {
      const float* theta = lr_theta_.ptr<float>();
      const float* v = row.ptr<float>();
      double z = theta[0];
      for (int i = 0; i < dim_; ++i) z += static_cast<double>(theta[i + 1]) * v[i];
      return static_cast<float>(1.0 / (1.0 + std::exp(-z)) - 0.5);
    }
    case ClassifierKind::kRTrees:
      // Two classes with RAW_OUTPUT: the sum over trees of the leaf labels (0 / 1), i.e.
      // the votes for label 1 (OpenCV's PREDICT_SUM); one pass instead of getVotes'
      // tree-by-tree calls.
      return rtrees_->predict(row, cv::noArray(), cv::ml::StatModel::RAW_OUTPUT) / rtrees_trees_ -
             0.5f;
  }
  return 0.0f;
}

void SlotClassifier::Write(cv::FileStorage& fs) const {
  fs << "constant" << (constant_ ? 1 : 0);
  if (constant_) {
    fs << "constant_margin" << constant_margin_;
    return;
  }
  if (kind_ == ClassifierKind::kSvm) fs << "svm_sign" << svm_sign_;
  fs << "model"
     << "{";
  switch (kind_) {
    case ClassifierKind::kSvm:
      svm_->write(fs);
      break;
    case ClassifierKind::kLogReg:
      lr_->write(fs);
      break;
    case ClassifierKind::kRTrees:
      rtrees_->write(fs);
      break;
  }
  fs << "}";
}

SlotClassifier SlotClassifier::Read(const cv::FileNode& node,
                                    ClassifierKind kind,
                                    int dim,
                                    const std::string& file) {
  SlotClassifier c;
  c.kind_ = kind;
  c.dim_ = dim;
  c.constant_ = RequireReal(node, "constant", file) != 0.0;
  if (c.constant_) {
    c.constant_margin_ = static_cast<float>(RequireReal(node, "constant_margin", file));
    return c;
  }
  const cv::FileNode model = Require(node, "model", file);
  int var_count = 0;
  switch (kind) {
    case ClassifierKind::kSvm:
      c.svm_sign_ = static_cast<float>(RequireReal(node, "svm_sign", file));
      c.svm_ = cv::ml::SVM::create();
      c.svm_->read(model);
      if (!c.svm_->isTrained()) throw DataError(file, 0, 0, "model", "SVM not trained");
      var_count = c.svm_->getVarCount();
      break;
    case ClassifierKind::kLogReg:
      c.lr_ = cv::ml::LogisticRegression::create();
      c.lr_->read(model);
      c.lr_->get_learnt_thetas().convertTo(c.lr_theta_, CV_32F);
      var_count = static_cast<int>(c.lr_theta_.total()) - 1;
      break;
    case ClassifierKind::kRTrees:
      c.rtrees_ = cv::ml::RTrees::create();
      c.rtrees_->read(model);
      if (!c.rtrees_->isTrained()) throw DataError(file, 0, 0, "model", "RTrees not trained");
      var_count = c.rtrees_->getVarCount();
      c.rtrees_trees_ = static_cast<float>(c.rtrees_->getRoots().size());
      break;
  }
  if (var_count != dim) {
    throw DataError(file, 0, 0, "model",
                    std::string(ToString(kind)) + " classifier takes " + std::to_string(var_count) +
                        " inputs, expected " + std::to_string(dim));
  }
  return c;
}

// ---------------------------------------------------------------- Chain

void Chain::Normalisation(const FeatureLayout& layout,
                          const std::vector<const SelectorSample*>& samples,
                          std::vector<float>* mean,
                          std::vector<float>* stddev) {
  const int dim = layout.BaseDim();
  std::vector<double> sum(dim, 0.0), sum2(dim, 0.0);
  std::vector<int> count(dim, 0);
  std::vector<float> raw(dim);
  for (const SelectorSample* s : samples) {
    RawFeatures(layout, s->readings, SlotOrder(s->readings, layout.max_slots), raw.data());
    for (int c = 0; c < dim; ++c) {
      if (!std::isfinite(raw[c])) continue;
      sum[c] += raw[c];
      sum2[c] += static_cast<double>(raw[c]) * raw[c];
      ++count[c];
    }
  }
  mean->assign(dim, 0.0f);
  stddev->assign(dim, 1.0f);
  for (int c = 0; c < dim; ++c) {
    if (IsMaskColumn(layout, c) || count[c] == 0) continue;
    const double m = sum[c] / count[c];
    const double var = std::max(0.0, sum2[c] / count[c] - m * m);
    (*mean)[c] = static_cast<float>(m);
    (*stddev)[c] = var > 1e-12 ? static_cast<float>(std::sqrt(var)) : 1.0f;
  }
}

ChainData Chain::BuildData(const FeatureLayout& layout,
                           const std::vector<float>& mean,
                           const std::vector<float>& stddev,
                           const std::vector<const SelectorSample*>& samples) {
  const int n = static_cast<int>(samples.size());
  const int base = layout.BaseDim();
  ChainData data;
  data.x = cv::Mat::zeros(n, layout.FullDim(), CV_32F);
  data.y = cv::Mat::zeros(n, layout.max_slots, CV_32S);
  data.heard = cv::Mat::zeros(n, layout.max_slots, CV_8U);
  for (int i = 0; i < n; ++i) {
    const SelectorSample& s = *samples[i];
    const std::vector<int> order = SlotOrder(s.readings, layout.max_slots);
    float* row = data.x.ptr<float>(i);
    RawFeatures(layout, s.readings, order, row);
    NormaliseInPlace(mean, stddev, row);
    const std::set<int> best(s.best_subset.begin(), s.best_subset.end());
    for (int j = 0; j < static_cast<int>(order.size()); ++j) {
      const int label = best.count(order[j]) ? 1 : 0;
      data.y.at<int>(i, j) = label;
      data.heard.at<uchar>(i, j) = 1;
      if (j < layout.max_slots - 1) row[base + j] = label ? 1.0f : -1.0f;
    }
  }
  return data;
}

Chain Chain::Train(const FeatureLayout& layout,
                   ClassifierKind kind,
                   const Hyper& hyper,
                   const std::vector<const SelectorSample*>& samples,
                   uint64_t seed) {
  std::vector<float> mean, stddev;
  Normalisation(layout, samples, &mean, &stddev);
  return Train(layout, kind, hyper, mean, stddev, BuildData(layout, mean, stddev, samples), seed);
}

Chain Chain::Train(const FeatureLayout& layout,
                   ClassifierKind kind,
                   const Hyper& hyper,
                   const std::vector<float>& mean,
                   const std::vector<float>& stddev,
                   const ChainData& data,
                   uint64_t seed) {
  Chain chain;
  chain.layout_ = layout;
  chain.kind_ = kind;
  chain.hyper_ = hyper;
  chain.mean_ = mean;
  chain.stddev_ = stddev;
  const int base = layout.BaseDim();
  for (int j = 0; j < layout.max_slots; ++j) {
    std::vector<int> rows;
    for (int i = 0; i < data.x.rows; ++i) {
      if (data.heard.at<uchar>(i, j)) rows.push_back(i);
    }
    cv::Mat x(static_cast<int>(rows.size()), base + j, CV_32F);
    cv::Mat y(static_cast<int>(rows.size()), 1, CV_32S);
    for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
      data.x.row(rows[r]).colRange(0, base + j).copyTo(x.row(r));
      y.at<int>(r) = data.y.at<int>(rows[r], j);
    }
    chain.slots_.push_back(SlotClassifier::Train(kind, hyper, x, y, seed + 7919 * j));
  }
  return chain;
}

std::vector<int> Chain::Select(const std::vector<AnchorReading>& readings,
                               const std::vector<int>& order,
                               int k) const {
  const int base = layout_.BaseDim();
  const int heard = static_cast<int>(order.size());
  std::vector<float> row(layout_.FullDim(), 0.0f);
  RawFeatures(layout_, readings, order, row.data());
  NormaliseInPlace(mean_, stddev_, row.data());
  std::vector<float> margin(heard);
  for (int j = 0; j < heard; ++j) {
    const cv::Mat input(1, base + j, CV_32F, row.data());
    margin[j] = slots_[j].Margin(input);
    if (j < layout_.max_slots - 1) row[base + j] = margin[j] > 0.0f ? 1.0f : -1.0f;
  }
  std::vector<int> slots(heard);
  std::iota(slots.begin(), slots.end(), 0);
  std::stable_sort(slots.begin(), slots.end(), [&](int a, int b) { return margin[a] > margin[b]; });
  slots.resize(std::min(k, heard));
  std::vector<int> selected;
  for (int s : slots) selected.push_back(order[s]);
  std::sort(selected.begin(), selected.end());
  return selected;
}

void Chain::Write(cv::FileStorage& fs) const {
  fs << "kind" << ToString(kind_);
  fs << "max_slots" << layout_.max_slots << "power" << (layout_.power ? 1 : 0) << "fp"
     << (layout_.fp ? 1 : 0) << "context" << (layout_.context ? 1 : 0) << "los"
     << (layout_.los ? 1 : 0);
  fs << "c" << hyper_.c << "gamma_scale" << hyper_.gamma_scale << "learning_rate"
     << hyper_.learning_rate << "iterations" << hyper_.iterations << "max_depth" << hyper_.max_depth
     << "min_samples" << hyper_.min_samples << "trees" << hyper_.trees;
  fs << "mean" << cv::Mat(mean_, false) << "stddev" << cv::Mat(stddev_, false);
  fs << "slots"
     << "[";
  for (const SlotClassifier& slot : slots_) {
    fs << "{";
    slot.Write(fs);
    fs << "}";
  }
  fs << "]";
}

Chain Chain::Read(const cv::FileNode& node, const std::string& file) {
  Chain chain;
  std::string kind_text;
  Require(node, "kind", file) >> kind_text;
  const std::optional<ClassifierKind> kind = ParseClassifierKind(kind_text);
  if (!kind) {
    throw DataError(file, 0, 0, "kind",
                    "unknown classifier '" + kind_text + "'; valid values: svm, logreg, rtrees");
  }
  chain.kind_ = *kind;
  chain.layout_.max_slots = static_cast<int>(RequireReal(node, "max_slots", file));
  chain.layout_.power = RequireReal(node, "power", file) != 0.0;
  chain.layout_.fp = RequireReal(node, "fp", file) != 0.0;
  chain.layout_.context = RequireReal(node, "context", file) != 0.0;
  chain.layout_.los = RequireReal(node, "los", file) != 0.0;
  if (chain.layout_.max_slots < 1 || chain.layout_.max_slots > 16 ||
      (chain.layout_.fp && !chain.layout_.power)) {
    throw DataError(file, 0, 0, "max_slots", "invalid feature layout in the anchor selector model");
  }
  chain.hyper_.c = RequireReal(node, "c", file);
  chain.hyper_.gamma_scale = RequireReal(node, "gamma_scale", file);
  chain.hyper_.learning_rate = RequireReal(node, "learning_rate", file);
  chain.hyper_.iterations = static_cast<int>(RequireReal(node, "iterations", file));
  chain.hyper_.max_depth = static_cast<int>(RequireReal(node, "max_depth", file));
  chain.hyper_.min_samples = static_cast<int>(RequireReal(node, "min_samples", file));
  chain.hyper_.trees = static_cast<int>(RequireReal(node, "trees", file));
  const size_t base = chain.layout_.BaseDim();
  chain.mean_ = ReadVector(node, "mean", base, file);
  chain.stddev_ = ReadVector(node, "stddev", base, file);
  for (float s : chain.stddev_) {
    if (!(s > 0.0f) || !std::isfinite(s)) {
      throw DataError(file, 0, 0, "stddev", "non-positive scale in the anchor selector model");
    }
  }
  const cv::FileNode slots = Require(node, "slots", file);
  if (!slots.isSeq() || static_cast<int>(slots.size()) != chain.layout_.max_slots) {
    throw DataError(file, 0, 0, "slots",
                    "expected " + std::to_string(chain.layout_.max_slots) + " slot classifiers");
  }
  int j = 0;
  for (cv::FileNodeIterator it = slots.begin(); it != slots.end(); ++it, ++j) {
    chain.slots_.push_back(
        SlotClassifier::Read(*it, chain.kind_, static_cast<int>(base) + j, file));
  }
  return chain;
}

SelectionAccuracyReport Accuracy(
    const std::vector<const SelectorSample*>& samples,
    const std::function<std::vector<int>(const std::vector<AnchorReading>&)>& select) {
  SelectionAccuracyReport report;
  long exact = 0, anchors_right = 0, anchors = 0;
  for (const SelectorSample* s : samples) {
    if (s->readings.empty()) continue;
    const std::vector<int> chosen = select(s->readings);
    const std::set<int> selected(chosen.begin(), chosen.end());
    const std::set<int> best(s->best_subset.begin(), s->best_subset.end());
    ++report.samples;
    exact += selected == best ? 1 : 0;
    for (int i = 0; i < static_cast<int>(s->readings.size()); ++i) {
      anchors_right += (selected.count(i) > 0) == (best.count(i) > 0) ? 1 : 0;
      ++anchors;
    }
  }
  if (report.samples > 0) report.subset_accuracy = static_cast<double>(exact) / report.samples;
  if (anchors > 0) report.per_anchor_accuracy = static_cast<double>(anchors_right) / anchors;
  return report;
}

}  // namespace rovar::rf::selector
