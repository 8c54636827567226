#include "factors/uwb_range_factor.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <random>

#include "testing/jacobian_check.hpp"

namespace rovar::factors {
namespace {

using rovar::testing::CheckJacobians;
using rovar::testing::CheckPartialEvaluation;
using rovar::testing::JacobianCheckOptions;
using Pose = std::array<double, 3>;

double Residual(const ceres::CostFunction& cost, const std::vector<const double*>& params) {
  double r = 0.0;
  EXPECT_TRUE(cost.Evaluate(params.data(), &r, nullptr));
  return r;
}

double Distance(const Pose& pose, const TagMount& mount, const Eigen::Vector3d& anchor) {
  double p[3];
  TagPosition(pose.data(), mount, p);
  return (Eigen::Vector3d(p[0], p[1], p[2]) - anchor).norm();
}

struct RandomCase {
  Pose pose;
  TagMount mount;
  UwbRangeMeasurement z;
  double bias_m = 0.0;
};

RandomCase Draw(std::mt19937& rng) {
  std::uniform_real_distribution<double> xy(-10.0, 10.0), yaw(-kPi, kPi), lever(-0.4, 0.4),
      height(0.2, 2.0), anchor_z(0.0, 3.0), noise(-0.5, 0.5), sigma(0.05, 0.5), w(0.2, 2.0),
      bias(0.0, 0.75);
  RandomCase c;
  c.pose = {xy(rng), xy(rng), yaw(rng)};
  c.mount.tag_height_m = height(rng);
  c.mount.p_b_tag = Eigen::Vector3d(lever(rng), lever(rng), lever(rng));
  c.z.p_w_anchor = Eigen::Vector3d(xy(rng), xy(rng), anchor_z(rng));
  c.z.range_m = std::max(0.0, Distance(c.pose, c.mount, c.z.p_w_anchor) + noise(rng));
  c.z.sigma_m = sigma(rng);
  c.z.weight = w(rng);
  c.bias_m = bias(rng);
  return c;
}

TEST(UwbRangeFactorTest, ZeroAtTruth) {
  std::mt19937 rng(42);
  for (int i = 0; i < 10; ++i) {
    RandomCase c = Draw(rng);
    const double d = Distance(c.pose, c.mount, c.z.p_w_anchor);
    c.z.range_m = d;
    std::unique_ptr<ceres::CostFunction> cost(UwbRangeFactor::Create(c.z, c.mount));
    EXPECT_NEAR(Residual(*cost, {c.pose.data()}), 0.0, 1e-12);
    // With a bias state: the range reads long by the bias.
    c.z.range_m = d + c.bias_m;
    std::unique_ptr<ceres::CostFunction> biased(UwbRangeFactor::CreateWithBias(c.z, c.mount));
    EXPECT_NEAR(Residual(*biased, {c.pose.data(), &c.bias_m}), 0.0, 1e-12);
  }
}

TEST(UwbRangeFactorTest, HandComputedValue) {
  // Tag: (1, 2) + R(pi/2) (0.5, 0.1) = (0.9, 2.5), height 1; anchor (3.9, 6.5, 13):
  // d = (3, 4, 12), |d| = 13. r = 2 (13 - 12.5) / 0.25 = 4; bias 0.3: 2 (13.3 - 12.5) / 0.25.
  TagMount mount;
  mount.tag_height_m = 1.0;
  mount.p_b_tag = Eigen::Vector3d(0.5, 0.1, 5.0);  // the lever arm's z is ignored
  UwbRangeMeasurement z;
  z.p_w_anchor = Eigen::Vector3d(3.9, 6.5, 13.0);
  z.range_m = 12.5;
  z.sigma_m = 0.25;
  z.weight = 2.0;
  const Pose pose = {1.0, 2.0, 0.5 * kPi};
  std::unique_ptr<ceres::CostFunction> cost(UwbRangeFactor::Create(z, mount));
  EXPECT_NEAR(Residual(*cost, {pose.data()}), 4.0, 1e-12);
  const double bias = 0.3;
  std::unique_ptr<ceres::CostFunction> biased(UwbRangeFactor::CreateWithBias(z, mount));
  EXPECT_NEAR(Residual(*biased, {pose.data(), &bias}), 6.4, 1e-12);
  // The same pose with yaw + 2 pi gives the same value; a weight of 0 gives 0.
  const Pose turned = {1.0, 2.0, 0.5 * kPi + 2.0 * kPi};
  EXPECT_NEAR(Residual(*cost, {turned.data()}), 4.0, 1e-12);
  z.weight = 0.0;
  std::unique_ptr<ceres::CostFunction> off(UwbRangeFactor::Create(z, mount));
  EXPECT_EQ(Residual(*off, {pose.data()}), 0.0);
}

TEST(UwbRangeFactorTest, JacobiansAtRandomStates) {
  std::mt19937 rng(42);
  for (int i = 0; i < 8; ++i) {
    const RandomCase c = Draw(rng);
    std::unique_ptr<ceres::CostFunction> cost(UwbRangeFactor::Create(c.z, c.mount));
    EXPECT_TRUE(CheckJacobians(*cost, {c.pose.data()})) << "state " << i;
    std::unique_ptr<ceres::CostFunction> biased(UwbRangeFactor::CreateWithBias(c.z, c.mount));
    EXPECT_TRUE(CheckJacobians(*biased, {c.pose.data(), &c.bias_m})) << "state " << i;
  }
}

TEST(UwbRangeFactorTest, JacobiansAtEdgeCases) {
  TagMount mount;
  mount.tag_height_m = 1.1;
  mount.p_b_tag = Eigen::Vector3d(0.3, -0.2, 0.0);
  UwbRangeMeasurement z;
  z.p_w_anchor = Eigen::Vector3d(4.0, -3.0, 2.5);
  z.range_m = 5.0;
  // Yaw near +pi, -pi, 0 and outside (-pi, pi].
  for (double yaw : {kPi - 1e-9, -kPi + 1e-9, kPi, 0.0, 1e-10, 4.0, -9.0}) {
    const Pose pose = {1.0, 2.0, yaw};
    std::unique_ptr<ceres::CostFunction> cost(UwbRangeFactor::Create(z, mount));
    EXPECT_TRUE(CheckJacobians(*cost, {pose.data()})) << "yaw " << yaw;
  }
  // The tag 1 mm and 1 cm from an anchor at tag height: the range's gradient turns fast,
  // so the numeric steps start small.
  JacobianCheckOptions near;
  near.ridders_relative_initial_step_size = 1e-6;
  near.relative_precision = 1e-6;
  for (double offset : {1e-3, 1e-2}) {
    const Pose pose = {2.0, 1.0, 0.7};
    double p[3];
    TagPosition(pose.data(), mount, p);
    UwbRangeMeasurement close = z;
    close.p_w_anchor = Eigen::Vector3d(p[0] + offset, p[1] - 0.5 * offset, p[2]);
    close.range_m = 0.0;
    std::unique_ptr<ceres::CostFunction> cost(UwbRangeFactor::Create(close, mount));
    EXPECT_TRUE(CheckJacobians(*cost, {pose.data()}, near)) << "offset " << offset;
  }
}

// With the tag height as a state the factor equals the fixed-height one at that height,
// with and without the bias state, and its Jacobians (z_tag included) check out.
TEST(UwbRangeFactorTest, TheHeightStateMatchesAFixedHeightAndItsJacobiansCheck) {
  std::mt19937 rng(7);
  for (int i = 0; i < 8; ++i) {
    const RandomCase c = Draw(rng);
    const double z_tag = c.mount.tag_height_m;
    TagMount elsewhere = c.mount;
    elsewhere.tag_height_m = z_tag + 3.0;  // ignored: the state holds the height
    std::unique_ptr<ceres::CostFunction> fixed(UwbRangeFactor::Create(c.z, c.mount));
    std::unique_ptr<ceres::CostFunction> height(
        UwbRangeFactor::CreateWithHeight(c.z, elsewhere, false));
    EXPECT_NEAR(Residual(*height, {c.pose.data(), &z_tag}), Residual(*fixed, {c.pose.data()}),
                1e-12);
    EXPECT_TRUE(CheckJacobians(*height, {c.pose.data(), &z_tag})) << "state " << i;
    std::unique_ptr<ceres::CostFunction> fixed_bias(UwbRangeFactor::CreateWithBias(c.z, c.mount));
    std::unique_ptr<ceres::CostFunction> both(
        UwbRangeFactor::CreateWithHeight(c.z, elsewhere, true));
    EXPECT_NEAR(Residual(*both, {c.pose.data(), &z_tag, &c.bias_m}),
                Residual(*fixed_bias, {c.pose.data(), &c.bias_m}), 1e-12);
    EXPECT_TRUE(CheckJacobians(*both, {c.pose.data(), &z_tag, &c.bias_m})) << "state " << i;
    EXPECT_TRUE(CheckPartialEvaluation(*both, {c.pose.data(), &z_tag, &c.bias_m}));
  }
  // Hand value: tag at (0, 0, 1), anchor (0, 0, 4): d r / d z_tag = -1 / sigma.
  UwbRangeMeasurement z;
  z.p_w_anchor = Eigen::Vector3d(0.0, 0.0, 4.0);
  z.range_m = 2.5;
  z.sigma_m = 0.5;
  std::unique_ptr<ceres::CostFunction> cost(UwbRangeFactor::CreateWithHeight(z, {}, false));
  const Pose pose = {0.0, 0.0, 0.0};
  const double z_tag = 1.0;
  const double* params[] = {pose.data(), &z_tag};
  double r = 0.0, j_pose[3], j_z = 0.0;
  double* jacs[] = {j_pose, &j_z};
  ASSERT_TRUE(cost->Evaluate(params, &r, jacs));
  EXPECT_NEAR(r, (3.0 - 2.5) / 0.5, 1e-12);
  EXPECT_NEAR(j_z, -1.0 / 0.5, 1e-12);
}

TEST(UwbRangeFactorTest, ARangeBetweenTwoNodesIsAtItsOwnTimeOnTheirMotion) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> step(-1.0, 1.0), share(0.0, 1.0);
  for (int i = 0; i < 8; ++i) {
    RandomCase c = Draw(rng);
    c.z.previous_share = i == 0 ? 1.0 : share(rng);  // 1: at the earlier node
    const Pose before = {c.pose[0] + step(rng), c.pose[1] + step(rng), c.pose[2] + step(rng)};
    // The body at the range time: on the line between the nodes, with the later yaw.
    const double s = c.z.previous_share;
    const Pose at = {c.pose[0] + s * (before[0] - c.pose[0]),
                     c.pose[1] + s * (before[1] - c.pose[1]), c.pose[2]};
    const double z_tag = c.mount.tag_height_m;
    UwbRangeMeasurement alone = c.z;
    alone.previous_share = 0.0;
    std::unique_ptr<ceres::CostFunction> reference(
        UwbRangeFactor::CreateWithHeight(alone, c.mount, true));
    const double expected = Residual(*reference, {at.data(), &z_tag, &c.bias_m});
    for (const RangeBlocks blocks :
         {RangeBlocks{false, false, true}, RangeBlocks{true, false, true},
          RangeBlocks{false, true, true}, RangeBlocks{true, true, true}}) {
      std::unique_ptr<ceres::CostFunction> cost(
          UwbRangeFactor::CreateWithModel(c.z, c.mount, blocks, nullptr));
      std::vector<const double*> params = {c.pose.data(), before.data()};
      if (blocks.height) params.push_back(&z_tag);
      if (blocks.bias) params.push_back(&c.bias_m);
      ASSERT_EQ(cost->parameter_block_sizes().size(), params.size());
      const double bias_term = blocks.bias ? 0.0 : c.z.weight * c.bias_m / c.z.sigma_m;
      EXPECT_NEAR(Residual(*cost, params), expected - bias_term, 1e-9) << "state " << i;
      EXPECT_TRUE(CheckJacobians(*cost, params)) << "state " << i;
      double e = 0.0;
      ASSERT_TRUE(UwbRangeFactor::ErrorOf(*cost, params.data(), &e));
      EXPECT_NEAR(e * c.z.weight / c.z.sigma_m, expected - bias_term, 1e-9);
    }
  }
  UwbRangeMeasurement z;
  z.range_m = 1.0;
  for (const double bad : {-0.1, 1.1, std::nan("")}) {
    z.previous_share = bad;
    std::string error;
    EXPECT_FALSE(UwbRangeFactor::IsValid(z, &error)) << bad;
  }
}

TEST(UwbRangeFactorTest, TagOnTheAnchorFailsTheEvaluation) {
  TagMount mount;
  mount.tag_height_m = 1.0;
  const Pose pose = {2.0, 1.0, 0.3};
  UwbRangeMeasurement z;
  z.p_w_anchor = Eigen::Vector3d(2.0, 1.0, 1.0);
  z.range_m = 0.1;
  std::unique_ptr<ceres::CostFunction> cost(UwbRangeFactor::Create(z, mount));
  const double* params[] = {pose.data()};
  double r = 0.0, jac[3];
  double* jacs[] = {jac};
  EXPECT_FALSE(cost->Evaluate(params, &r, nullptr));
  EXPECT_FALSE(cost->Evaluate(params, &r, jacs));
  // 1e-7 m away (|d|^2 = 1e-14 < 1e-12) still fails; 1e-5 m away evaluates.
  z.p_w_anchor.x() += 1e-7;
  std::unique_ptr<ceres::CostFunction> tiny(UwbRangeFactor::Create(z, mount));
  EXPECT_FALSE(tiny->Evaluate(params, &r, jacs));
  z.p_w_anchor.x() += 1e-5;
  std::unique_ptr<ceres::CostFunction> small(UwbRangeFactor::Create(z, mount));
  EXPECT_TRUE(small->Evaluate(params, &r, jacs));
  EXPECT_TRUE(std::isfinite(r) && std::isfinite(jac[0]) && std::isfinite(jac[2]));
}

TEST(UwbRangeFactorTest, EvaluatesWithoutAndWithSomeJacobians) {
  std::mt19937 rng(42);
  for (int i = 0; i < 5; ++i) {
    const RandomCase c = Draw(rng);
    std::unique_ptr<ceres::CostFunction> cost(UwbRangeFactor::Create(c.z, c.mount));
    EXPECT_TRUE(CheckPartialEvaluation(*cost, {c.pose.data()}));
    std::unique_ptr<ceres::CostFunction> biased(UwbRangeFactor::CreateWithBias(c.z, c.mount));
    EXPECT_TRUE(CheckPartialEvaluation(*biased, {c.pose.data(), &c.bias_m}));
  }
}

TEST(UwbRangeFactorTest, BiasJacobianIsInverseSigmaTimesWeight) {
  UwbRangeMeasurement z;
  z.p_w_anchor = Eigen::Vector3d(3.0, 4.0, 0.0);
  z.range_m = 5.0;
  z.sigma_m = 0.2;
  z.weight = 0.5;
  std::unique_ptr<ceres::CostFunction> cost(UwbRangeFactor::CreateWithBias(z, TagMount{}));
  const Pose pose = {0.0, 0.0, 0.0};
  const double bias = 0.1;
  const double* params[] = {pose.data(), &bias};
  double r = 0.0, j_pose[3], j_bias = 0.0;
  double* jacs[] = {j_pose, &j_bias};
  ASSERT_TRUE(cost->Evaluate(params, &r, jacs));
  EXPECT_NEAR(r, 0.5 * 0.1 / 0.2, 1e-12);
  EXPECT_NEAR(j_bias, 0.5 / 0.2, 1e-12);
  // d r / d (x, y) = -weight / sigma * unit vector to the anchor; no lever arm: no yaw.
  EXPECT_NEAR(j_pose[0], -2.5 * 0.6, 1e-12);
  EXPECT_NEAR(j_pose[1], -2.5 * 0.8, 1e-12);
  EXPECT_NEAR(j_pose[2], 0.0, 1e-15);
}

TEST(UwbRangeFactorTest, IsValidRejectsBadMeasurements) {
  std::string error;
  UwbRangeMeasurement good;
  good.range_m = 3.0;
  EXPECT_TRUE(UwbRangeFactor::IsValid(good, &error));
  UwbRangeMeasurement z = good;
  z.sigma_m = 0.0;
  EXPECT_FALSE(UwbRangeFactor::IsValid(z, &error));
  EXPECT_NE(error.find("sigma_m"), std::string::npos);
  z = good;
  z.weight = -0.1;
  EXPECT_FALSE(UwbRangeFactor::IsValid(z, &error));
  z = good;
  z.range_m = -1.0;
  EXPECT_FALSE(UwbRangeFactor::IsValid(z, &error));
  z = good;
  z.p_w_anchor.y() = std::nan("");
  EXPECT_FALSE(UwbRangeFactor::IsValid(z, &error));
  z = good;
  z.range_m = INFINITY;
  EXPECT_FALSE(UwbRangeFactor::IsValid(z, nullptr));
  z = good;
  z.sigma_m = -0.1;
  EXPECT_DEATH(UwbRangeFactor::Create(z, TagMount{}), "sigma_m");
}

// A two-component model: a narrow LoS one and a wide, long NLoS one.
RangeNoiseModel TwoComponents(RangeNoiseModel::Kind kind) {
  RangeNoiseModel model;
  model.kind = kind;
  model.components = {{0.8, 0.02, 0.05}, {0.2, 0.4, 0.3}};
  return model;
}

double HalfSquaredNorm(const RangeNoiseModel& model, double e) {
  double r[2];
  model.Whiten(e, r);
  return 0.5 * (r[0] * r[0] + r[1] * r[1]);
}

// 0.5 |r|^2 is -ln p(e) up to one constant: the sum-mixture's p, the max-mixture's
// largest weighted component; a Gaussian is (e - mu) / s with r1 = 0.
TEST(RangeNoiseModelTest, TheResidualsAreTheNegativeLogLikelihood) {
  const auto density = [](const RangeNoiseModel::Component& c, double e) {
    const double u = (e - c.mean_m) / c.sigma_m;
    return c.weight / c.sigma_m * std::exp(-0.5 * u * u);
  };
  const RangeNoiseModel sum = TwoComponents(RangeNoiseModel::Kind::kSumMixture);
  const RangeNoiseModel max = TwoComponents(RangeNoiseModel::Kind::kMaxMixture);
  std::string error;
  EXPECT_TRUE(sum.IsValid(&error)) << error;
  const double e0 = 0.0;
  for (double e : {-0.3, -0.05, 0.01, 0.12, 0.25, 0.5, 1.5}) {
    const double p_sum = density(sum.components[0], e) + density(sum.components[1], e);
    const double p0_sum = density(sum.components[0], e0) + density(sum.components[1], e0);
    EXPECT_NEAR(HalfSquaredNorm(sum, e) - HalfSquaredNorm(sum, e0), -std::log(p_sum / p0_sum), 1e-6)
        << e;
    const double p_max = std::max(density(max.components[0], e), density(max.components[1], e));
    const double p0_max = std::max(density(max.components[0], e0), density(max.components[1], e0));
    EXPECT_NEAR(HalfSquaredNorm(max, e) - HalfSquaredNorm(max, e0), -std::log(p_max / p0_max), 1e-9)
        << e;
  }
  RangeNoiseModel gaussian;
  gaussian.components = {{1.0, 0.1, 0.2}};
  double r[2];
  gaussian.Whiten(0.5, r);
  EXPECT_NEAR(r[0], 2.0, 1e-12);
  EXPECT_EQ(r[1], 0.0);
  // The gate: plausible under either component.
  EXPECT_TRUE(sum.Plausible(0.1, 0.0, 9.0));   // LoS: 0.08 / 0.05 = 1.6 sigma
  EXPECT_TRUE(sum.Plausible(1.2, 0.0, 9.0));   // NLoS: 0.8 / 0.3 = 2.7 sigma
  EXPECT_FALSE(sum.Plausible(1.5, 0.0, 9.0));  // 3.7 sigma of the wider one
  EXPECT_TRUE(sum.Plausible(1.5, 0.1, 9.0));   // ... but the prediction is uncertain
  gaussian.components[0].weight = 0.5;
  EXPECT_FALSE(gaussian.IsValid(&error));
  EXPECT_NE(error.find("summing to 1"), std::string::npos);
}

// With a model: two residuals, the weight scales both, Jacobians check in every layout,
// and ErrorOf reads the range error back (for any cost made here, none other). The
// dominant component switches where two densities cross (the cost is continuous there,
// its split into r0 and r1 is not), so the numeric steps start small.
TEST(RangeNoiseModelTest, FactorsWithAModelCheckAndGiveTheirErrorBack) {
  std::mt19937 rng(11);
  JacobianCheckOptions small_steps;
  small_steps.ridders_relative_initial_step_size = 1e-6;
  small_steps.relative_precision = 1e-6;
  for (RangeNoiseModel::Kind kind :
       {RangeNoiseModel::Kind::kSumMixture, RangeNoiseModel::Kind::kMaxMixture}) {
    const RangeNoiseModel model = TwoComponents(kind);
    for (int i = 0; i < 6; ++i) {
      RandomCase c = Draw(rng);
      // Errors where both components count (the second row of the Jacobian is not ~0).
      std::uniform_real_distribution<double> error(-0.15, 0.9);
      c.z.range_m = Distance(c.pose, c.mount, c.z.p_w_anchor) + c.bias_m - error(rng);
      const double z_tag = c.mount.tag_height_m;
      const double e = Distance(c.pose, c.mount, c.z.p_w_anchor) + c.bias_m - c.z.range_m;
      double expected[2];
      model.Whiten(e, expected);
      for (const RangeBlocks blocks :
           {RangeBlocks{false, false}, RangeBlocks{false, true}, RangeBlocks{true, true}}) {
        std::unique_ptr<ceres::CostFunction> cost(
            UwbRangeFactor::CreateWithModel(c.z, c.mount, blocks, &model));
        std::vector<const double*> params = {c.pose.data()};
        if (blocks.height) params.push_back(&z_tag);
        if (blocks.bias) params.push_back(&c.bias_m);
        const double e_here = blocks.bias ? e : e - c.bias_m;
        double r[2];
        ASSERT_EQ(cost->num_residuals(), 2);
        ASSERT_TRUE(cost->Evaluate(params.data(), r, nullptr));
        double unweighted[2];
        model.Whiten(e_here, unweighted);
        EXPECT_NEAR(r[0], c.z.weight * unweighted[0], 1e-9);
        EXPECT_NEAR(r[1], c.z.weight * unweighted[1], 1e-9);
        double back = 0.0;
        ASSERT_TRUE(UwbRangeFactor::ErrorOf(*cost, params.data(), &back));
        EXPECT_NEAR(back, e_here, 1e-12);
        EXPECT_TRUE(CheckJacobians(*cost, params, small_steps)) << "state " << i;
      }
      std::unique_ptr<ceres::CostFunction> fixed(UwbRangeFactor::CreateWithBias(c.z, c.mount));
      const double* both[] = {c.pose.data(), &c.bias_m};
      double back = 0.0;
      ASSERT_TRUE(UwbRangeFactor::ErrorOf(*fixed, both, &back));
      EXPECT_NEAR(back, e, 1e-12);
    }
  }
  std::unique_ptr<ceres::CostFunction> other(
      new ceres::AutoDiffCostFunction<UwbRangeFactor, 1, kPoseSize, kPoseSize>(
          new UwbRangeFactor(UwbRangeMeasurement{}, TagMount{})));
  const Pose pose = {1.0, 0.0, 0.0};
  const double* params[] = {pose.data(), pose.data()};
  double e = 0.0;
  EXPECT_FALSE(UwbRangeFactor::ErrorOf(*other, params, &e));
}

// A Student-t: 0.5 r0^2 is (nu + 1) / 2 ln(1 + u^2 / nu), through u = 0 too (the
// series branch), one residual scaled by the weight, Jacobians in every layout (errors
// near the mean included), ErrorOf, and its gate: the t's tails pass where a Gaussian's
// would not.
TEST(RangeNoiseModelTest, AStudentTIsOneResidualOfItsNegativeLogLikelihood) {
  RangeNoiseModel t;
  t.kind = RangeNoiseModel::Kind::kStudentT;
  t.components = {{1.0, 0.05, 0.1}};
  std::string error;
  for (double nu : {1.0, 3.0, 30.0}) {
    t.dof = nu;
    ASSERT_TRUE(t.IsValid(&error)) << error;
    for (double e : {-1.0, -0.2, 0.05 - 1e-6, 0.05, 0.05 + 2e-5, 0.1, 0.6, 4.0}) {
      const double u = (e - 0.05) / 0.1;
      const double r = t.WhitenOne(e);
      EXPECT_NEAR(0.5 * r * r, 0.5 * (nu + 1.0) * std::log1p(u * u / nu), 1e-12) << e;
      EXPECT_EQ(r < 0.0, u < 0.0) << e;
      double two[2];
      t.Whiten(e, two);
      EXPECT_EQ(two[0], r);
      EXPECT_EQ(two[1], 0.0);
    }
  }
  t.dof = 3.0;
  // The t's residual bends within its scale (0.1 m): the numeric steps start small.
  JacobianCheckOptions small_steps;
  small_steps.ridders_relative_initial_step_size = 1e-6;
  small_steps.relative_precision = 1e-6;
  std::mt19937 rng(13);
  for (int i = 0; i < 6; ++i) {
    RandomCase c = Draw(rng);
    // Every third case at the t's mean, where r0 takes the series.
    const double e = i % 3 == 0 ? 0.05 : std::uniform_real_distribution<double>(-0.5, 1.0)(rng);
    c.z.range_m = Distance(c.pose, c.mount, c.z.p_w_anchor) - e;
    const double z_tag = c.mount.tag_height_m;
    for (const RangeBlocks blocks : {RangeBlocks{false, false}, RangeBlocks{true, false}}) {
      std::unique_ptr<ceres::CostFunction> cost(
          UwbRangeFactor::CreateWithModel(c.z, c.mount, blocks, &t));
      std::vector<const double*> params = {c.pose.data()};
      if (blocks.height) params.push_back(&z_tag);
      ASSERT_EQ(cost->num_residuals(), 1);
      EXPECT_NEAR(Residual(*cost, params), c.z.weight * t.WhitenOne(e), 1e-9);
      double back = 0.0;
      ASSERT_TRUE(UwbRangeFactor::ErrorOf(*cost, params.data(), &back));
      EXPECT_NEAR(back, e, 1e-9);
      EXPECT_TRUE(CheckJacobians(*cost, params, small_steps)) << "state " << i;
    }
  }
  // 6 sigma out: r0^2 = 4 ln(13) = 10.3 at nu = 3, under a 4-sigma gate (16); not for a
  // Gaussian (36); the prediction's variance counts as for a Gaussian.
  RangeNoiseModel gaussian = t;
  gaussian.kind = RangeNoiseModel::Kind::kGaussian;
  EXPECT_TRUE(t.Plausible(0.65, 0.0, 16.0));
  EXPECT_FALSE(gaussian.Plausible(0.65, 0.0, 16.0));
  EXPECT_FALSE(t.Plausible(50.0, 0.0, 16.0));
  EXPECT_TRUE(t.Plausible(50.0, 100.0, 16.0));
  t.dof = 0.0;
  EXPECT_FALSE(t.IsValid(&error));
  t.dof = 3.0;
  t.components.push_back(t.components[0]);
  EXPECT_FALSE(t.IsValid(&error));
  EXPECT_NE(error.find("one for a Gaussian or a Student-t"), std::string::npos);
}

}  // namespace
}  // namespace rovar::factors
