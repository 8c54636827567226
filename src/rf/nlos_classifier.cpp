// LoS / NLoS classifiers: the rule, the cv::ml models with their grid searches, save /
// load. The feature sets, the metrics, the reader and the benchmark are in nlos_eval.cpp.
//
// Training (NlosClassifier::Train):
//   1. the normalisation (mean, std per feature) is computed on all training samples;
//   2. the training locations are dealt into options.validation_folds folds (grouped
//      K-fold, seeded shuffle; stratified over samples when there is one location);
//   3. every grid point is fitted on each fold's fitting part (a stratified random
//      subsample of at most grid_max_train_samples) and scored by the accuracy pooled
//      over the held-out parts (each subsampled to grid_max_validation_samples); the
//      first best point is kept;
//   4. the kept point is refitted on all training samples (a subsample of at most
//      max_train_samples, svm_max_train_samples for the SVM).
// OpenCV's RNG is reseeded from options.seed before every fit, so training is
// deterministic for a fixed seed.
#include "rovar/rf/nlos_classifier.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <random>
#include <set>
#include <sstream>
#include <utility>

#include "rovar/error.hpp"

namespace rovar::rf {

namespace {

constexpr int kFormatVersion = 1;
constexpr char kFormatName[] = "rovar_nlos_classifier";

double Sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }

bool IsLearnedModel(const std::string& model) {
  return model == "svm" || model == "logreg" || model == "rtrees";
}

std::string FormatParam(double value) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", value);
  return buf;
}

// One grid point of one model.
struct GridPoint {
  std::string model;
  double a = 0.0;  // svm: C; logreg: effective learning rate; rtrees: max depth
  double b = 0.0;  // svm: gamma; logreg: iterations; rtrees: trees
  bool c = false;  // logreg: L2 regularisation on
  std::string Describe() const {
    if (model == "svm") return "C=" + FormatParam(a) + " gamma=" + FormatParam(b);
    if (model == "logreg") {
      return "lr=" + FormatParam(a) + " iters=" + FormatParam(b) + (c ? " reg=l2" : " reg=none");
    }
    return "depth=" + FormatParam(a) + " trees=" + FormatParam(b);
  }
};

// The grids, simplest point first (ties keep the earlier point). The SVM is RBF on
// normalised features; logreg is OpenCV's batch gradient descent, whose step is
// learning_rate / m times the mean gradient, so the rate is scaled by m to make the
// grid value the effective step. OpenCV's L2 has a fixed strength (lambda = 1 over m
// samples: negligible on thousands of rows), so it is tried at the longest fit only.
// Odd tree counts avoid tied votes.
std::vector<GridPoint> Grid(const std::string& model) {
  std::vector<GridPoint> grid;
  if (model == "svm") {
    for (double c : {0.3, 3.0, 30.0}) {
      for (double gamma : {0.1, 0.5}) grid.push_back({model, c, gamma, false});
    }
  } else if (model == "logreg") {
    grid.push_back({model, 0.1, 100.0, false});
    grid.push_back({model, 1.0, 100.0, false});
    grid.push_back({model, 1.0, 300.0, false});
    grid.push_back({model, 1.0, 300.0, true});
  } else if (model == "rtrees") {
    for (double depth : {4.0, 8.0, 16.0}) {
      for (double trees : {11.0, 31.0}) grid.push_back({model, depth, trees, false});
    }
  } else {
    LOG(FATAL) << "no grid for model " << model;
  }
  return grid;
}

}  // namespace

// ---- classifier --------------------------------------------------------------------

namespace {

// The trained state; NlosClassifier::Impl is this (a named type the helpers below take).
struct ModelState {
  std::string model;  // "rule" | "svm" | "logreg" | "rtrees"
  std::string params;
  NlosFeatureSet feature_set = NlosFeatureSet::kRangePower;
  double threshold_db = 6.0;
  std::vector<double> mean, scale;  // x_normalised = (x - mean) / scale
  cv::Ptr<cv::ml::SVM> svm;
  cv::Ptr<cv::ml::LogisticRegression> logreg;
  cv::Ptr<cv::ml::RTrees> rtrees;
  std::vector<double> theta;  // logreg: bias, then one weight per feature

