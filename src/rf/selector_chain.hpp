#pragma once
// Internals of the anchor selector (include/rovar/rf/anchor_selector.hpp): the slot
// features, one binary classifier per slot (OpenCV cv::ml), and the classifier chain.
// See the top of src/rf/anchor_selector.cpp for the design. OpenCV types stay here and
// in src/rf/*.cpp, never in include/.

#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rovar/rf/anchor_selector.hpp"
#include "rovar/rf/selector_training.hpp"

namespace rovar::rf::selector {

enum class ClassifierKind { kSvm, kLogReg, kRTrees };
const char* ToString(ClassifierKind kind);  // "svm" | "logreg" | "rtrees"
std::optional<ClassifierKind> ParseClassifierKind(const std::string& text);

// One point of a model's hyper-parameter grid (only the kind's own fields matter).
struct Hyper {
  double c = 1.0;              // SVM: C
  double gamma_scale = 1.0;    // SVM: RBF gamma = gamma_scale / input dimension
  double learning_rate = 1.0;  // LR: step on the mean gradient of the standardised loss
  int iterations = 100;        // LR: batch gradient-descent iterations
  int max_depth = 10;          // RTrees
  int min_samples = 5;         // RTrees: min sample count of a split node
  int trees = 50;              // RTrees: number of trees (TermCriteria::MAX_ITER)
  std::string Describe(ClassifierKind kind) const;
};
// The grid searched for each kind (small, so training stays fast).
std::vector<Hyper> HyperGrid(ClassifierKind kind);

// Which features a chain takes per slot: [mask, range] + [rx] + [fp, rx - fp] +
// [fit residual, leave-one-out residual, leverage] + [walls predicted].
struct FeatureLayout {
  int max_slots = 8;
  bool power = false;    // rx power
  bool fp = false;       // first-path power and rx - fp (only with power)
  bool context = false;  // the preliminary fix's residuals and leverage (AnnotateReadings)
  bool los = false;      // the ray-cast wall count (AnnotateReadings with a map)
  int PerSlot() const {
    return 2 + (power ? 1 : 0) + (fp ? 2 : 0) + (context ? 3 : 0) + (los ? 1 : 0);
  }
  int BaseDim() const { return max_slots * PerSlot(); }
  // Base features plus the chain's label inputs y_0 .. y_{max_slots-2}.
  int FullDim() const { return BaseDim() + max_slots - 1; }
};

// Reading indices sorted by ascending range (ties: anchor id, then index), at most
// max_slots of them: slot j holds the j-th nearest anchor.
std::vector<int> SlotOrder(const std::vector<AnchorReading>& readings, int max_slots);
// True when every slotted reading has rx power.
bool HasPower(const std::vector<AnchorReading>& readings, const std::vector<int>& order);

// Raw (unnormalised) base features of one epoch; NaN where missing (unheard slot, no fp).
// The mask feature is +1 heard / -1 not heard.
void RawFeatures(const FeatureLayout& layout,
                 const std::vector<AnchorReading>& readings,
                 const std::vector<int>& order,
                 float* out);

// A binary classifier for one slot. Margin > 0 means "in the best subset"; its scale is
// the model's: SVM raw decision value, LR probability - 0.5, RTrees vote fraction - 0.5.
// A slot whose training labels are all one class (or too few) is a constant classifier.
class SlotClassifier {
 public:
  // x: rows x dim CV_32F, y: rows x 1 CV_32S in {0, 1}. Throws cv::Exception when the
  // OpenCV training fails (the grid search skips that point).
  static SlotClassifier Train(
      ClassifierKind kind, const Hyper& hyper, const cv::Mat& x, const cv::Mat& y, uint64_t seed);
  float Margin(const cv::Mat& row) const;  // row: 1 x dim CV_32F
  int dim() const { return dim_; }

  void Write(cv::FileStorage& fs) const;
  // Throws DataError (file = `file`) when the node is not a classifier of `kind` on
  // `dim` inputs.
  static SlotClassifier Read(const cv::FileNode& node,
                             ClassifierKind kind,
                             int dim,
                             const std::string& file);

 private:
  ClassifierKind kind_ = ClassifierKind::kSvm;
  int dim_ = 0;
  bool constant_ = true;
  float constant_margin_ = -1000.0f;
  float svm_sign_ = 1.0f;  // margin = svm_sign_ * raw decision value
  cv::Ptr<cv::ml::SVM> svm_;
  cv::Ptr<cv::ml::LogisticRegression> lr_;
  cv::Mat lr_theta_;  // 1 x (dim + 1) CV_32F: bias, weights
  cv::Ptr<cv::ml::RTrees> rtrees_;
  float rtrees_trees_ = 1.0f;  // number of trees
};

// Training matrices of a chain for a set of samples.
struct ChainData {
  cv::Mat x;      // n x FullDim CV_32F: normalised features, then label inputs 2y-1 (0 unheard)
  cv::Mat y;      // n x max_slots CV_32S labels
  cv::Mat heard;  // n x max_slots CV_8U
};

// The classifier chain of one feature layout.
class Chain {
 public:
  // Normalisation (mean, std per base feature, over the samples where present) from
  // `samples`; then one classifier per slot on the rows where the slot is heard.
  static Chain Train(const FeatureLayout& layout,
                     ClassifierKind kind,
                     const Hyper& hyper,
                     const std::vector<const SelectorSample*>& samples,
                     uint64_t seed);
  // Same, reusing precomputed normalisation and matrices (for the grid search).
  static Chain Train(const FeatureLayout& layout,
                     ClassifierKind kind,
                     const Hyper& hyper,
                     const std::vector<float>& mean,
                     const std::vector<float>& stddev,
                     const ChainData& data,
                     uint64_t seed);
  static void Normalisation(const FeatureLayout& layout,
                            const std::vector<const SelectorSample*>& samples,
                            std::vector<float>* mean,
                            std::vector<float>* stddev);
  static ChainData BuildData(const FeatureLayout& layout,
                             const std::vector<float>& mean,
                             const std::vector<float>& stddev,
                             const std::vector<const SelectorSample*>& samples);

  // Indices into `readings` of the min(k, slotted) anchors with the highest margins
  // (chain inference: earlier slots' predicted labels feed later ones), sorted ascending.
  std::vector<int> Select(const std::vector<AnchorReading>& readings,
                          const std::vector<int>& order,
                          int k) const;

  const FeatureLayout& layout() const { return layout_; }
  ClassifierKind kind() const { return kind_; }
  const Hyper& hyper() const { return hyper_; }

  void Write(cv::FileStorage& fs) const;  // inside an open map
  static Chain Read(const cv::FileNode& node, const std::string& file);

 private:
  FeatureLayout layout_;
  ClassifierKind kind_ = ClassifierKind::kSvm;
  Hyper hyper_;
  std::vector<float> mean_, stddev_;   // BaseDim each
  std::vector<SlotClassifier> slots_;  // max_slots
};

// Subset and per-anchor accuracy of `select` on labelled samples.
SelectionAccuracyReport Accuracy(
    const std::vector<const SelectorSample*>& samples,
    const std::function<std::vector<int>(const std::vector<AnchorReading>&)>& select);

}  // namespace rovar::rf::selector
