#include "rovar/learned/dataset.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <utility>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/io/importers.hpp"

namespace rovar::learned {
namespace {

// The keypoint feature M / 1000. Odometry that is not visual reads as the importers
// always wrote it (io::kOdometryKeypoints): well tracked.
float KeypointFeature(const vo::VoFeatures& o) {
  const int m = o.keypoints_min < 0 ? io::kOdometryKeypoints : o.keypoints_min;
  return static_cast<float>(m / 1000.0);
}

}  // namespace

bool FeatureOptions::IsValid(std::string* error) const {
  if (anchor_slots >= 3 && anchor_slots <= 16) return true;
  if (error) *error = "FeatureOptions.anchor_slots must be in [3, 16]";
  return false;
}

bool ReliabilityOptions::IsValid(std::string* error) const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (positive(rf_sigma_m) && positive(vo_sigma) && positive(vo_min_step_m)) return true;
  if (error) {
    *error = "ReliabilityOptions: rf_sigma_m, vo_sigma and vo_min_step_m must be finite and > 0";
  }
  return false;
}

std::optional<Eigen::Vector2d> Reliability(const graph::NodeInput& node,
                                           const std::vector<GtSample>& gt,
                                           double max_gap_s,
                                           const ReliabilityOptions& options) {
  Eigen::Vector2d p;
  std::optional<double> z;
  if (gt.empty() || !eval::InterpolateGt(gt, node.t_ns, max_gap_s, &p, &z)) return std::nullopt;
  const auto q = [](double error, double sigma) {
    return std::exp(-0.5 * (error / sigma) * (error / sigma));
  };
  Eigen::Vector2d out = Eigen::Vector2d::Zero();
  if (node.fix_xy) out[0] = q((*node.fix_xy - p).norm(), options.rf_sigma_m);
  Eigen::Vector2d p0;
  if (node.vo && node.vo->valid && !node.vo->reset &&
      eval::InterpolateGt(gt, node.vo->t0_ns, max_gap_s, &p0, &z)) {
    Eigen::Vector2d p1;
    if (eval::InterpolateGt(gt, node.vo->t1_ns, max_gap_s, &p1, &z)) {
      const double d = (p1 - p0).norm();
      out[1] = q((node.vo->r_m - d) / std::max(d, options.vo_min_step_m), options.vo_sigma);
    }
  }
  return out;
}

bool DatasetOptions::IsValid(std::string* error) const {
  if (!features.IsValid(error) || !inputs.IsValid(error) || !reliability.IsValid(error)) {
    return false;
  }
  if (std::isfinite(max_gt_gap_s) && max_gt_gap_s > 0.0) return true;
  if (error) *error = "DatasetOptions.max_gt_gap_s must be finite and > 0";
  return false;
}

FeatureEncoder::FeatureEncoder(const FeatureOptions& options, std::vector<std::string> anchors)
    : options_(options), anchors_(std::move(anchors)) {
  std::string error;
  if (!options_.IsValid(&error)) throw DataError(error);
  if (options_.raw && static_cast<int>(anchors_.size()) > kRawAnchorSlots) {
    throw DataError("learned: the black box takes at most " + std::to_string(kRawAnchorSlots) +
                    " anchors; the recording has " + std::to_string(anchors_.size()));
  }
}

NodeFeatures FeatureEncoder::EncodeRaw(const graph::NodeInput& node) const {
  NodeFeatures out;
  out.has_reference = true;  // absolute: reference 0
  out.rf.assign(kRawRfFeatureSize, 0.0f);
  for (size_t i = 0; i < node.ranges.size(); ++i) {
    const auto it = std::find(anchors_.begin(), anchors_.end(), node.ranges[i].anchor);
    if (it == anchors_.end()) continue;
    float* slot = out.rf.data() + 3 * (it - anchors_.begin());
    slot[0] = 1.0f;
    slot[1] = static_cast<float>(node.ranges[i].range_m);
    const double power =
        i < node.ranges_rx_power_dbm.size() ? node.ranges_rx_power_dbm[i] : std::nan("");
    slot[2] = std::isfinite(power) ? static_cast<float>(power / 100.0) : 0.0f;
  }
  out.vo.assign(kRawVoFeatureSize, 0.0f);
  if (node.vo && node.vo->valid) {
    const vo::VoFeatures& o = *node.vo;
    out.vo[0] = 1.0f;
    out.vo[1] = o.reset ? 1.0f : 0.0f;
    out.vo[2] = static_cast<float>(o.dx);
    out.vo[3] = static_cast<float>(o.dy);
    out.vo[4] = static_cast<float>(o.dyaw);
    out.vo[5] = KeypointFeature(o);
  }
  return out;
}

