#pragma once
// Builder of the "learned_prior" factors (src/graph/factor_registry.cpp).
// The node's learned position prior, when its input has one (cov times cov_scale).
// Params (factors.learned_prior): cov_scale (1), loss (none | huber | cauchy, none),
// loss_scale (2).

#include <memory>

#include "factors/learned_prior_factor.hpp"
#include "rovar/graph/factor_builder.hpp"

namespace rovar::graph {

class LearnedPriorBuilder : public FactorBuilder {
 public:
  explicit LearnedPriorBuilder(const FactorParams& params)
      : cov_scale_(params.Positive("cov_scale", 1.0)),
        loss_(MakeLoss(params.Choice("loss", "none", {"none", "huber", "cauchy"}),
                       params.Positive("loss_scale", 2.0))) {}

  void Build(FactorContext& context) override {
    const NodeInput& input = context.input();
    if (!input.prior) return;
    factors::PositionPrior prior;
    prior.mean = input.prior->mean;
    prior.cov = input.prior->cov * cov_scale_;
    if (!prior.IsValid(nullptr)) {
      context.CountRejected("learned_prior");
      return;
    }
    context.Add("learned_prior", factors::LearnedPriorFactor::Create(prior), loss_,
                {context.node()});
  }

 private:
  double cov_scale_;
  std::shared_ptr<ceres::LossFunction> loss_;
};

}  // namespace rovar::graph