  cv::Mat Normalised(const std::vector<const NlosFeatures*>& rows) const {
    const int dim = FeatureDimension(feature_set);
    cv::Mat x(static_cast<int>(rows.size()), dim, CV_32F);
    for (int r = 0; r < x.rows; ++r) {
      const std::vector<double> v = FeatureVector(*rows[r], feature_set);
      for (int c = 0; c < dim; ++c)
        x.at<float>(r, c) = static_cast<float>((v[c] - mean[c]) / scale[c]);
    }
    return x;
  }

  // NLoS scores in [0, 1] for rows of normalised features.
  std::vector<double> Scores(const cv::Mat& x) const {
    std::vector<double> scores(x.rows, 0.0);
    if (x.rows == 0) return scores;
    if (model == "logreg") {
      for (int r = 0; r < x.rows; ++r) {
        double z = theta[0];
        for (int c = 0; c < x.cols; ++c) z += theta[c + 1] * static_cast<double>(x.at<float>(r, c));
        scores[r] = Sigmoid(z);
      }
    } else if (model == "svm") {
      // For two classes OpenCV's decision value is positive for the first (smaller)
      // label, 0 = LoS, so the NLoS score is the logistic of its negation.
      cv::Mat raw;
      svm->predict(x, raw, cv::ml::StatModel::RAW_OUTPUT);
      for (int r = 0; r < x.rows; ++r) scores[r] = Sigmoid(-static_cast<double>(raw.at<float>(r)));
    } else if (model == "rtrees") {
      cv::Mat votes;  // row 0: class labels; row 1 + i: votes per class for sample i
      rtrees->getVotes(x, votes, 0);
      CHECK_EQ(votes.rows, x.rows + 1);
      int nlos_col = -1;
      for (int c = 0; c < votes.cols; ++c) {
        if (votes.at<int>(0, c) == 1) nlos_col = c;
      }
      for (int r = 0; r < x.rows; ++r) {
        double total = 0.0;
        for (int c = 0; c < votes.cols; ++c) total += votes.at<int>(r + 1, c);
        scores[r] = (nlos_col < 0 || total <= 0.0) ? 0.0 : votes.at<int>(r + 1, nlos_col) / total;
      }
    } else {
      LOG(FATAL) << "Scores on model " << model;
    }
    return scores;
  }
};

// Labelled rows of normalised features, as the cv::ml models want them.
struct Matrices {
  cv::Mat x;        // CV_32F, one row per sample
  cv::Mat y_int;    // CV_32S, 0 = LoS, 1 = NLoS
  cv::Mat y_float;  // CV_32F, same labels
};

// The rows `indices` of `all` (the normalised features of every training sample).
Matrices Rows(const cv::Mat& all,
              const std::vector<NlosSample>& samples,
              const std::vector<int>& indices) {
  Matrices m;
  const int n = static_cast<int>(indices.size());
  m.x.create(n, all.cols, CV_32F);
  m.y_int.create(n, 1, CV_32S);
  m.y_float.create(n, 1, CV_32F);
  for (int i = 0; i < n; ++i) {
    all.row(indices[i]).copyTo(m.x.row(i));
    const int label = samples[indices[i]].nlos ? 1 : 0;
    m.y_int.at<int>(i) = label;
    m.y_float.at<float>(i) = static_cast<float>(label);
  }
  return m;
}

// A stratified random subsample of at most `cap` indices (all when cap is 0 or larger),
// returned sorted.
std::vector<int> Subsample(const std::vector<NlosSample>& samples,
                           const std::vector<int>& indices,
                           int cap,
                           uint64_t seed) {
  if (cap <= 0 || static_cast<int>(indices.size()) <= cap) return indices;
  std::vector<int> by_class[2];
  for (int i : indices) by_class[samples[i].nlos ? 1 : 0].push_back(i);
  std::mt19937_64 rng(seed);
  std::vector<int> out;
  const double keep = static_cast<double>(cap) / static_cast<double>(indices.size());
  for (auto& group : by_class) {
    std::shuffle(group.begin(), group.end(), rng);
    const size_t n = std::max<size_t>(group.empty() ? 0 : 1,
                                      static_cast<size_t>(std::llround(keep * group.size())));
    out.insert(out.end(), group.begin(), group.begin() + std::min(n, group.size()));
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool HasBothClasses(const std::vector<NlosSample>& samples, const std::vector<int>& indices) {
  bool seen[2] = {false, false};
  for (int i : indices) seen[samples[i].nlos ? 1 : 0] = true;
  return seen[0] && seen[1];
}

// One fold of the grid search's cross-validation: fit on `fit`, score on `validation`.
struct Fold {
  std::vector<int> fit, validation;
};

// Grouped K-fold over the training samples: the locations, shuffled (seeded), are dealt
// round-robin into K folds, so no location is on both sides of a fold. With fewer than
// two locations (or when no grouping leaves both classes in every fitting part) the
// folds are stratified over samples instead. *grouped tells which was done.
std::vector<Fold> MakeFolds(const std::vector<NlosSample>& samples,
                            const NlosClassifierOptions& options,
                            bool* grouped) {
  std::set<int> location_set;
  for (const NlosSample& s : samples) location_set.insert(s.location_id);
  std::vector<int> locations(location_set.begin(), location_set.end());
  std::mt19937_64 rng(options.seed ^ 0x9e3779b97f4a7c15ULL);
  const int n = static_cast<int>(samples.size());
  if (locations.size() >= 2) {
    const int k = std::min<int>(options.validation_folds, static_cast<int>(locations.size()));
    for (int attempt = 0; attempt < 32; ++attempt) {
      std::shuffle(locations.begin(), locations.end(), rng);
      std::map<int, int> fold_of;
      for (size_t i = 0; i < locations.size(); ++i) fold_of[locations[i]] = static_cast<int>(i) % k;
      std::vector<Fold> folds(k);
      for (int i = 0; i < n; ++i) {
        const int f = fold_of[samples[i].location_id];
        for (int j = 0; j < k; ++j) (j == f ? folds[j].validation : folds[j].fit).push_back(i);
      }
      bool ok = true;
      for (const Fold& fold : folds) ok = ok && HasBothClasses(samples, fold.fit);
      if (ok) {
        *grouped = true;
        return folds;
      }
    }
  }
  std::vector<Fold> folds(options.validation_folds);
  std::vector<int> by_class[2];
  for (int i = 0; i < n; ++i) by_class[samples[i].nlos ? 1 : 0].push_back(i);
  std::vector<int> fold_of(n, 0);
  int next = 0;
  for (auto& group : by_class) {
    std::shuffle(group.begin(), group.end(), rng);
    for (int i : group) fold_of[i] = next++ % options.validation_folds;
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < options.validation_folds; ++j) {
      (j == fold_of[i] ? folds[j].validation : folds[j].fit).push_back(i);
    }
  }
  *grouped = false;
  return folds;
}

// Fits `point` into `impl` (which already holds the normalisation) on `m`.
void Fit(const GridPoint& point, const Matrices& m, uint64_t seed, ModelState* impl) {
  cv::setRNGSeed(static_cast<int>(seed & 0x7fffffff));
  impl->model = point.model;
  impl->params = point.Describe();
  impl->svm.reset();
  impl->logreg.reset();
  impl->rtrees.reset();
  impl->theta.clear();
  if (point.model == "svm") {
    impl->svm = cv::ml::SVM::create();
    impl->svm->setType(cv::ml::SVM::C_SVC);
    impl->svm->setKernel(cv::ml::SVM::RBF);
    impl->svm->setC(point.a);
    impl->svm->setGamma(point.b);
    impl->svm->setTermCriteria(
        cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 20000, 1e-4));
    CHECK(impl->svm->train(m.x, cv::ml::ROW_SAMPLE, m.y_int)) << "SVM training failed";
  } else if (point.model == "logreg") {
    impl->logreg = cv::ml::LogisticRegression::create();
    impl->logreg->setLearningRate(point.a * m.x.rows);
    impl->logreg->setIterations(static_cast<int>(point.b));
    impl->logreg->setRegularization(point.c ? cv::ml::LogisticRegression::REG_L2
                                            : cv::ml::LogisticRegression::REG_DISABLE);
    impl->logreg->setTrainMethod(cv::ml::LogisticRegression::BATCH);
    CHECK(impl->logreg->train(m.x, cv::ml::ROW_SAMPLE, m.y_float)) << "logreg training failed";
    const cv::Mat thetas = impl->logreg->get_learnt_thetas();
    CHECK_EQ(thetas.rows, 1);
    CHECK_EQ(thetas.cols, m.x.cols + 1);
    for (int c = 0; c < thetas.cols; ++c) impl->theta.push_back(thetas.at<float>(0, c));
  } else {
    impl->rtrees = cv::ml::RTrees::create();
    impl->rtrees->setMaxDepth(static_cast<int>(point.a));
    impl->rtrees->setMinSampleCount(5);
    impl->rtrees->setCVFolds(0);
    impl->rtrees->setUseSurrogates(false);
    impl->rtrees->setActiveVarCount(0);  // sqrt(dimension)
    impl->rtrees->setTermCriteria(
        cv::TermCriteria(cv::TermCriteria::MAX_ITER, static_cast<int>(point.b), 0.0));
    CHECK(impl->rtrees->train(m.x, cv::ml::ROW_SAMPLE, m.y_int)) << "RTrees training failed";
  }
}

int CountCorrect(const ModelState& impl, const Matrices& m) {
  const std::vector<double> scores = impl.Scores(m.x);
  int correct = 0;
  for (int i = 0; i < m.x.rows; ++i) correct += (scores[i] > 0.5) == (m.y_int.at<int>(i) == 1);
  return correct;
}

// The threshold (0.25 dB grid over 0..30 dB) of max training accuracy; ties: smallest.
double FitRuleThreshold(const std::vector<NlosSample>& samples) {
  double best_t = 6.0;
  int best_correct = -1;
  for (int k = 0; k <= 120; ++k) {
    const double t = 0.25 * k;
    int correct = 0;
    for (const NlosSample& s : samples) correct += (s.features.RxMinusFpDb() > t) == s.nlos;
    if (correct > best_correct) {
      best_correct = correct;
      best_t = t;
    }
  }
  return best_t;
}

}  // namespace

