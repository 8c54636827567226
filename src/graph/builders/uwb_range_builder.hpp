#pragma once
// Builder of the "uwb_range" factors (src/graph/factor_registry.cpp).
// One factor per selected range of the node's epoch, at the range's own time. A range
// since the agent's previous node is on the node, the anchor moved by the epoch's
// propagated offset o (|p_tag + o - a| = |p_tag - (a - o)|; rf/epochs.hpp), as is every
// range of an agent's first node or a restart. A range older than the previous node (an
// epoch longer than a node interval: libRSF's robot ranges its 4 anchors over half a
// second, with 5 Hz nodes between) is between the two nodes around it, on the motion
// the graph estimates there, where the offset would extrapolate the fixes' velocity.
// Weight a_rf (per anchor where known; 0: no factor), a robust loss, and a chi-square
// gate against the predicted pose when the smoother has a prediction.
// The gate can lock an estimate out: once it has drifted off (a drone far from the tag
// height the planar state assumes, a long NLoS stretch), every range is gated and
// nothing brings it back (while the other anchors' ranges may still pass). So when
// every range of one anchor has failed the gate for gate_reset_s, that anchor's ranges
// go in ungated (under the robust loss) until one passes again: the window re-acquires.
//
// The noise: fixed (sigma_m, or a range's own sigma), a model estimated from the
// recording (factors/range_noise_model.hpp), or auto: sigma_m while the errors at the
// solution agree with it, the estimated Gaussian where they refute it (Refutes). A model
// starts from sigma_m and is re-fitted (rovar/graph/mixture_em.hpp) to the ranges'
// errors at the solution: the batch alternates solve and fit until the model settles;
// the window takes each range's error once, as its node passes halfway through the
// window, and refits over its newest tuning_samples errors after every kRefitAfter new
// ones (a mixture: one EM step). gaussian: one component (a scale and a bias common to
// all anchors: the errors' median and robust spread); student_t: a Student-t's scale,
// bias and dof by maximum likelihood (FitStudentT), starting at sigma_m and dof 4 (Lange
// et al.'s robust choice), its scale never below sigma_m (where few ranges fix each node
// the errors at the solution understate the noise: RCV's fit 1 mm); max_mixture /
// sum_mixture: `components` Gaussians (NLoS). The t and the mixtures go without a robust
// loss (they are the robust model). The gate then asks whether the model explains the
// innovation (RangeNoiseModel::Plausible).
//
// Params (config/tracker.yaml factors.uwb_range): sigma_m (0.1), loss (huber | cauchy |
// none, huber), loss_scale (in sigmas, 2), gate_chi2 (0: off, 25), gate_reset_s (0: never,
// 2), anchor_bias (false: a per-anchor constant bias state), bias_prior_sigma_m (0.5),
// noise_model (fixed | auto | gaussian | student_t | max_mixture | sum_mixture, auto),
// components (2), tuning_samples (1000).

#include <ceres/jet.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "factors/pose2.hpp"
#include "factors/range_noise_model.hpp"
#include "factors/uwb_range_factor.hpp"
#include "rovar/graph/factor_builder.hpp"
#include "rovar/graph/mixture_em.hpp"

namespace rovar::graph {

class UwbRangeBuilder : public FactorBuilder {
 public:
  explicit UwbRangeBuilder(const FactorParams& params)
      : sigma_m_(params.Positive("sigma_m", 0.1)),
        loss_(MakeLoss(params.Choice("loss", "huber", {"none", "huber", "cauchy"}),
                       params.Positive("loss_scale", 2.0))),
        gate_chi2_(params.Positive("gate_chi2", 25.0, true)),
        gate_reset_ns_(
            static_cast<int64_t>(std::llround(1e9 * params.Positive("gate_reset_s", 2.0, true)))),
        anchor_bias_(params.Flag("anchor_bias", false)),
        bias_prior_sigma_m_(params.Positive("bias_prior_sigma_m", 0.5)),
        tuning_samples_(static_cast<size_t>(params.Integer("tuning_samples", 1000, 100, 1000000))) {
    model_ = MakeModel(params, params.Positive("loss_scale", 2.0));
    // The mixture or the t is the robust model.
    if (model_ != nullptr && model_->kind != factors::RangeNoiseModel::Kind::kGaussian) {
      loss_ = nullptr;
    }
  }

