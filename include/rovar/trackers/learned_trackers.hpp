#pragma once
// The learned fusion as trackers (DESIGN.md): `rovar-net`, the FusionNet output alone
// (the paper's system), and the learned half of `rovar` (GraphTracker with a model: the
// network's attention weights a_rf, a_vo on the epoch's range and VO-motion factors and
// its (x, y) and covariance as a LearnedPriorFactor).
//
// The network runs causally over each agent's nodes (FeatureEncoder, FusionModel::Step:
// the LSTM state kept), so running it ahead of the graph over a recording gives exactly
// what a device streaming the same measurements would.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rovar/graph/node_input.hpp"
#include "rovar/learned/fusion_model.hpp"
#include "rovar/trackers/rf_tracker.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar {

// A FusionNet model file streamed over node inputs, one LSTM state per agent.
class LearnedFusion {
 public:
  // Throws DataError when the file is not a FusionNet model (or torch is not built in).
  explicit LearnedFusion(const std::string& model_path);
  // Per input (any interleaving of agents, each agent's in time order): the output, or
  // nothing before the agent's first fix (no reference to predict from).
  // `anchors`: the recording's anchor ids in anchors.csv order (the black box's slots).
  std::vector<std::optional<learned::FusionOutput>> Run(
      const std::vector<graph::NodeInput>& inputs, const std::vector<std::string>& anchors) const;
  const learned::FusionNetConfig& config() const { return model_.config(); }
  const learned::FusionModel& model() const { return model_; }
  // Throws DataError naming `tracker` when the model was trained with anchor selection
  // and `with_selector` is false, or the other way round.
  void CheckSelection(const std::string& tracker, bool with_selector) const;

 private:
  std::string path_;
  learned::FusionModel model_;
};

// What the learned fusion puts into the graph's inputs (the ablation switches).
struct LearnedFactorOptions {
  // a_rf, a_vo onto the range and VO-motion factors. Off by default: the graph's noise
  // models, gates and robust losses already weigh the factors, and the masks (trained to
  // the multilateration fix's and the step length's reliability) down-weighted ranges the
  // graph could still use (README: rovar with and without them).
  bool weights = false;
  bool prior = true;  // the (x, y) prior
  // The graph's range factors from every anchor heard (gated, robust) while the network
  // reads the selected ones, those of the anchors the selector left out weighted by
  // unselected_weight; false: the graph too takes only the selected anchors (the hard
  // gate, which loses the good ranges of a favourable epoch: on seeds 101-103, trained,
  // rovar online median 0.066 / 0.058 / 0.055 m hard, 0.072 / 0.071 / 0.047 all at
  // weight 1, 0.066 / 0.061 / 0.050 at 0.5).
  bool graph_all_anchors = true;
  double unselected_weight = 0.5;
};
// Into each input with an output: the weights a / attention mean, at most 1 (an epoch
// the network attends less than on average is down-weighted; the graph's noise models
// stand otherwise), and the prior.
void ApplyLearnedOutputs(const std::vector<std::optional<learned::FusionOutput>>& outputs,
                         const Eigen::Vector2d& attention_mean,
                         const LearnedFactorOptions& options,
                         std::vector<graph::NodeInput>* inputs);

// A network's output alone as the trajectory: `rovar-net` (FusionNet, kind "rovar") and
// `bb` (BlackBoxNet, kind "bb"; it takes every anchor, no selector).
// `all`: the node inputs with every anchor; `selected`: the same nodes (same order and
// times) with the selector's anchors. Each range of `all` whose anchor the selector left
// out gets the per-anchor weight `weight`. CHECKs that the nodes match.
void WeightUnselected(const std::vector<graph::NodeInput>& selected,
                      double weight,
                      std::vector<graph::NodeInput>* all);

// The network's attention over a recording (the paper's Fig. 8): per node with an
// output, a_rf and a_vo, whether the GT position lies in a dim lighting zone of meta.yaml
// (lighting < 0.5), and the NLoS share of the agent's ranges in the 0.1 s before the node
// (uwb_truth.csv; -1 without it), and the reliability targets the masks are trained to
// predict (learned::Reliability; -1 without GT).
struct AttentionPoint {
  int64_t t_ns = 0;
  std::string agent;
  double a_rf = 1.0, a_vo = 1.0;
  bool dim = false;
  double nlos_share = -1.0;
  double q_rf = -1.0, q_vo = -1.0;
};
// The segments attention is reported by (`rovar attention`, the experiment suite):
// dim (the GT in a dim zone), then by the NLoS share of the recent ranges of every
// anchor heard, before selection: under 40 %, 40-80 % (the selector can still find
// three LoS anchors of seven), 80 % and more (RF weak).
enum class AttentionSegment { kBright, kDim, kNlos, kHeavyNlos };
AttentionSegment SegmentOf(const AttentionPoint& point);
const char* SegmentName(AttentionSegment segment);

// Per segment, in AttentionSegment order: the mean a_rf, a_vo over its nodes, and the
// mean q_rf, q_vo over those with GT (q >= 0).
struct AttentionSegmentMean {
  AttentionSegment segment = AttentionSegment::kBright;
  int nodes = 0, with_gt = 0;
  double a_rf = 0.0, a_vo = 0.0, q_rf = 0.0, q_vo = 0.0;
};
std::vector<AttentionSegmentMean> MeansBySegment(const std::vector<AttentionPoint>& points);

std::vector<AttentionPoint> AttentionOverTime(const Recording& recording,
                                              const LearnedFusion& fusion,
                                              const rf::AnchorSelectionFn& select);

class RovarNetTracker : public Tracker {
 public:
  // Config keys: "model" (a model file of the tracker's kind, required), "selector" and
  // "map" (TrackerAnchorSelection; must match how the model was trained), "epoch_span_s".
  RovarNetTracker(const TrackerConfig& config, const std::string& name = "rovar-net");
  std::string Name() const override { return name_; }
  Trajectories Track(const Recording& recording) override;

 private:
  std::string name_;
  std::unique_ptr<LearnedFusion> fusion_;
  TrackerAnchorSelection selection_;
  rf::EpochOptions epochs_;
};

}  // namespace rovar