struct NlosClassifier::Impl : ModelState {};

NlosClassifier::NlosClassifier() : impl_(std::make_unique<Impl>()) {}
NlosClassifier::~NlosClassifier() = default;
NlosClassifier::NlosClassifier(NlosClassifier&&) noexcept = default;
NlosClassifier& NlosClassifier::operator=(NlosClassifier&&) noexcept = default;

NlosClassifier NlosClassifier::Rule(double threshold_db) {
  CHECK(std::isfinite(threshold_db));
  NlosClassifier c;
  c.impl_->model = "rule";
  c.impl_->threshold_db = threshold_db;
  c.impl_->params = "t=" + FormatParam(threshold_db) + "dB";
  return c;
}

NlosClassifier NlosClassifier::Train(const std::vector<NlosSample>& samples,
                                     const NlosClassifierOptions& options,
                                     NlosTrainReport* report) {
  std::string error;
  CHECK(options.IsValid(&error)) << error;
  std::vector<int> all(samples.size());
  std::iota(all.begin(), all.end(), 0);
  CHECK(HasBothClasses(samples, all)) << "training needs LoS and NLoS samples";
  for (const NlosSample& s : samples) {
    CHECK(HasFeatures(s.features, options.feature_set))
        << "a training sample lacks the fields of " << ToString(options.feature_set);
  }
  NlosTrainReport local;
  NlosTrainReport* rep = report != nullptr ? report : &local;
  *rep = NlosTrainReport();
  rep->train_samples = static_cast<int>(samples.size());
  std::set<int> train_locations;
  for (const NlosSample& s : samples) train_locations.insert(s.location_id);
  rep->train_locations = static_cast<int>(train_locations.size());

  if (options.model == "rule") {
    NlosClassifier c = Rule(FitRuleThreshold(samples));
    c.impl_->feature_set = options.feature_set;
    rep->model = "rule";
    rep->params = c.impl_->params;
    return c;
  }

  NlosClassifier c;
  Impl& impl = *c.impl_;
  impl.feature_set = options.feature_set;
  const int dim = FeatureDimension(options.feature_set);
  impl.mean.assign(dim, 0.0);
  impl.scale.assign(dim, 0.0);
  for (const NlosSample& s : samples) {
    const std::vector<double> v = FeatureVector(s.features, options.feature_set);
    for (int d = 0; d < dim; ++d) impl.mean[d] += v[d];
  }
  for (double& m : impl.mean) m /= static_cast<double>(samples.size());
  for (const NlosSample& s : samples) {
    const std::vector<double> v = FeatureVector(s.features, options.feature_set);
    for (int d = 0; d < dim; ++d) impl.scale[d] += (v[d] - impl.mean[d]) * (v[d] - impl.mean[d]);
  }
  for (double& s : impl.scale) {
    s = std::sqrt(s / static_cast<double>(samples.size()));
    if (!(s > 1e-12)) s = 1.0;  // a constant feature
  }

  std::vector<const NlosFeatures*> rows;
  rows.reserve(samples.size());
  for (const NlosSample& s : samples) rows.push_back(&s.features);
  const cv::Mat x_all = impl.Normalised(rows);

  const std::vector<Fold> folds = MakeFolds(samples, options, &rep->validation_grouped);
  std::vector<std::pair<Matrices, Matrices>> fold_rows;  // (fit, validation) per fold
  for (const Fold& fold : folds) {
    // (Only a tiny sample can leave a stratified fold without one class to fit.)
    if (!HasBothClasses(samples, fold.fit) || fold.validation.empty()) continue;
    fold_rows.emplace_back(
        Rows(x_all, samples,
             Subsample(samples, fold.fit, options.grid_max_train_samples, options.seed)),
        Rows(x_all, samples,
             Subsample(samples, fold.validation, options.grid_max_validation_samples,
                       options.seed)));
  }

  rep->validation_folds = static_cast<int>(fold_rows.size());

  std::vector<std::string> models;
  if (options.model == "auto") {
    models = {"logreg", "rtrees", "svm"};
  } else {
    models = {options.model};
  }
  GridPoint best;
  double best_accuracy = -1.0;
  for (const std::string& model : models) {
    for (const GridPoint& point : Grid(model)) {
      int correct = 0, total = 0;
      for (const auto& [fit, validation] : fold_rows) {
        Fit(point, fit, options.seed, &impl);
        correct += CountCorrect(impl, validation);
        total += validation.x.rows;
      }
      const double accuracy = total > 0 ? static_cast<double>(correct) / total : 0.0;
      rep->grid.push_back({point.model, point.Describe(), accuracy});
      VLOG(1) << "nlos grid " << point.Describe() << ": cross-validated accuracy " << accuracy;
      if (accuracy > best_accuracy) {
        best_accuracy = accuracy;
        best = point;
      }
    }
  }
  const int cap = best.model == "svm" ? options.svm_max_train_samples : options.max_train_samples;
  Fit(best, Rows(x_all, samples, Subsample(samples, all, cap, options.seed)), options.seed, &impl);
  rep->model = best.model;
  rep->params = best.Describe();
  rep->validation_accuracy = best_accuracy;
  return c;
}

