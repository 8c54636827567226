#include "rovar/rf/anchor_selector.hpp"

// Anchor selection by a classifier chain (the paper's Sec. 4.2.1; Read et al. 2015).
//
// Slots. Environments differ in anchor ids and counts, so the model does not see anchor
// ids: the anchors heard in an epoch are sorted by ascending range and the j-th nearest
// goes to slot j, up to max_slots (8; farther anchors are never selected). Per slot the
// features are [mask, range_m] for a range-only model and [mask, range_m, rx_dbm, fp_dbm,
// rx_dbm - fp_dbm] for a power model (fp terms only when the training data carries
// first-path power), then, when the training readings were annotated by
// rf::AnnotateReadings, the context of a preliminary fix with every heard anchor:
// [fit_residual_m, loo_residual_m, leverage] (GT-free signs of an NLoS or multipath
// range: its residual against the fix of the others, and how much the geometry leans on
// it) and [walls_predicted] when a map was given. The mask is +1 for a heard slot and -1 for an
// empty one; every other feature is standardised by the training split's mean and std (over the
// entries present; saved with the model), and a missing value (empty slot, no fp) is 0 after
// standardisation, i.e. the training mean.
//
// Chain. One binary classifier per slot j = 0 .. max_slots-1, trained on the epochs where
// slot j is heard, labelled "the j-th nearest anchor is in the best K-subset". Its input is
// the features of all slots plus the labels of slots 0 .. j-1 (+1 in, -1 out, 0 empty):
// ground truth while training, the chain's own predictions (margin > 0) at inference -
// the classic chain, which lets slot j learn e.g. "two nearer anchors are already in".
// A slot whose training labels are all one class is a constant classifier.
//
// Selection. Each slot's classifier gives a margin (SVM: the raw decision value via
// StatModel::RAW_OUTPUT, sign-calibrated; LR: probability - 0.5 from the learnt thetas;
// RTrees: vote fraction - 0.5, predict with RAW_OUTPUT summing the trees' 0/1 votes).
// The min(K, heard) slots with the highest margins are selected, ties to the nearer
// slot, so exactly K whenever K are heard, and mapped back to reading indices (sorted
// ascending).
//
// Training. Samples are split into train / validation by contiguous blocks (1/20 of the
// samples each, limiting leakage between neighbouring epochs), the validation blocks
// drawn with a seeded std::mt19937_64; the training split is subsampled (seeded) to at
// most max_train_samples. Each model kind is grid-searched on the training split
// (SVM RBF: C x gamma; LR batch gradient descent: learning rate x iterations; RTrees:
// depth x min sample count x trees), compared by subset accuracy (exact-set match) on the
// validation split, ties broken by mean per-anchor accuracy; the best point of the named
// kind, or of all kinds for "auto", is kept as trained on the training split (the
// reported validation figures describe exactly the kept model). cv::theRNG() is seeded
// before every fit, so training is reproducible.
//
// Power. When use_power is off, no rx power is present, its median is off the DW1000 dBm
// scale [-120, -40], or fewer than half the epochs carry rx on every slotted anchor, a
// range-only model is trained and SelectorTrainReport::note says why. A power model is
// trained on the epochs with rx on every slotted anchor, and a range-only chain (same
// kind and hyper-parameters) alongside on all of them; Select uses it for an epoch that
// lacks power and logs that once per selector.
//
// File. One cv::FileStorage YAML file: a top map "rovar_anchor_selector" holding the
// options, the kept model, and per chain its layout, hyper-parameters, normalisation and
// each slot's cv::ml model written by StatModel::write under its own node (read back by
// the matching algorithm's read()).

#include <glog/logging.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <opencv2/core.hpp>
#include <random>
#include <set>
#include <sstream>

#include "rf/selector_chain.hpp"
#include "rovar/error.hpp"

