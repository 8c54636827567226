#pragma once
// How factors enter the graph: a FactorBuilder per factor type turns each new node's
// measurements (NodeInput) into factors, through a FactorContext that the smoothers
// implement. The smoothers only ever call builders. A research factor type is its
// functor (a header in factors/: the residual, its blocks and Create, nothing of the
// graph), its builder (a header in src/graph/builders/: which nodes, gates, tuned
// noise), their tests, and one line in the table of src/graph/factor_registry.cpp that
// maps the names in config/tracker.yaml to builders.

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "factors/pose2.hpp"
#include "rovar/error.hpp"
#include "rovar/graph/node_input.hpp"
#include "rovar/graph/state_key.hpp"

namespace rovar::graph {

// What a builder sees and does when one node is added.
class FactorContext {
 public:
  virtual ~FactorContext() = default;

  // The new node and its measurements. Its pose exists (with its initial guess).
  virtual const NodeInput& input() const = 0;
  virtual StateKey node() const = 0;
  // The agent's newest `count` pose nodes in the window, oldest first, the new one last.
  virtual std::vector<StateKey> RecentNodes(const std::string& agent, int count) const = 0;
  // The pose node of `agent` nearest to t_ns within max_dt_ns, if any.
  virtual std::optional<StateKey> NodeNear(const std::string& agent,
                                           int64_t t_ns,
                                           int64_t max_dt_ns) const = 0;
  // The agent's two pose nodes in the window around t_ns: the newest at or before it and
  // the next one after it (t_before <= t_ns < t_after), if both exist.
  virtual std::optional<std::pair<StateKey, StateKey>> NodesAround(const std::string& agent,
                                                                   int64_t t_ns) const = 0;
  // Current estimate of a variable (the initial guess for the new node).
  virtual const double* Value(const StateKey& key) const = 0;
  virtual bool Has(const StateKey& key) const = 0;
  // Adds a state of the new node (key.PerNode(), its agent and time; key.Size() values),
  // marginalised with it. CHECKs it is new.
  virtual void AddState(const StateKey& key, const double* initial) = 0;
  // Replaces the initial guess of a state of the new node (before any solve); a batch
  // keeps the position of a node without odometry at its fix (its previous nodes are
  // unsolved guesses: a prediction from them dead-reckons the whole recording).
  virtual void SetGuess(const StateKey& key, const double* value) = 0;
  // The tag height state of the pose node `pose`, when its agent has one
  // (factors::TagMount::height_state); else the tag is at the mount's fixed height.
  virtual std::optional<StateKey> Height(const StateKey& pose) const = 0;
  // Covariance of the new node's predicted (x, y, yaw, z_tag), when the smoother has one
  // (for gating measurements against the prediction); z_tag's variance is 0 for a fixed
  // height.
  virtual std::optional<Eigen::Matrix4d> PredictedCovariance() const = 0;
  // The agent's tag mounting (height, lever arm).
  virtual factors::TagMount Mount(const std::string& agent) const = 0;
  // The constant bias `key` (StateKind::kRangeBias or kPeerBias), created on first use
  // with a zero-mean prior of std prior_sigma_m; kept in the window, never marginalised
  // with a pose.
  virtual StateKey Bias(const StateKey& key, double prior_sigma_m) = 0;
  // Adds a factor over `keys` (which must exist). Takes ownership of cost and shares
  // loss (may be null). outlier_chi2 > 0: a smoother that re-solves after rejecting outliers
  // (the batch) drops the factor when its whitened squared residual at the solution
  // exceeds it.
  virtual void Add(const std::string& type,
                   ceres::CostFunction* cost,
                   std::shared_ptr<ceres::LossFunction> loss,
                   const std::vector<StateKey>& keys,
                   double outlier_chi2 = 0.0) = 0;
  // Whether a factor of `type` was added for the new node so far (by the builders
  // before this one, in the config's order).
  virtual bool Added(const std::string& type) const = 0;
  // Counts a measurement a builder rejected (gated), by type, for the smoother's report.
  virtual void CountRejected(const std::string& type) = 0;
  // A value the builder estimated from the data (the newest is reported), by name.
  virtual void ReportTuned(const std::string& name, double value) = 0;
};

// What a builder sees after a solve (FactorBuilder::Retune): the graph's factors at the
// solution.
class TuningContext {
 public:
  using FactorVisitor = std::function<void(
      const ceres::CostFunction& cost, const double* const* values, int64_t t_ns)>;
  virtual ~TuningContext() = default;
  // Calls visit for each factor of `type` in the graph: its cost function, its blocks'
  // current values (in its block order) and the time of its first variable (0 where that
  // has none, e.g. a range bias).
  virtual void ForEachFactor(const std::string& type, const FactorVisitor& visit) const = 0;
  // A sliding window (its factors leave as nodes are marginalised), not a whole recording.
  virtual bool Sliding() const = 0;
  // A variance component of the factors of `types` at the solution (Foerstner 1979):
  // their squared whitened residuals and their redundancy, n - tr(J Sigma J^T) over
  // their n residuals, Sigma the solution's covariance (the batch's, or the window's
  // with its marginal prior). The ratio is those factors' unit variance, counting the
  // part of their errors the solution took up, which the errors alone understate.
  // Nullopt without such factors or where the covariance cannot be computed.
  struct VarianceComponent {
    double squared_residuals = 0.0;
    double redundancy = 0.0;
  };
  virtual std::optional<VarianceComponent> Variance(const std::set<std::string>& types) const = 0;
  // As FactorContext's: whether the graph has a variable, and its current value.
  virtual bool Has(const StateKey& key) const = 0;
  virtual const double* Value(const StateKey& key) const = 0;
  virtual void ReportTuned(const std::string& name, double value) = 0;
};

class FactorBuilder {
 public:
  virtual ~FactorBuilder() = default;
  virtual void Build(FactorContext& context) = 0;
  // After a solve: re-estimates what the builder tunes from the data (e.g. its noise model
  // from its factors' errors at the solution). True when that changed enough for a batch
  // to solve again. The default tunes nothing.
  virtual bool Retune(TuningContext& context) {
    (void)context;
    return false;
  }
  // Measurements the builder holds for nodes still to come (the default: none); those
  // left when the input ends count as not used (SmootherStats::rejected: the batch at
  // its first solve, a window at WindowSmoother::Finish).
  virtual int Held() const { return 0; }
};

// A builder's settings from config/tracker.yaml (factors: NAME: {key: value, ...}).
// Reading is strict: every key a builder does not read is an error (CheckAllUsed).
class FactorParams {
 public:
  FactorParams() = default;
  FactorParams(std::string source, std::string factor, std::map<std::string, std::string> values)
      : source_(std::move(source)), factor_(std::move(factor)), values_(std::move(values)) {}