NlosPrediction NlosClassifier::Predict(const NlosFeatures& features) const {
  return Predict(std::vector<NlosFeatures>{features}).front();
}

std::vector<NlosPrediction> NlosClassifier::Predict(
    const std::vector<NlosFeatures>& features) const {
  CHECK(trained()) << "NlosClassifier::Predict on an untrained classifier";
  std::vector<NlosPrediction> out(features.size());
  if (impl_->model == "rule") {
    for (size_t i = 0; i < features.size(); ++i) {
      CHECK(HasFeatures(features[i], NlosFeatureSet::kRangePower));
      const double margin = features[i].RxMinusFpDb() - impl_->threshold_db;
      out[i].nlos = margin > 0.0;
      out[i].score = Sigmoid(margin);
      if (!out[i].nlos) out[i].score = std::min(out[i].score, 0.5);  // margin 0: not NLoS
    }
    return out;
  }
  std::vector<const NlosFeatures*> rows;
  rows.reserve(features.size());
  for (const NlosFeatures& f : features) rows.push_back(&f);
  const std::vector<double> scores = impl_->Scores(impl_->Normalised(rows));
  for (size_t i = 0; i < features.size(); ++i) {
    out[i].score = scores[i];
    out[i].nlos = scores[i] > 0.5;
  }
  return out;
}

