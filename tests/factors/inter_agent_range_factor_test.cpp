#include "factors/inter_agent_range_factor.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "testing/jacobian_check.hpp"

namespace rovar::factors {
namespace {

using rovar::testing::CheckJacobians;
using rovar::testing::CheckPartialEvaluation;
using rovar::testing::JacobianCheckOptions;
using Pose = std::array<double, 3>;

double Residual(const ceres::CostFunction& cost, const Pose& a, const Pose& b) {
  const double* params[] = {a.data(), b.data()};
  double r = 0.0;
  EXPECT_TRUE(cost.Evaluate(params, &r, nullptr));
  return r;
}

double TagDistance(const Pose& a, const TagMount& ma, const Pose& b, const TagMount& mb) {
  double pa[3], pb[3];
  TagPosition(a.data(), ma, pa);
  TagPosition(b.data(), mb, pb);
  return std::sqrt((pa[0] - pb[0]) * (pa[0] - pb[0]) + (pa[1] - pb[1]) * (pa[1] - pb[1]) +
                   (pa[2] - pb[2]) * (pa[2] - pb[2]));
}

struct RandomCase {
  Pose a, b;
  TagMount ma, mb;
  InterAgentRangeMeasurement z;
};

RandomCase Draw(std::mt19937& rng) {
  std::uniform_real_distribution<double> xy(-10.0, 10.0), yaw(-kPi, kPi), lever(-0.4, 0.4),
      height(0.2, 2.0), noise(-0.3, 0.3), sigma(0.05, 0.5), w(0.2, 2.0);
  RandomCase c;
  c.a = {xy(rng), xy(rng), yaw(rng)};
  c.b = {xy(rng), xy(rng), yaw(rng)};
  c.ma.tag_height_m = height(rng);
  c.mb.tag_height_m = height(rng);
  c.ma.p_b_tag = Eigen::Vector3d(lever(rng), lever(rng), 0.0);
  c.mb.p_b_tag = Eigen::Vector3d(lever(rng), lever(rng), 0.0);
  c.z.range_m = std::max(0.0, TagDistance(c.a, c.ma, c.b, c.mb) + noise(rng));
  c.z.sigma_m = sigma(rng);
  c.z.weight = w(rng);
  return c;
}

TEST(InterAgentRangeFactorTest, ZeroAtTruth) {
  std::mt19937 rng(42);
  for (int i = 0; i < 10; ++i) {
    RandomCase c = Draw(rng);
    c.z.range_m = TagDistance(c.a, c.ma, c.b, c.mb);
    std::unique_ptr<ceres::CostFunction> cost(InterAgentRangeFactor::Create(c.z, c.ma, c.mb));
    EXPECT_NEAR(Residual(*cost, c.a, c.b), 0.0, 1e-12) << i;
  }
}

TEST(InterAgentRangeFactorTest, HandComputedValue) {
  // Tag a: (0, 0) + R(0) (0.5, 0) = (0.5, 0), z 1.2. Tag b: (4, 4) + R(pi) (0.5, 0) =
  // (3.5, 4), z 13.2. d = (-3, -4, -12), |d| = 13; r = 0.5 (13 - 12) / 0.2 = 2.5.
  TagMount ma, mb;
  ma.tag_height_m = 1.2;
  ma.p_b_tag = Eigen::Vector3d(0.5, 0.0, 0.0);
  mb.tag_height_m = 13.2;
  mb.p_b_tag = Eigen::Vector3d(0.5, 0.0, 0.0);
  InterAgentRangeMeasurement z;
  z.range_m = 12.0;
  z.sigma_m = 0.2;
  z.weight = 0.5;
  std::unique_ptr<ceres::CostFunction> cost(InterAgentRangeFactor::Create(z, ma, mb));
  EXPECT_NEAR(Residual(*cost, {0.0, 0.0, 0.0}, {4.0, 4.0, kPi}), 2.5, 1e-12);
  // Swapping the agents (and their mounts) gives the same residual.
  std::unique_ptr<ceres::CostFunction> swapped(InterAgentRangeFactor::Create(z, mb, ma));
  EXPECT_NEAR(Residual(*swapped, {4.0, 4.0, kPi}, {0.0, 0.0, 0.0}), 2.5, 1e-12);
}

TEST(InterAgentRangeFactorTest, JacobiansAtRandomStates) {
  std::mt19937 rng(42);
  for (int i = 0; i < 8; ++i) {
    const RandomCase c = Draw(rng);
    std::unique_ptr<ceres::CostFunction> cost(InterAgentRangeFactor::Create(c.z, c.ma, c.mb));
    EXPECT_TRUE(CheckJacobians(*cost, {c.a.data(), c.b.data()})) << "state " << i;
  }
}

TEST(InterAgentRangeFactorTest, JacobiansAtEdgeCases) {
  TagMount ma, mb;
  ma.tag_height_m = 1.0;
  ma.p_b_tag = Eigen::Vector3d(0.2, 0.1, 0.0);
  mb.tag_height_m = 1.0;
  mb.p_b_tag = Eigen::Vector3d(-0.1, 0.3, 0.0);
  InterAgentRangeMeasurement z;
  z.range_m = 2.0;
  std::unique_ptr<ceres::CostFunction> cost(InterAgentRangeFactor::Create(z, ma, mb));
  for (double yaw : {kPi - 1e-9, -kPi + 1e-9, kPi, 5.0}) {
    const Pose a = {0.0, 0.0, yaw}, b = {1.5, -1.0, -yaw};
    EXPECT_TRUE(CheckJacobians(*cost, {a.data(), b.data()})) << "yaw " << yaw;
  }
  // The two tags 1 mm apart (same height).
  const Pose a = {1.0, 1.0, 0.4};
  double pa[3];
  TagPosition(a.data(), ma, pa);
  const double rb[2] = {-0.1, 0.3};
  double rb_w[2];
  RotateYaw(-1.0, rb, rb_w);
  const Pose b = {pa[0] + 1e-3 - rb_w[0], pa[1] - rb_w[1], -1.0};
  EXPECT_NEAR(TagDistance(a, ma, b, mb), 1e-3, 1e-12);
  JacobianCheckOptions near;
  near.ridders_relative_initial_step_size = 1e-6;
  near.relative_precision = 1e-6;
  EXPECT_TRUE(CheckJacobians(*cost, {a.data(), b.data()}, near));
}

TEST(InterAgentRangeFactorTest, CoincidingTagsFailTheEvaluation) {
  TagMount m;
  m.tag_height_m = 1.0;
  InterAgentRangeMeasurement z;
  z.range_m = 0.5;
  std::unique_ptr<ceres::CostFunction> cost(InterAgentRangeFactor::Create(z, m, m));
  const Pose a = {2.0, 3.0, 0.1}, b = {2.0, 3.0, -2.0};
  const double* params[] = {a.data(), b.data()};
  double r = 0.0, ja[3], jb[3];
  double* jacs[] = {ja, jb};
  EXPECT_FALSE(cost->Evaluate(params, &r, nullptr));
  EXPECT_FALSE(cost->Evaluate(params, &r, jacs));
  // Different tag heights never coincide.
  TagMount high = m;
  high.tag_height_m = 1.5;
  std::unique_ptr<ceres::CostFunction> stacked(InterAgentRangeFactor::Create(z, m, high));
  EXPECT_TRUE(stacked->Evaluate(params, &r, jacs));
  EXPECT_NEAR(r, (0.5 - 0.5) / 0.1, 1e-12);
}

TEST(InterAgentRangeFactorTest, EvaluatesWithoutAndWithSomeJacobians) {
  std::mt19937 rng(42);
  for (int i = 0; i < 5; ++i) {
    const RandomCase c = Draw(rng);
    std::unique_ptr<ceres::CostFunction> cost(InterAgentRangeFactor::Create(c.z, c.ma, c.mb));
    EXPECT_TRUE(CheckPartialEvaluation(*cost, {c.a.data(), c.b.data()}));
  }
}

// The body of a side between two nodes: (x, y) moved towards the earlier node by its
// share, the later node's yaw.
Pose Between(const Pose& later, const Pose& earlier, double share) {
  return {later[0] + share * (earlier[0] - later[0]), later[1] + share * (earlier[1] - later[1]),
          later[2]};
}

// A random case with shares and each side's earlier node.
struct BetweenCase : RandomCase {
  Pose a0, b0;