NodeFeatures FeatureEncoder::Encode(const graph::NodeInput& node) {
  if (options_.raw) return EncodeRaw(node);
  NodeFeatures out;
  const Eigen::Vector2d previous = reference_;
  const bool had_reference = has_reference_;
  if (node.fix_xy) {
    reference_ = *node.fix_xy;
    reference_t_ns_ = node.t_ns;
    has_reference_ = true;
  }
  out.reference = reference_;
  out.has_reference = has_reference_;

  std::vector<float>& f = out.rf;
  f.assign(RfFeatureSize(options_.anchor_slots), 0.0f);
  if (node.fix_xy) {
    f[0] = 1.0f;
    f[1] = static_cast<float>(node.fix_residual_rms_m);
  }
  f[2] = has_reference_ ? static_cast<float>(std::min(5.0, 1e-9 * (node.t_ns - reference_t_ns_)))
                        : 5.0f;
  if (had_reference) {
    f[3] = static_cast<float>(reference_.x() - previous.x());
    f[4] = static_cast<float>(reference_.y() - previous.y());
  }
  std::vector<int> order(node.ranges.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return node.ranges[a].range_m < node.ranges[b].range_m; });
  const int n = std::min<int>(options_.anchor_slots, static_cast<int>(order.size()));
  for (int k = 0; k < n; ++k) {
    const int i = order[k];
    float* slot = f.data() + 5 + 5 * k;
    slot[0] = 1.0f;
    slot[1] = static_cast<float>(node.ranges[i].range_m);
    const double power = i < static_cast<int>(node.ranges_rx_power_dbm.size())
                             ? node.ranges_rx_power_dbm[i]
                             : std::numeric_limits<double>::quiet_NaN();
    slot[2] = std::isfinite(power) ? static_cast<float>(power / 100.0) : 0.0f;
    if (has_reference_) {
      slot[3] = static_cast<float>(node.ranges[i].p_w_anchor.x() - reference_.x());
      slot[4] = static_cast<float>(node.ranges[i].p_w_anchor.y() - reference_.y());
    }
  }

  std::vector<float>& v = out.vo;
  v.assign(kVoFeatureSize, 0.0f);
  if (node.vo && node.vo->valid) {
    const vo::VoFeatures& o = *node.vo;
    v[0] = 1.0f;
    v[1] = o.reset ? 1.0f : 0.0f;
    if (!o.reset) {
      v[2] = static_cast<float>(o.r_m);
      v[3] = static_cast<float>(o.r_m > 0.0 ? std::cos(o.direction_rad) : 0.0);
      v[4] = static_cast<float>(o.r_m > 0.0 ? std::sin(o.direction_rad) : 0.0);
      v[5] = static_cast<float>(o.dyaw);
    }
    v[6] = KeypointFeature(o);
  }
  return out;
}

std::vector<Sequence> BuildSequences(const Recording& recording,
                                     const std::string& name,
                                     const DatasetOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  const std::vector<graph::NodeInput> inputs = graph::BuildNodeInputs(recording, options.inputs);
  std::map<std::string, Sequence> by_agent;
  std::map<std::string, FeatureEncoder> encoders;
  std::vector<std::string> anchors;
  for (const Anchor& a : recording.anchors) anchors.push_back(a.id);
  for (const graph::NodeInput& node : inputs) {
    Sequence& s = by_agent[node.agent];
    FeatureEncoder& encoder =
        encoders.try_emplace(node.agent, options.features, anchors).first->second;
    NodeFeatures features = encoder.Encode(node);
    s.t_ns.push_back(node.t_ns);
    s.rf.push_back(std::move(features.rf));
    s.vo.push_back(std::move(features.vo));
    s.reference.push_back(features.reference);
    s.has_reference.push_back(features.has_reference);
    s.nodes.push_back(node);
  }
  std::vector<Sequence> out;
  for (auto& [agent, s] : by_agent) {
    s.recording = name;
    s.agent = agent;
    const std::vector<GtSample> gt = eval::GtOfAgent(recording, agent);
    for (int i = 0; i < s.size(); ++i) {
      Eigen::Vector2d p = Eigen::Vector2d::Zero();
      std::optional<double> z;
      const bool ok = s.has_reference[i] && !gt.empty() &&
                      eval::InterpolateGt(gt, s.t_ns[i], options.max_gt_gap_s, &p, &z);
      s.label.push_back(ok ? p : Eigen::Vector2d::Zero());
      s.has_label.push_back(ok);
      const std::optional<Eigen::Vector2d> q =
          ok ? Reliability(s.nodes[i], gt, options.max_gt_gap_s, options.reliability)
             : std::nullopt;
      s.q_rf.push_back(q ? static_cast<float>(q->x()) : 0.0f);
      s.q_vo.push_back(q ? static_cast<float>(q->y()) : 0.0f);
    }
    out.push_back(std::move(s));
  }
  return out;
}