  void Build(FactorContext& context) override {
    const NodeInput& input = context.input();
    const factors::TagMount mount = context.Mount(input.agent);
    const std::optional<Eigen::Matrix4d> predicted = context.PredictedCovariance();
    for (const rf::RangeObs& r : input.ranges) {
      const Placement at = Place(context, r);
      factors::UwbRangeMeasurement z;
      z.p_w_anchor = r.p_w_anchor - at.offset_w;
      z.range_m = r.range_m;
      z.sigma_m = r.sigma_m > 0.0 ? r.sigma_m : sigma_m_;
      z.weight = input.weights.RangeWeight(r.anchor);
      z.previous_share = at.share;
      if (!(z.weight > 0.0) || !factors::UwbRangeFactor::IsValid(z, nullptr)) continue;
      const std::optional<StateKey> height = context.Height(at.node);
      // Lockout: this anchor's ranges all gated for gate_reset_s; then none gated until
      // one passes.
      GateState& gate = gate_[{input.agent, r.anchor}];
      if (gate_reset_ns_ > 0 && gate.gated_since_ns >= 0 &&
          input.t_ns - gate.gated_since_ns >= gate_reset_ns_) {
        gate.reacquiring = true;
      }
      const double z_tag = height ? context.Value(*height)[0] : mount.tag_height_m;
      const bool passes =
          gate_chi2_ <= 0.0 || !predicted || Passes(z, mount, at.body, z_tag, *predicted);
      if (passes) {
        gate.gated_since_ns = -1;
        gate.reacquiring = false;
      } else if (!gate.reacquiring) {
        context.CountRejected("uwb_range");
        if (gate.gated_since_ns < 0) gate.gated_since_ns = input.t_ns;
        continue;
      }
      std::vector<StateKey> keys = {at.node};
      if (at.before) keys.push_back(*at.before);
      if (height) keys.push_back(*height);
      if (anchor_bias_) {
        keys.push_back(context.Bias(StateKey::RangeBias(r.anchor), bias_prior_sigma_m_));
      }
      const factors::RangeBlocks blocks{height.has_value(), anchor_bias_, at.before.has_value()};
      context.Add("uwb_range",
                  factors::UwbRangeFactor::CreateWithModel(z, mount, blocks, model_.get()), loss_,
                  keys, Gate(z));
    }
  }

  bool Retune(TuningContext& context) override {
    if (model_ == nullptr) return false;
    std::vector<double> errors;
    if (!CollectErrors(context, &errors)) return false;
    factors::RangeNoiseModel fitted = *model_;
    // The first fit of a mixture: its components from the errors' robust spread.
    const bool first = fitted.components.size() != components_;
    // The window starts a mixture from half its samples (a few dozen errors give a
    // Gaussian's two numbers, and auto's test of them, not a mixture's shape).
    if (first && context.Sliding() && errors.size() < tuning_samples_ / 2) return false;
    if (fitted.kind == factors::RangeNoiseModel::Kind::kStudentT) {
      MixtureEmOptions floor;
      floor.min_sigma_m = sigma_m_;
      if (!FitStudentT(errors, &fitted, floor)) return false;
    } else if (components_ == 1) {
      if (!FitRobustGaussian(errors, &fitted)) return false;
      if (until_refuted_ && !Refutes(errors, fitted.components[0])) {
        fitted.components = {{1.0, 0.0, sigma_m_}};
      }
    } else {
      if (first) fitted.components = StartComponents(RobustCentre(errors));
      // The window: one EM step per refit (warm-started, it follows the errors over the
      // updates at a bounded cost); the batch to convergence.
      MixtureEmOptions em;
      if (context.Sliding()) em.max_iterations = 1;
      if (!FitMixture(errors, &fitted, em)) return false;
    }
    fitted.huber_k = 0.0;
    const bool changed = first || ModelChange(*model_, fitted) > 0.01;
    *model_ = fitted;
    // Reported when it has moved (the window refits every kRefitAfter errors: no strings
    // built for each).
    if (first || ModelChange(reported_, *model_) > 0.01) {
      reported_ = *model_;
      for (size_t k = 0; k < model_->components.size(); ++k) {
        const factors::RangeNoiseModel::Component& c = model_->components[k];
        const std::string name = "uwb_range k" + std::to_string(k) + " ";
        context.ReportTuned(name + "weight", c.weight);
        context.ReportTuned(name + "mean_m", c.mean_m);
        context.ReportTuned(name + "sigma_m", c.sigma_m);
      }
      if (model_->kind == factors::RangeNoiseModel::Kind::kStudentT) {
        context.ReportTuned("uwb_range dof", model_->dof);
      }
    }
    return changed;
  }