  // The blocks' values in the factor's order for `blocks` (the bias not included).
  std::vector<const double*> Values(PeerBlocks blocks) const {
    std::vector<const double*> values = {a.data()};
    if (blocks.before_a) values.push_back(a0.data());
    values.push_back(b.data());
    if (blocks.before_b) values.push_back(b0.data());
    return values;
  }
};

BetweenCase DrawBetween(std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0), step(-0.5, 0.5);
  BetweenCase c;
  static_cast<RandomCase&>(c) = Draw(rng);
  c.z.share_a = unit(rng);
  c.z.share_b = unit(rng);
  c.a0 = {c.a[0] + step(rng), c.a[1] + step(rng), c.a[2] + step(rng)};
  c.b0 = {c.b[0] + step(rng), c.b[1] + step(rng), c.b[2] + step(rng)};
  return c;
}

TEST(InterAgentRangeFactorTest, BetweenNodesIsTheRangeAtTheInterpolatedBodies) {
  std::mt19937 rng(7);
  for (int i = 0; i < 6; ++i) {
    const BetweenCase c = DrawBetween(rng);
    const Pose& a0 = c.a0;
    const Pose& b0 = c.b0;
    const Pose at_a = Between(c.a, a0, c.z.share_a), at_b = Between(c.b, b0, c.z.share_b);
    std::unique_ptr<ceres::CostFunction> plain(InterAgentRangeFactor::Create(c.z, c.ma, c.mb));
    const double expected = Residual(*plain, at_a, at_b);
    for (const PeerBlocks blocks :
         {PeerBlocks{true, true}, PeerBlocks{true, false}, PeerBlocks{false, true}}) {
      std::unique_ptr<ceres::CostFunction> cost(
          InterAgentRangeFactor::Create(c.z, c.ma, c.mb, blocks));
      const std::vector<const double*> values = c.Values(blocks);
      ASSERT_EQ(cost->parameter_block_sizes().size(), values.size());
      double r = 0.0;
      ASSERT_TRUE(cost->Evaluate(values.data(), &r, nullptr));
      // A side without an earlier block is at its node (share unused).
      const double at_nodes =
          Residual(*plain, blocks.before_a ? at_a : c.a, blocks.before_b ? at_b : c.b);
      EXPECT_NEAR(r, at_nodes, 1e-12) << i;
      if (blocks.before_a && blocks.before_b) {
        EXPECT_NEAR(r, expected, 1e-12) << i;
      }
      EXPECT_TRUE(CheckJacobians(*cost, values)) << "state " << i;
      EXPECT_TRUE(CheckPartialEvaluation(*cost, values)) << "state " << i;
    }
  }
}

// The pair's bias block (last) adds weight * bias / sigma to the residual, whichever
// sides are between nodes.
TEST(InterAgentRangeFactorTest, TheBiasBlockShiftsTheRange) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> offset(-0.8, 0.8);
  for (int i = 0; i < 4; ++i) {
    const BetweenCase c = DrawBetween(rng);
    const double bias = offset(rng);
    for (const bool before_a : {false, true}) {
      for (const bool before_b : {false, true}) {
        std::unique_ptr<ceres::CostFunction> plain(
            InterAgentRangeFactor::Create(c.z, c.ma, c.mb, {before_a, before_b, false}));
        std::unique_ptr<ceres::CostFunction> cost(
            InterAgentRangeFactor::Create(c.z, c.ma, c.mb, {before_a, before_b, true}));
        std::vector<const double*> values = c.Values({before_a, before_b, false});
        double without = 0.0, with = 0.0;
        ASSERT_TRUE(plain->Evaluate(values.data(), &without, nullptr));
        values.push_back(&bias);
        ASSERT_EQ(cost->parameter_block_sizes().size(), values.size());
        EXPECT_EQ(cost->parameter_block_sizes().back(), 1);
        ASSERT_TRUE(cost->Evaluate(values.data(), &with, nullptr));
        EXPECT_NEAR(with, without + c.z.weight * bias / c.z.sigma_m, 1e-9) << i;
        EXPECT_TRUE(CheckJacobians(*cost, values)) << "state " << i;
        EXPECT_TRUE(CheckPartialEvaluation(*cost, values)) << "state " << i;
      }
    }
  }
}

TEST(InterAgentRangeFactorTest, IsValidRejectsBadMeasurements) {
  std::string error;
  EXPECT_TRUE(InterAgentRangeFactor::IsValid(InterAgentRangeMeasurement{}, &error));
  InterAgentRangeMeasurement z;
  z.sigma_m = 0.0;
  EXPECT_FALSE(InterAgentRangeFactor::IsValid(z, &error));
  z = InterAgentRangeMeasurement{};
  z.range_m = -0.1;
  EXPECT_FALSE(InterAgentRangeFactor::IsValid(z, &error));
  z = InterAgentRangeMeasurement{};
  z.share_b = 1.5;
  EXPECT_FALSE(InterAgentRangeFactor::IsValid(z, &error));
  z = InterAgentRangeMeasurement{};
  z.weight = NAN;
  EXPECT_FALSE(InterAgentRangeFactor::IsValid(z, &error));
  EXPECT_DEATH(InterAgentRangeFactor::Create(z, TagMount{}, TagMount{}), "finite");
}

}  // namespace
}  // namespace rovar::factors