bool NlosClassifier::trained() const { return !impl_->model.empty(); }
const std::string& NlosClassifier::model() const { return impl_->model; }
const std::string& NlosClassifier::params() const { return impl_->params; }
NlosFeatureSet NlosClassifier::feature_set() const { return impl_->feature_set; }
double NlosClassifier::threshold_db() const { return impl_->threshold_db; }

// ---- save / load ---------------------------------------------------------------------

void NlosClassifier::Save(const std::string& path) const {
  CHECK(trained()) << "NlosClassifier::Save on an untrained classifier";
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    if (!fs.isOpened()) throw DataError(path, 0, 0, "", "cannot open for writing");
    fs << "format" << kFormatName;
    fs << "version" << kFormatVersion;
    fs << "model" << impl_->model;
    fs << "params" << impl_->params;
    fs << "feature_set" << ToString(impl_->feature_set);
    fs << "threshold_db" << impl_->threshold_db;
    if (impl_->model != "rule") {
      fs << "mean" << impl_->mean;
      fs << "scale" << impl_->scale;
      fs << "cv_model"
         << "{";
      if (impl_->svm) impl_->svm->write(fs);
      if (impl_->logreg) impl_->logreg->write(fs);
      if (impl_->rtrees) impl_->rtrees->write(fs);
      fs << "}";
    }
    fs.release();
  } catch (const cv::Exception& e) {
    throw DataError(path, 0, 0, "", std::string("cannot write: ") + e.what());
  }
}

