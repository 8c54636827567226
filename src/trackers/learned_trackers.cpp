#include "rovar/trackers/learned_trackers.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <map>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/graph/graph_inputs.hpp"
#include "rovar/learned/dataset.hpp"

namespace rovar {

LearnedFusion::LearnedFusion(const std::string& model_path)
    : path_(model_path), model_(learned::FusionModel::Load(model_path)) {}

std::vector<std::optional<learned::FusionOutput>> LearnedFusion::Run(
    const std::vector<graph::NodeInput>& inputs, const std::vector<std::string>& anchors) const {
  // One encoder and one LSTM state per agent: the model is loaded once per agent.
  const learned::FeatureOptions features = model_.config().Features();
  std::map<std::string, learned::FeatureEncoder> encoders;
  std::map<std::string, learned::FusionModel> models;
  std::vector<std::optional<learned::FusionOutput>> out(inputs.size());
  for (size_t i = 0; i < inputs.size(); ++i) {
    const graph::NodeInput& input = inputs[i];
    learned::FeatureEncoder& encoder =
        encoders.try_emplace(input.agent, features, anchors).first->second;
    auto model = models.find(input.agent);
    if (model == models.end()) {
      model = models.emplace(input.agent, learned::FusionModel::Load(path_)).first;
    }
    const learned::NodeFeatures f = encoder.Encode(input);
    const learned::FusionOutput o = model->second.Step(f);
    if (f.has_reference) out[i] = o;
  }
  return out;
}

void LearnedFusion::CheckSelection(const std::string& tracker, bool with_selector) const {
  if (model_.config().anchor_selection == with_selector) return;
  throw DataError(
      "tracker " + tracker + ": the model " + path_ + " was trained " +
      (model_.config().anchor_selection ? "with" : "without") + " the anchor selector; run it " +
      (model_.config().anchor_selection ? "with --selector FILE" : "with --selector none"));
}

void ApplyLearnedOutputs(const std::vector<std::optional<learned::FusionOutput>>& outputs,
                         const Eigen::Vector2d& attention_mean,
                         const LearnedFactorOptions& options,
                         std::vector<graph::NodeInput>* inputs) {
  CHECK_EQ(outputs.size(), inputs->size());
  for (size_t i = 0; i < outputs.size(); ++i) {
    if (!outputs[i]) continue;
    graph::NodeInput& input = (*inputs)[i];
    if (options.weights) {
      input.weights.a_rf = std::min(1.0, outputs[i]->a_rf / attention_mean.x());
      input.weights.a_vo = std::min(1.0, outputs[i]->a_vo / attention_mean.y());
    }
    if (options.prior) {
      graph::PositionPriorInput prior;
      prior.mean = outputs[i]->xy;
      prior.cov = outputs[i]->cov;
      input.prior = prior;
    }
  }
}

void WeightUnselected(const std::vector<graph::NodeInput>& selected,
                      double weight,
                      std::vector<graph::NodeInput>* all) {
  CHECK_EQ(all->size(), selected.size()) << "node inputs differ by selection";
  for (size_t i = 0; i < all->size(); ++i) {
    graph::NodeInput& node = (*all)[i];
    CHECK_EQ(node.t_ns, selected[i].t_ns) << "node inputs differ by selection";
    for (const rf::RangeObs& r : node.ranges) {
      const bool kept = std::any_of(selected[i].ranges.begin(), selected[i].ranges.end(),
                                    [&](const rf::RangeObs& s) { return s.anchor == r.anchor; });
      if (!kept) node.weights.a_rf_anchor[r.anchor] = weight;
    }
  }
}

AttentionSegment SegmentOf(const AttentionPoint& point) {
  if (point.dim) return AttentionSegment::kDim;
  if (point.nlos_share >= 0.8) return AttentionSegment::kHeavyNlos;
  return point.nlos_share >= 0.4 ? AttentionSegment::kNlos : AttentionSegment::kBright;
}

const char* SegmentName(AttentionSegment segment) {
  switch (segment) {
    case AttentionSegment::kBright:
      return "bright, NLoS < 40%";
    case AttentionSegment::kDim:
      return "dim (VO weak)";
    case AttentionSegment::kNlos:
      return "bright, NLoS 40-80%";
    case AttentionSegment::kHeavyNlos:
      return "bright, NLoS >= 80% (RF weak)";
  }
  return "";
}

std::vector<AttentionSegmentMean> MeansBySegment(const std::vector<AttentionPoint>& points) {
  std::vector<AttentionSegmentMean> out;
  for (const AttentionSegment s : {AttentionSegment::kBright, AttentionSegment::kDim,
                                   AttentionSegment::kNlos, AttentionSegment::kHeavyNlos}) {
    out.push_back({s});
  }
  for (const AttentionPoint& p : points) {
    AttentionSegmentMean& m = out[static_cast<int>(SegmentOf(p))];
    m.a_rf += p.a_rf;
    m.a_vo += p.a_vo;
    ++m.nodes;
    if (p.q_rf >= 0.0) {
      m.q_rf += p.q_rf;
      m.q_vo += p.q_vo;
      ++m.with_gt;
    }
  }
  for (AttentionSegmentMean& m : out) {
    if (m.nodes > 0) {
      m.a_rf /= m.nodes;
      m.a_vo /= m.nodes;
    }
    if (m.with_gt > 0) {
      m.q_rf /= m.with_gt;
      m.q_vo /= m.with_gt;
    }
  }
  return out;
}

std::vector<AttentionPoint> AttentionOverTime(const Recording& recording,
                                              const LearnedFusion& fusion,
                                              const rf::AnchorSelectionFn& select) {
  graph::GraphInputOptions options;
  options.select = select;
  const std::vector<graph::NodeInput> inputs = graph::BuildNodeInputs(recording, options);
  std::vector<std::string> anchors;
  for (const Anchor& a : recording.anchors) anchors.push_back(a.id);
  const std::vector<std::optional<learned::FusionOutput>> outputs = fusion.Run(inputs, anchors);
  std::map<std::string, std::vector<GtSample>> gt;
  std::map<std::string, std::vector<const UwbRangeTruth*>> truth;
  for (const std::string& agent : recording.Agents()) gt[agent] = eval::GtOfAgent(recording, agent);
  for (const UwbRangeTruth& t : recording.uwb_truth) truth[t.agent].push_back(&t);
  const int64_t window_ns = 100'000'000;
  std::vector<AttentionPoint> out;
  for (size_t i = 0; i < inputs.size(); ++i) {
    if (!outputs[i]) continue;
    AttentionPoint p;
    p.t_ns = inputs[i].t_ns;
    p.agent = inputs[i].agent;
    p.a_rf = outputs[i]->a_rf;
    p.a_vo = outputs[i]->a_vo;
    Eigen::Vector2d xy;
    std::optional<double> z;
    if (eval::InterpolateGt(gt[p.agent], p.t_ns, 0.1, &xy, &z)) {
      for (const LightingZone& zone : recording.meta.lighting_zones) {
        const bool inside =
            (xy.array() >= zone.min_xy.array()).all() && (xy.array() <= zone.max_xy.array()).all();
        if (inside && zone.lighting < 0.5) p.dim = true;
      }
    }
    const std::vector<const UwbRangeTruth*>& mine = truth[p.agent];
    const auto end =
        std::upper_bound(mine.begin(), mine.end(), p.t_ns,
                         [](int64_t t, const UwbRangeTruth* r) { return t < r->t_ns; });
    int n = 0, nlos = 0;
    for (auto it = end; it != mine.begin() && (*std::prev(it))->t_ns > p.t_ns - window_ns; --it) {
      ++n;
      nlos += (*std::prev(it))->nlos ? 1 : 0;
    }
    if (n > 0) p.nlos_share = static_cast<double>(nlos) / n;
    if (const auto q = learned::Reliability(inputs[i], gt[p.agent], 0.1)) {
      p.q_rf = q->x();
      p.q_vo = q->y();
    }
    out.push_back(p);
  }
  return out;
}

RovarNetTracker::RovarNetTracker(const TrackerConfig& config, const std::string& name)
    : name_(name) {
  CheckTrackerConfig(name_, config, {"model", "selector", "map", "epoch_span_s"});
  const auto model = config.find("model");
  if (model == config.end() || model->second.empty()) {
    throw DataError("tracker " + name_ + ": give the model file ('model')");
  }
  fusion_ = std::make_unique<LearnedFusion>(model->second);
  const std::string kind = name_ == "bb" ? "bb" : "rovar";
  if (fusion_->config().kind != kind) {
    throw DataError("tracker " + name_ + ": " + model->second + " is a " +
                    (fusion_->config().kind == "bb" ? "BlackBoxNet" : "FusionNet") +
                    " model; give a " + (kind == "bb" ? "BlackBoxNet" : "FusionNet") + " one");
  }
  selection_.Load(name_, config);
  fusion_->CheckSelection(name_, selection_.has_selector());
  ApplyEpochSpan(name_, config, &epochs_);
}

Trajectories RovarNetTracker::Track(const Recording& recording) {
  graph::GraphInputOptions options;
  options.epochs = epochs_;
  options.select = selection_.Select();
  options.wall_map = selection_.map();
  const std::vector<graph::NodeInput> inputs = graph::BuildNodeInputs(recording, options);
  std::vector<std::string> anchors;
  for (const Anchor& a : recording.anchors) anchors.push_back(a.id);
  const std::vector<std::optional<learned::FusionOutput>> outputs = fusion_->Run(inputs, anchors);
  const double z = recording.meta.tag_height_m.value_or(0.0);
  Trajectories out;
  for (size_t i = 0; i < inputs.size(); ++i) {
    if (!outputs[i]) continue;
    Trajectory& trajectory = out[inputs[i].agent];
    trajectory.agent = inputs[i].agent;
    if (!trajectory.points.empty() && inputs[i].t_ns <= trajectory.points.back().t_ns) continue;
    TrajectoryPoint p;  // no heading: the network outputs (x, y)
    p.t_ns = inputs[i].t_ns;
    p.p_w_b = Eigen::Vector3d(outputs[i]->xy.x(), outputs[i]->xy.y(), z);
    p.cov_xy = outputs[i]->cov;
    trajectory.points.push_back(p);
  }
  return out;
}

}  // namespace rovar