 private:
  // Where a range's factor goes (see the builder's comment): on the new node with the
  // epoch's propagated offset, or, older than the agent's previous node, between the
  // two nodes around its time.
  struct Placement {
    StateKey node;                   // the later node (its height, its pose block)
    std::optional<StateKey> before;  // the earlier node
    double share = 0.0;              // factors::UwbRangeMeasurement::previous_share
    Eigen::Vector3d offset_w = Eigen::Vector3d::Zero();  // without `before`: rf's
    double body[factors::kPoseSize] = {0.0, 0.0, 0.0};   // at the range time, now (gate)
  };
  static Placement Place(const FactorContext& context, const rf::RangeObs& r) {
    const NodeInput& input = context.input();
    Placement out{context.node(), std::nullopt};
    const int64_t t_ns = input.t_ns + r.dt_ns;
    const auto around =
        r.dt_ns < 0 && !input.restart ? context.NodesAround(input.agent, t_ns) : std::nullopt;
    if (around && around->second != context.node()) {
      out.node = around->second;
      out.before = around->first;
      out.share = static_cast<double>(around->second.t_ns - t_ns) /
                  static_cast<double>(around->second.t_ns - around->first.t_ns);
    } else {
      out.offset_w = r.offset_w;
    }
    const double* x = context.Value(out.node);
    const double* b = out.before ? context.Value(*out.before) : x;
    for (int i = 0; i < factors::kPoseSize; ++i) out.body[i] = x[i];
    out.body[0] += out.share * (b[0] - x[0]);
    out.body[1] += out.share * (b[1] - x[1]);
    return out;
  }

  // noise_model: null for fixed; else one Gaussian at sigma_m (under a Huber bend at
  // loss_scale for a mixture, which has no Ceres loss; the mixture's components come
  // from the first fit), or a Student-t at sigma_m with dof 4.
  std::unique_ptr<factors::RangeNoiseModel> MakeModel(const FactorParams& params,
                                                      double loss_scale) {
    const std::string kind =
        params.Choice("noise_model", "auto",
                      {"fixed", "auto", "gaussian", "student_t", "max_mixture", "sum_mixture"});
    const int components = params.Integer("components", 2, 1, 8);
    if (kind == "fixed") return nullptr;
    until_refuted_ = kind == "auto";
    const bool mixture = kind == "max_mixture" || kind == "sum_mixture";
    components_ = mixture ? static_cast<size_t>(components) : 1;
    auto model = std::make_unique<factors::RangeNoiseModel>();
    model->kind = kind == "student_t"     ? factors::RangeNoiseModel::Kind::kStudentT
                  : components_ == 1      ? factors::RangeNoiseModel::Kind::kGaussian
                  : kind == "max_mixture" ? factors::RangeNoiseModel::Kind::kMaxMixture
                                          : factors::RangeNoiseModel::Kind::kSumMixture;
    model->components = {{1.0, 0.0, sigma_m_}};
    if (components_ > 1) model->huber_k = loss_scale;
    return model;
  }

  // auto: whether the errors (time order) refute the configured noise (zero mean,
  // sigma_m), alike in each quarter of them: a bias common to the anchors over half their
  // robust spread, of one sign (a device's delay: the positions cannot take it up, so it
  // shows at the solution), or a spread over twice sigma_m. A device's delay or noise
  // is there throughout; an NLoS stretch or a bad start is not. A spread below sigma_m
  // refutes nothing: the errors at the solution are smaller than the noise, as the
  // positions take up part of it. Nor does a fit (of all of them) shifted or spread by
  // more than 10 sigma_m (1 m): no device's noise, but NLoS or an estimate gone wrong,
  // which a model fitted to its own errors would follow away (a window did, to 36 m).
  bool Refutes(const std::vector<double>& errors,
               const factors::RangeNoiseModel::Component& fit) const {
    constexpr size_t kParts = 4;
    constexpr double kMaxSigmas = 10.0;
    if (std::abs(fit.mean_m) > kMaxSigmas * sigma_m_ || fit.sigma_m > kMaxSigmas * sigma_m_) {
      return false;
    }
    bool biased = true, wide = true;
    double first_mean = 0.0;
    for (size_t k = 0; k < kParts; ++k) {
      const auto [mean, spread] = RobustCentre({errors.begin() + k * errors.size() / kParts,
                                                errors.begin() + (k + 1) * errors.size() / kParts});
      if (k == 0) first_mean = mean;
      biased = biased && std::abs(mean) > 0.5 * spread && mean * first_mean > 0.0;
      wide = wide && spread > 2.0 * sigma_m_;
    }
    return biased || wide;
  }

  // A mixture's start: the first component at the errors' centre and robust spread, each
  // next one 3x wider and rarer.
  std::vector<factors::RangeNoiseModel::Component> StartComponents(
      std::pair<double, double> centre) const {
    std::vector<factors::RangeNoiseModel::Component> out;
    const double spread = std::max(centre.second, 1e-3);
    for (size_t k = 0; k < components_; ++k) {
      const double weight = components_ == 1 ? 1.0 : (k == 0 ? 0.7 : 0.3 / (components_ - 1));
      out.push_back({weight, centre.first, spread * std::pow(3.0, static_cast<double>(k))});
    }
    return out;
  }