NlosClassifier NlosClassifier::Load(const std::string& path) {
  NlosClassifier c;
  Impl& impl = *c.impl_;
  const auto fail = [&path](const std::string& field, const std::string& message) {
    return DataError(path, 0, 0, field, message);
  };
  try {
    if (!std::ifstream(path)) throw fail("", "cannot open the classifier file");
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) throw fail("", "cannot open the classifier file");
    const auto text = [&](const char* key) {
      const cv::FileNode node = fs[key];
      if (node.empty() || !node.isString()) throw fail(key, "missing or not a string");
      return static_cast<std::string>(node);
    };
    const auto number = [&](const char* key) {
      const cv::FileNode node = fs[key];
      if (node.empty() || !(node.isReal() || node.isInt()))
        throw fail(key, "missing or not a number");
      return static_cast<double>(node);
    };
    if (text("format") != kFormatName) throw fail("format", "not a rovar NLoS classifier file");
    if (number("version") != kFormatVersion) {
      throw fail("version",
                 "unsupported version (expected " + std::to_string(kFormatVersion) + ")");
    }
    impl.model = text("model");
    if (impl.model != "rule" && !IsLearnedModel(impl.model)) {
      throw fail("model", "unknown model '" + impl.model + "'");
    }
    impl.params = text("params");
    std::string error;
    if (!ParseNlosFeatureSet(text("feature_set"), &impl.feature_set, &error)) {
      throw fail("feature_set", error);
    }
    impl.threshold_db = number("threshold_db");
    if (!std::isfinite(impl.threshold_db)) throw fail("threshold_db", "not finite");
    if (impl.model == "rule") return c;

    const int dim = FeatureDimension(impl.feature_set);
    fs["mean"] >> impl.mean;
    fs["scale"] >> impl.scale;
    if (static_cast<int>(impl.mean.size()) != dim || static_cast<int>(impl.scale.size()) != dim) {
      throw fail("mean", "mean and scale need " + std::to_string(dim) + " values each");
    }
    for (int d = 0; d < dim; ++d) {
      if (!std::isfinite(impl.mean[d]) || !(impl.scale[d] > 0.0) || !std::isfinite(impl.scale[d])) {
        throw fail("scale", "mean must be finite and scale finite and > 0");
      }
    }
    const cv::FileNode node = fs["cv_model"];
    if (node.empty() || !node.isMap()) throw fail("cv_model", "missing");
    cv::Ptr<cv::ml::StatModel> stat;
    if (impl.model == "svm") {
      stat = impl.svm = cv::ml::SVM::create();
    } else if (impl.model == "logreg") {
      stat = impl.logreg = cv::ml::LogisticRegression::create();
    } else {
      stat = impl.rtrees = cv::ml::RTrees::create();
    }
    stat->read(node);
    if (!stat->isTrained()) throw fail("cv_model", "the model is empty");
    if (impl.logreg) {
      const cv::Mat thetas = impl.logreg->get_learnt_thetas();
      if (thetas.rows != 1 || thetas.cols != dim + 1 || thetas.type() != CV_32F) {
        throw fail("cv_model", "logistic regression weights do not match the feature set");
      }
      for (int k = 0; k < thetas.cols; ++k) impl.theta.push_back(thetas.at<float>(0, k));
    } else if (stat->getVarCount() != dim) {
      throw fail("cv_model", "the model takes " + std::to_string(stat->getVarCount()) +
                                 " features, the feature set has " + std::to_string(dim));
    }
  } catch (const cv::Exception& e) {
    throw fail("", std::string("cannot read the classifier: ") + e.what());
  }
  return c;
}

}  // namespace rovar::rf