namespace {

void MeanStd(const std::vector<std::vector<float>>& rows,
             std::vector<float>* mean,
             std::vector<float>* stddev) {
  const size_t n = rows.empty() ? 0 : rows.front().size();
  std::vector<double> sum(n, 0.0), sum_sq(n, 0.0);
  for (const std::vector<float>& row : rows) {
    for (size_t i = 0; i < n; ++i) {
      sum[i] += row[i];
      sum_sq[i] += static_cast<double>(row[i]) * row[i];
    }
  }
  mean->assign(n, 0.0f);
  stddev->assign(n, 1.0f);
  if (rows.empty()) return;
  const double count = static_cast<double>(rows.size());
  for (size_t i = 0; i < n; ++i) {
    const double m = sum[i] / count;
    const double var = std::max(sum_sq[i] / count - m * m, 0.0);
    (*mean)[i] = static_cast<float>(m);
    (*stddev)[i] = var > 1e-12 ? static_cast<float>(std::sqrt(var)) : 1.0f;
  }
}

}  // namespace

Normalization ComputeNormalization(const std::vector<Sequence>& sequences) {
  std::vector<std::vector<float>> rf, vo;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sum_sq = Eigen::Vector2d::Zero();
  int labels = 0;
  for (const Sequence& s : sequences) {
    for (int i = 0; i < s.size(); ++i) {
      if (!s.has_label[i]) continue;
      rf.push_back(s.rf[i]);
      vo.push_back(s.vo[i]);
      const Eigen::Vector2d d = s.label[i] - s.reference[i];
      sum += d;
      sum_sq += d.cwiseProduct(d);
      ++labels;
    }
  }
  if (labels == 0) throw DataError("learned: no labelled nodes to normalise by (no gt.csv?)");
  Normalization n;
  MeanStd(rf, &n.rf_mean, &n.rf_std);
  MeanStd(vo, &n.vo_mean, &n.vo_std);
  n.label_mean = sum / labels;
  const Eigen::Vector2d var = (sum_sq / labels - n.label_mean.cwiseProduct(n.label_mean));
  for (int i = 0; i < 2; ++i) n.label_std[i] = var[i] > 1e-12 ? std::sqrt(var[i]) : 1.0;
  return n;
}

Split SplitByTrajectory(const std::vector<Sequence>& sequences,
                        uint64_t seed,
                        double train_fraction,
                        double validation_fraction) {
  if (!(train_fraction > 0.0) || !(validation_fraction >= 0.0) ||
      train_fraction + validation_fraction > 1.0) {
    throw DataError("learned: split fractions must be > 0, >= 0 and sum to at most 1");
  }
  // Groups: one recording (its agents walk the same path at the same time).
  std::vector<std::string> groups;
  for (const Sequence& s : sequences) {
    if (std::find(groups.begin(), groups.end(), s.recording) == groups.end()) {
      groups.push_back(s.recording);
    }
  }
  std::mt19937_64 rng(seed);
  std::shuffle(groups.begin(), groups.end(), rng);
  const int g = static_cast<int>(groups.size());
  int n_train = static_cast<int>(std::lround(train_fraction * g));
  int n_val = static_cast<int>(std::lround(validation_fraction * g));
  if (g >= 2) {
    n_val = std::max(n_val, 1);
    n_train = std::clamp(n_train, 1, g - n_val);
  } else {
    n_train = g;
    n_val = 0;
  }
  std::map<std::string, int> part;  // 0 train, 1 validation, 2 test
  for (int i = 0; i < g; ++i) part[groups[i]] = i < n_train ? 0 : (i < n_train + n_val ? 1 : 2);
  Split split;
  for (int i = 0; i < static_cast<int>(sequences.size()); ++i) {
    const int p = part.at(sequences[i].recording);
    (p == 0 ? split.train : p == 1 ? split.validation : split.test).push_back(i);
  }
  return split;
}

}  // namespace rovar::learned