  // The range errors to fit: the batch's all (in time order); the window's newest
  // tuning_samples, each taken once, at the first retune where its node is in the older
  // half of the window. False when the window has fewer than kRefitAfter new ones since
  // the last fit.
  bool CollectErrors(TuningContext& context, std::vector<double>* errors) {
    const bool sliding = context.Sliding();
    const int64_t after = sliding ? sampled_until_ns_ : std::numeric_limits<int64_t>::min();
    std::vector<std::pair<int64_t, double>> found;  // (time, error) newer than `after`
    int64_t oldest = std::numeric_limits<int64_t>::max();
    int64_t newest = std::numeric_limits<int64_t>::min();
    context.ForEachFactor("uwb_range", [&](const ceres::CostFunction& cost,
                                           const double* const* values, int64_t t_ns) {
      oldest = std::min(oldest, t_ns);
      newest = std::max(newest, t_ns);
      double e = 0.0;
      if (t_ns > after && factors::UwbRangeFactor::ErrorOf(cost, values, &e))
        found.emplace_back(t_ns, e);
    });
    if (!sliding) {
      std::stable_sort(found.begin(), found.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      for (const auto& [t, e] : found) errors->push_back(e);
      return true;
    }
    if (newest < oldest) return false;
    const int64_t halfway = newest - (newest - oldest) / 2;
    for (const auto& [t, e] : found) {
      if (t > halfway) continue;
      recent_.push_back(e);
      ++since_fit_;
    }
    sampled_until_ns_ = std::max(sampled_until_ns_, halfway);
    while (recent_.size() > tuning_samples_) recent_.pop_front();
    if (since_fit_ < kRefitAfter) return false;
    since_fit_ = 0;
    errors->assign(recent_.begin(), recent_.end());
    return true;
  }

  // The innovation nu = |p_tag - a| - range against the prediction, with variance h P h^T
  // (P over (x, y, yaw, z_tag), h its autodiff Jacobian) plus the noise's: fixed,
  // nu^2 / (h P h^T + sigma^2) <= gate_chi2 (the factor's whitened r^2 / (J P J^T + 1));
  // with a model, any component's (factors::RangeNoiseModel::Plausible).
  bool Passes(const factors::UwbRangeMeasurement& z,
              const factors::TagMount& mount,
              const double* x,
              double z_tag,
              const Eigen::Matrix4d& P) const {
    using Jet = ceres::Jet<double, 4>;
    factors::UwbRangeMeasurement unweighted = z;  // at x, the body at the range time
    unweighted.weight = 1.0;
    unweighted.previous_share = 0.0;
    if (model_ != nullptr) unweighted.sigma_m = 1.0;
    const Jet pose[factors::kPoseSize] = {Jet(x[0], 0), Jet(x[1], 1), Jet(x[2], 2)};
    const Jet height(z_tag, 3);
    Jet r;
    if (!factors::UwbRangeFactor(unweighted, mount, {true, false})(pose, &height, &r)) return true;
    if (model_ != nullptr) return model_->Plausible(r.a, r.v.dot(P * r.v), gate_chi2_);
    return r.a * r.a / (r.v.dot(P * r.v) + 1.0) <= gate_chi2_;
  }

  // The outlier gate on the whitened residual (weight / sigma scales it).
  double Gate(const factors::UwbRangeMeasurement& z) const {
    return gate_chi2_ * z.weight * z.weight;
  }

  struct GateState {
    int64_t gated_since_ns = -1;  // first gated range since the last passing one; -1: none
    bool reacquiring = false;     // locked out: ranges go in ungated until one passes
  };

  double sigma_m_;
  std::shared_ptr<ceres::LossFunction> loss_;
  double gate_chi2_;
  int64_t gate_reset_ns_;
  std::map<std::pair<std::string, std::string>, GateState> gate_;  // per (agent, anchor)
  bool anchor_bias_;
  double bias_prior_sigma_m_;
  std::unique_ptr<factors::RangeNoiseModel> model_;  // null: fixed noise; read by the factors
  // The window refits after this many new errors (half a second of 7 anchors at 15 Hz).
  static constexpr size_t kRefitAfter = 50;
  size_t components_ = 0;              // the model's, once fitted
  bool until_refuted_ = false;         // auto: sigma_m until the errors refute it
  factors::RangeNoiseModel reported_;  // as last reported (ReportTuned)
  size_t tuning_samples_;
  std::deque<double> recent_;  // the window's newest errors
  size_t since_fit_ = 0;
  int64_t sampled_until_ns_ = std::numeric_limits<int64_t>::min();
};

}  // namespace rovar::graph