  double Number(const std::string& key, double fallback) const {
    const std::string* text = Find(key);
    if (text == nullptr) return fallback;
    char* end = nullptr;
    const double value = std::strtod(text->c_str(), &end);
    if (text->empty() || *end != '\0' || !std::isfinite(value)) {
      Fail(key, "expected a finite number, got '" + *text + "'");
    }
    return value;
  }
  bool Flag(const std::string& key, bool fallback) const {
    const std::string* text = Find(key);
    if (text == nullptr) return fallback;
    if (*text == "true") return true;
    if (*text == "false") return false;
    Fail(key, "expected true or false, got '" + *text + "'");
  }
  // One of `allowed` (the error lists them).
  std::string Choice(const std::string& key,
                     const std::string& fallback,
                     const std::vector<std::string>& allowed) const {
    const std::string* text = Find(key);
    if (text == nullptr) return fallback;
    for (const std::string& a : allowed) {
      if (*text == a) return a;
    }
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : " | ") + a;
    Fail(key, "expected " + list + ", got '" + *text + "'");
  }
  // A positive number (> 0), or >= 0 with allow_zero.
  double Positive(const std::string& key, double fallback, bool allow_zero = false) const {
    const double value = Number(key, fallback);
    if (value < 0.0 || (!allow_zero && value == 0.0)) {
      Fail(key, std::string("must be ") + (allow_zero ? ">= 0" : "> 0"));
    }
    return value;
  }
  // An integer in [min, max].
  int Integer(const std::string& key, int fallback, int min, int max) const {
    const double value = Number(key, fallback);
    if (value != std::floor(value) || value < min || value > max) {
      Fail(key,
           "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    }
    return static_cast<int>(value);
  }
  // Throws for the first key no getter asked for.
  void CheckAllUsed() const {
    for (const auto& [key, value] : values_) {
      if (used_.count(key) == 0) Fail(key, "unknown key of factor " + factor_);
    }
  }
  const std::string& factor() const { return factor_; }
  // A copy with `key` set to `value` (added or replaced), none of its keys read yet.
  FactorParams With(const std::string& key, std::string value) const {
    FactorParams copy(source_, factor_, values_);
    copy.values_[key] = std::move(value);
    return copy;
  }

 private:
  const std::string* Find(const std::string& key) const {
    used_.insert(key);
    const auto it = values_.find(key);
    return it == values_.end() ? nullptr : &it->second;
  }
  [[noreturn]] void Fail(const std::string& key, const std::string& message) const {
    throw DataError(source_, 0, 0, "factors." + factor_ + "." + key, message);
  }

  std::string source_, factor_;
  std::map<std::string, std::string> values_;
  mutable std::set<std::string> used_;
};

// One row of the factor table (FactorTypes).
struct FactorType {
  const char* name;         // the key in config/tracker.yaml
  const char* description;  // one line, for --help and the README
  std::function<std::unique_ptr<FactorBuilder>(const FactorParams&)> make;
};

// A make function for a builder constructed from FactorParams.
template <class Builder>
std::unique_ptr<FactorBuilder> MakeBuilder(const FactorParams& params) {
  return std::make_unique<Builder>(params);
}

// The robust loss a builder's params name ("loss": none | huber | cauchy, "loss_scale":
// the residual (in sigmas) where it starts to bend). Null for none. Losses hold no state:
// a builder makes one and shares it among its factors.
inline std::shared_ptr<ceres::LossFunction> MakeLoss(const std::string& name, double scale) {
  if (name == "huber") return std::make_shared<ceres::HuberLoss>(scale);
  if (name == "cauchy") return std::make_shared<ceres::CauchyLoss>(scale);
  return nullptr;
}

// The factor table, in the order --help lists it (src/graph/factor_registry.cpp).
const std::vector<FactorType>& FactorTypes();

// The builder of factor type `name` with its params (every param key must be used).
// Throws DataError for an unknown name (listing the known ones) or bad params.
std::unique_ptr<FactorBuilder> MakeFactorBuilder(const std::string& name,
                                                 const FactorParams& params);

}  // namespace rovar::graph