namespace rovar::rf {

using selector::Chain;
using selector::ClassifierKind;
using selector::FeatureLayout;
using selector::Hyper;
using selector::SlotOrder;

namespace {

constexpr int kFormatVersion = 2;
constexpr double kMinRxDbm = -120.0, kMaxRxDbm = -40.0;
constexpr double kMinFpDbm = -130.0, kMaxFpDbm = -40.0;
constexpr int kMinSamples = 10;

double Median(std::vector<double> v) {
  CHECK(!v.empty());
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

std::string Percent(double fraction) {
  std::ostringstream out;
  out.precision(3);
  out << 100.0 * fraction << "%";
  return out.str();
}

bool Better(const SelectionAccuracyReport& a, const SelectionAccuracyReport& b) {
  if (a.subset_accuracy != b.subset_accuracy) return a.subset_accuracy > b.subset_accuracy;
  return a.per_anchor_accuracy > b.per_anchor_accuracy;
}

// Contiguous blocks of ~n/20 samples; round(fraction * blocks) of them (at least one, at
// most all but one) go to validation, drawn with the seed.
void SplitByBlocks(const std::vector<const SelectorSample*>& samples,
                   double validation_fraction,
                   uint64_t seed,
                   std::vector<const SelectorSample*>* train,
                   std::vector<const SelectorSample*>* validation) {
  const int n = static_cast<int>(samples.size());
  const int blocks = std::min(20, n);
  int val_blocks = static_cast<int>(std::lround(validation_fraction * blocks));
  val_blocks = std::clamp(val_blocks, 1, blocks - 1);
  std::vector<int> ids(blocks);
  std::iota(ids.begin(), ids.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(ids.begin(), ids.end(), rng);
  std::vector<bool> is_val(blocks, false);
  for (int b = 0; b < val_blocks; ++b) is_val[ids[b]] = true;
  for (int i = 0; i < n; ++i) {
    const int block = static_cast<int>(static_cast<int64_t>(i) * blocks / n);
    (is_val[block] ? validation : train)->push_back(samples[i]);
  }
}

std::vector<const SelectorSample*> Subsample(const std::vector<const SelectorSample*>& samples,
                                             int cap,
                                             uint64_t seed) {
  if (static_cast<int>(samples.size()) <= cap) return samples;
  std::vector<int> ids(samples.size());
  std::iota(ids.begin(), ids.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(ids.begin(), ids.end(), rng);
  ids.resize(cap);
  std::sort(ids.begin(), ids.end());
  std::vector<const SelectorSample*> out;
  for (int i : ids) out.push_back(samples[i]);
  return out;
}

std::vector<const SelectorSample*> WithPower(const std::vector<const SelectorSample*>& samples,
                                             int max_slots) {
  std::vector<const SelectorSample*> out;
  for (const SelectorSample* s : samples) {
    if (selector::HasPower(s->readings, SlotOrder(s->readings, max_slots))) out.push_back(s);
  }
  return out;
}

// The fraction of slotted readings of `samples` for which `has` holds.
template <typename Has>
double SlottedFraction(const std::vector<const SelectorSample*>& samples, int max_slots, Has has) {
  long yes = 0, all = 0;
  for (const SelectorSample* s : samples) {
    for (int i : SlotOrder(s->readings, max_slots)) {
      ++all;
      yes += has(s->readings[i]) ? 1 : 0;
    }
  }
  return all > 0 ? static_cast<double>(yes) / all : 0.0;
}

// The context features (residuals and leverage; walls) are taken when the options allow
// them and at least half the slotted training readings carry them.
void DecideContext(const std::vector<const SelectorSample*>& samples,
                   const AnchorSelectorOptions& options,
                   FeatureLayout* layout,
                   std::string* note) {
  const double context = SlottedFraction(samples, options.max_slots, [](const AnchorReading& r) {
    return r.fit_residual_m.has_value();
  });
  const double los = SlottedFraction(samples, options.max_slots, [](const AnchorReading& r) {
    return r.walls_predicted.has_value();
  });
  layout->context = options.use_context && context >= 0.5;
  layout->los = options.use_los && los >= 0.5;
  *note += layout->context ? "; context features (fit residuals, leverage)"
                           : "; no context features (readings not annotated)";
  if (layout->los) *note += "; ray-cast wall counts";
}

// The power part of the layout; `note` says why power or fp is left out.
FeatureLayout DecidePowerLayout(const std::vector<const SelectorSample*>& samples,
                                const AnchorSelectorOptions& options,
                                std::string* note) {
  FeatureLayout layout;
  layout.max_slots = options.max_slots;
  if (!options.use_power) {
    *note = "range-only model: use_power is off";
    return layout;
  }
  std::vector<double> rx, fp;
  int readings = 0;
  for (const SelectorSample* s : samples) {
    for (int i : SlotOrder(s->readings, options.max_slots)) {
      ++readings;
      const AnchorReading& r = s->readings[i];
      if (r.rx_power_dbm && std::isfinite(*r.rx_power_dbm)) rx.push_back(*r.rx_power_dbm);
      if (r.fp_power_dbm && std::isfinite(*r.fp_power_dbm)) fp.push_back(*r.fp_power_dbm);
    }
  }
  if (rx.empty()) {
    *note = "range-only model: the training data has no rx_power";
    return layout;
  }
  const double rx_median = Median(rx);
  if (rx_median < kMinRxDbm || rx_median > kMaxRxDbm) {
    std::ostringstream out;
    out << "range-only model: the median rx_power " << rx_median
        << " is not on the DW1000 dBm scale [" << kMinRxDbm << ", " << kMaxRxDbm << "]";
    *note = out.str();
    return layout;
  }
  const double complete =
      static_cast<double>(WithPower(samples, options.max_slots).size()) / samples.size();
  if (complete < 0.5) {
    *note = "range-only model: only " + Percent(complete) +
            " of the epochs carry rx_power on every anchor";
    return layout;
  }
  layout.power = true;
  *note = "power model; epochs without rx_power use a range-only chain";
  const bool fp_usable = 2 * static_cast<int>(fp.size()) >= readings && !fp.empty() &&
                         Median(fp) >= kMinFpDbm && Median(fp) <= kMaxFpDbm;
  if (fp_usable) {
    layout.fp = true;
  } else {
    *note += "; fp_power absent or off-scale: rx_power only";
  }
  return layout;
}

// Which features the main chain takes; `note` says which and why.
FeatureLayout DecideLayout(const std::vector<const SelectorSample*>& samples,
                           const AnchorSelectorOptions& options,
                           std::string* note) {
  FeatureLayout layout = DecidePowerLayout(samples, options, note);
  DecideContext(samples, options, &layout, note);
  return layout;
}

struct SearchResult {
  bool found = false;
  Chain chain;
  SelectionAccuracyReport validation;
  int grid_points = 0;
};

// Grid search of one kind: the best point on `validation` (ties: the earlier point).
SearchResult SearchKind(ClassifierKind kind,
                        const FeatureLayout& layout,
                        const std::vector<float>& mean,
                        const std::vector<float>& stddev,
                        const selector::ChainData& data,
                        const std::vector<const SelectorSample*>& validation,
                        const AnchorSelectorOptions& options) {
  SearchResult result;
  for (const Hyper& hyper : selector::HyperGrid(kind)) {
    ++result.grid_points;
    Chain chain;
    try {
      chain = Chain::Train(layout, kind, hyper, mean, stddev, data, options.seed);
    } catch (const cv::Exception& e) {
      LOG(WARNING) << "anchor selector: " << ToString(kind) << " " << hyper.Describe(kind)
                   << " failed to train (" << e.what() << "); grid point skipped";
      continue;
    }
    const SelectionAccuracyReport acc =
        selector::Accuracy(validation, [&](const std::vector<AnchorReading>& r) {
          return chain.Select(r, SlotOrder(r, layout.max_slots), options.k);
        });
    VLOG(1) << "anchor selector: " << ToString(kind) << " " << hyper.Describe(kind)
            << " subset accuracy " << acc.subset_accuracy << " per-anchor "
            << acc.per_anchor_accuracy;
    if (!result.found || Better(acc, result.validation)) {
      result.found = true;
      result.chain = std::move(chain);
      result.validation = acc;
    }
  }
  return result;
}

}  // namespace

bool AnchorSelectorOptions::IsValid(std::string* error) const {
  std::ostringstream why;
  if (max_slots < 1 || max_slots > 16) {
    why << "max_slots must be 1..16, got " << max_slots;
  } else if (k < 1 || k > max_slots) {
    why << "k must be 1..max_slots (" << max_slots << "), got " << k;
  } else if (model != "auto" && !selector::ParseClassifierKind(model)) {
    why << "model must be svm, logreg, rtrees or auto, got '" << model << "'";
  } else if (!std::isfinite(validation_fraction) || validation_fraction <= 0.0 ||
             validation_fraction > 0.9) {
    why << "validation_fraction must be in (0, 0.9], got " << validation_fraction;
  } else if (max_train_samples < 20) {
    why << "max_train_samples must be >= 20, got " << max_train_samples;
  }
  const std::string message = why.str();
  if (error != nullptr) *error = message;
  return message.empty();
}

struct AnchorSelector::Impl {
  AnchorSelectorOptions options;
  bool trained = false;
  Chain main;
  std::optional<Chain> range_only;  // set when `main` takes power
  mutable std::atomic<bool> fallback_used{false};
  mutable std::atomic<bool> unannotated_seen{false};
};

AnchorSelector::AnchorSelector() : impl_(std::make_unique<Impl>()) {}
AnchorSelector::~AnchorSelector() = default;
AnchorSelector::AnchorSelector(AnchorSelector&&) noexcept = default;
AnchorSelector& AnchorSelector::operator=(AnchorSelector&&) noexcept = default;

int AnchorSelector::k() const { return impl_ ? impl_->options.k : 0; }
bool AnchorSelector::trained() const { return impl_ && impl_->trained; }
std::string AnchorSelector::model() const {
  return trained() ? ToString(impl_->main.kind()) : std::string();
}
bool AnchorSelector::uses_power() const { return trained() && impl_->main.layout().power; }
bool AnchorSelector::uses_context() const { return trained() && impl_->main.layout().context; }
bool AnchorSelector::uses_los() const { return trained() && impl_->main.layout().los; }
bool AnchorSelector::uses_power_fallback() const { return impl_ && impl_->fallback_used.load(); }

AnchorSelector AnchorSelector::Train(const std::vector<SelectorSample>& samples,
                                     const AnchorSelectorOptions& options,
                                     SelectorTrainReport* report) {
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) throw DataError("", 0, 0, "anchor selector options", error);
  std::vector<const SelectorSample*> usable;
  for (size_t i = 0; i < samples.size(); ++i) {
    const SelectorSample& s = samples[i];
    if (s.readings.empty()) continue;
    std::set<int> seen;
    for (int b : s.best_subset) {
      if (b < 0 || b >= static_cast<int>(s.readings.size()) || !seen.insert(b).second) {
        throw DataError("", 0, 0, "selector sample " + std::to_string(i),
                        "best_subset index " + std::to_string(b) + " is out of range or repeated");
      }
    }
    usable.push_back(&s);
  }
  if (static_cast<int>(usable.size()) < kMinSamples) {
    throw DataError("", 0, 0, "selector samples",
                    "need at least " + std::to_string(kMinSamples) +
                        " samples with readings, got " + std::to_string(usable.size()));
  }

  std::vector<const SelectorSample*> train_all, validation_all;
  SplitByBlocks(usable, options.validation_fraction, options.seed, &train_all, &validation_all);
  SelectorTrainReport out;
  const FeatureLayout layout = DecideLayout(usable, options, &out.note);
  std::vector<const SelectorSample*> train = train_all, validation = validation_all;
  if (layout.power) {
    train = WithPower(train_all, layout.max_slots);
    validation = WithPower(validation_all, layout.max_slots);
  }
  train = Subsample(train, options.max_train_samples, options.seed);
  if (validation.empty()) {  // only when the power epochs all fell in the training split
    validation = train;
    out.note += "; no power epochs in the validation split: models compared on training data";
  }

  std::vector<float> mean, stddev;
  Chain::Normalisation(layout, train, &mean, &stddev);
  const selector::ChainData data = Chain::BuildData(layout, mean, stddev, train);

  std::vector<ClassifierKind> kinds;
  if (options.model == "auto") {
    kinds = {ClassifierKind::kSvm, ClassifierKind::kLogReg, ClassifierKind::kRTrees};
  } else {
    kinds = {*selector::ParseClassifierKind(options.model)};
  }
  SearchResult best;
  for (ClassifierKind kind : kinds) {
    const auto t0 = std::chrono::steady_clock::now();
    SearchResult r = SearchKind(kind, layout, mean, stddev, data, validation, options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!r.found) {
      LOG(WARNING) << "anchor selector: no " << ToString(kind) << " grid point trained";
      continue;
    }
    LOG(INFO) << "anchor selector: " << ToString(kind) << " best " << r.chain.hyper().Describe(kind)
              << ", validation subset accuracy " << r.validation.subset_accuracy << ", per-anchor "
              << r.validation.per_anchor_accuracy << " (" << r.grid_points << " grid points, "
              << seconds << " s)";
    out.validation_accuracy.emplace_back(ToString(kind), r.validation.subset_accuracy);
    out.validation_per_anchor_accuracy.emplace_back(ToString(kind),
                                                    r.validation.per_anchor_accuracy);
    if (!best.found || Better(r.validation, best.validation)) best = std::move(r);
  }
  if (!best.found) {
    throw DataError("", 0, 0, "selector samples",
                    "no classifier could be trained on these samples");
  }

  AnchorSelector selector;
  Impl& impl = *selector.impl_;
  impl.options = options;
  impl.main = std::move(best.chain);
  const ClassifierKind kind = impl.main.kind();
  if (layout.power) {
    FeatureLayout range_layout;
    range_layout.max_slots = layout.max_slots;
    range_layout.context = layout.context;
    range_layout.los = layout.los;
    const std::vector<const SelectorSample*> range_train =
        Subsample(train_all, options.max_train_samples, options.seed);
    impl.range_only =
        Chain::Train(range_layout, kind, impl.main.hyper(), range_train, options.seed);
    const Chain& chain = *impl.range_only;
    const SelectionAccuracyReport acc =
        selector::Accuracy(validation_all, [&](const std::vector<AnchorReading>& r) {
          return chain.Select(r, SlotOrder(r, layout.max_slots), options.k);
        });
    const std::string name = std::string("range_only_") + ToString(kind);
    out.validation_accuracy.emplace_back(name, acc.subset_accuracy);
    out.validation_per_anchor_accuracy.emplace_back(name, acc.per_anchor_accuracy);
  }
  impl.trained = true;

  out.model = ToString(kind);
  out.uses_power = layout.power;
  out.uses_context = layout.context;
  out.uses_los = layout.los;
  out.train_samples = static_cast<int>(train.size());
  out.validation_samples = static_cast<int>(validation.size());
  out.hyperparameters = impl.main.hyper().Describe(kind);
  out.train_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  LOG(INFO) << "anchor selector: kept " << out.model << " (" << out.hyperparameters << "), "
            << out.note << "; " << out.train_samples << " train / " << out.validation_samples
            << " validation samples, " << out.train_seconds << " s";
  if (report != nullptr) *report = std::move(out);
  return selector;
}

std::vector<int> AnchorSelector::Select(const std::vector<AnchorReading>& readings) const {
  CHECK(trained()) << "AnchorSelector::Select on an untrained selector";
  if (readings.empty()) return {};
  const Impl& impl = *impl_;
  const std::vector<int> order = SlotOrder(readings, impl.options.max_slots);
  const FeatureLayout& layout = impl.main.layout();
  if ((layout.context || layout.los) && !readings.front().annotated &&
      !impl.unannotated_seen.exchange(true)) {
    LOG(WARNING) << "anchor selector: the model takes context features but the readings were "
                    "not annotated (rf::AnnotateReadings); they take the training mean (said "
                    "once)";
  }
  if (impl.main.layout().power && !selector::HasPower(readings, order)) {
    CHECK(impl.range_only.has_value());
    if (!impl.fallback_used.exchange(true)) {
      LOG(WARNING) << "anchor selector: an epoch without rx_power on every anchor; the "
                      "range-only chain selects such epochs (said once)";
    }
    return impl.range_only->Select(readings, order, impl.options.k);
  }
  return impl.main.Select(readings, order, impl.options.k);
}

void AnchorSelector::Save(const std::string& path) const {
  CHECK(trained()) << "AnchorSelector::Save on an untrained selector";
  const Impl& impl = *impl_;
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw DataError(path, 0, 0, "", "cannot open for writing");
    fs << "rovar_anchor_selector"
       << "{";
    fs << "format_version" << kFormatVersion;
    fs << "options"
       << "{";
    fs << "k" << impl.options.k << "model" << impl.options.model << "use_power"
       << (impl.options.use_power ? 1 : 0) << "use_context" << (impl.options.use_context ? 1 : 0)
       << "use_los" << (impl.options.use_los ? 1 : 0) << "validation_fraction"
       << impl.options.validation_fraction << "seed" << std::to_string(impl.options.seed)
       << "max_slots" << impl.options.max_slots << "max_train_samples"
       << impl.options.max_train_samples;
    fs << "}";
    fs << "main"
       << "{";
    impl.main.Write(fs);
    fs << "}";
    if (impl.range_only) {
      fs << "range_only"
         << "{";
      impl.range_only->Write(fs);
      fs << "}";
    }
    fs << "}";
    fs.release();
  } catch (const cv::Exception& e) {
    throw DataError(path, 0, 0, "",
                    std::string("cannot write the anchor selector model: ") + e.what());
  }
}

AnchorSelector AnchorSelector::Load(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw DataError(path, 0, 0, "", "no such anchor selector model file");
  }
  AnchorSelector selector;
  Impl& impl = *selector.impl_;
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) throw DataError(path, 0, 0, "", "cannot open the anchor selector model");
    const cv::FileNode root = fs["rovar_anchor_selector"];
    if (!root.isMap()) {
      throw DataError(path, 0, 0, "rovar_anchor_selector", "missing: not an anchor selector model");
    }
    if (static_cast<int>(root["format_version"]) != kFormatVersion) {
      throw DataError(path, 0, 0, "format_version", "expected " + std::to_string(kFormatVersion));
    }
    const cv::FileNode opt = root["options"];
    if (!opt.isMap()) throw DataError(path, 0, 0, "options", "missing");
    for (const char* key : {"k", "model", "use_power", "use_context", "use_los",
                            "validation_fraction", "seed", "max_slots", "max_train_samples"}) {
      if (opt[key].empty()) throw DataError(path, 0, 0, std::string("options.") + key, "missing");
    }
    impl.options.k = static_cast<int>(opt["k"]);
    opt["model"] >> impl.options.model;
    impl.options.use_power = static_cast<int>(opt["use_power"]) != 0;
    impl.options.use_context = static_cast<int>(opt["use_context"]) != 0;
    impl.options.use_los = static_cast<int>(opt["use_los"]) != 0;
    impl.options.validation_fraction = static_cast<double>(opt["validation_fraction"]);
    std::string seed;
    opt["seed"] >> seed;
    try {
      impl.options.seed = std::stoull(seed);
    } catch (const std::exception&) {
      throw DataError(path, 0, 0, "options.seed",
                      "expected an unsigned integer, got '" + seed + "'");
    }
    impl.options.max_slots = static_cast<int>(opt["max_slots"]);
    impl.options.max_train_samples = static_cast<int>(opt["max_train_samples"]);
    std::string error;
    if (!impl.options.IsValid(&error)) throw DataError(path, 0, 0, "options", error);
    if (!root["main"].isMap()) throw DataError(path, 0, 0, "main", "missing");
    impl.main = Chain::Read(root["main"], path);
    if (impl.main.layout().max_slots != impl.options.max_slots) {
      throw DataError(path, 0, 0, "main.max_slots", "differs from options.max_slots");
    }
    const bool layout_context = impl.main.layout().context;
    const bool layout_los = impl.main.layout().los;
    if (impl.main.layout().power) {
      if (!root["range_only"].isMap()) {
        throw DataError(path, 0, 0, "range_only", "missing (required by a power model)");
      }
      impl.range_only = Chain::Read(root["range_only"], path);
      if (impl.range_only->layout().power || impl.range_only->layout().context != layout_context ||
          impl.range_only->layout().los != layout_los ||
          impl.range_only->layout().max_slots != impl.options.max_slots) {
        throw DataError(path, 0, 0, "range_only", "not a range-only chain of max_slots slots");
      }
    }
  } catch (const cv::Exception& e) {
    throw DataError(path, 0, 0, "",
                    std::string("cannot read the anchor selector model: ") + e.what());
  }
  impl.trained = true;
  return selector;
}

}  // namespace rovar::rf
