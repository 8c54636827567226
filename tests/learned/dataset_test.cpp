// The learned fusion's dataset (torch-free: runs in every build).
#include "rovar/learned/dataset.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::learned {
namespace {

using testing::SourcePath;

Recording Simulated(const std::string& env, uint64_t seed, int agents = 1) {
  const sim::Environment e = sim::LoadEnvironment(SourcePath("config/environments/" + env));
  sim::SimOptions options;
  options.conditions = "practical";
  options.seed = seed;
  options.agents = agents;
  return sim::Simulate(e, sim::LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml")),
                       sim::LoadVoModelParams(SourcePath("config/sim/vo_model.yaml")), options);
}

TEST(LearnedDataset, FeaturesFollowTheLayoutAndLabelsAreTheGroundTruth) {
  const Recording rec = Simulated("office-1.yaml", 5, 2);
  const std::vector<Sequence> sequences = BuildSequences(rec, "office-1/5");
  ASSERT_EQ(sequences.size(), 2u);
  const FeatureOptions features;
  for (const Sequence& s : sequences) {
    ASSERT_GT(s.size(), 100);
    EXPECT_EQ(s.recording, "office-1/5");
    int fixes = 0, labelled = 0;
    for (int i = 0; i < s.size(); ++i) {
      const graph::NodeInput& node = s.nodes[i];
      ASSERT_EQ(static_cast<int>(s.rf[i].size()), RfFeatureSize(features.anchor_slots));
      ASSERT_EQ(static_cast<int>(s.vo[i].size()), kVoFeatureSize);
      EXPECT_EQ(s.rf[i][0] == 1.0f, node.fix_xy.has_value());
      if (node.fix_xy) {
        ++fixes;
        EXPECT_EQ(s.reference[i], *node.fix_xy);  // the reference is the latest fix
        EXPECT_EQ(s.rf[i][2], 0.0f);              // of age 0
      } else if (i > 0) {
        EXPECT_EQ(s.reference[i], s.reference[i - 1]);  // held
      }
      // Anchor slots: nearest first, present flags then zeros; anchors relative to the
      // reference.
      const int present = std::min<int>(features.anchor_slots, node.ranges.size());
      for (int k = 0; k < features.anchor_slots; ++k) {
        const float* slot = s.rf[i].data() + 5 + 5 * k;
        EXPECT_EQ(slot[0], k < present ? 1.0f : 0.0f);
        if (k > 0 && k < present) {
          EXPECT_LE(slot[1 - 5], slot[1]);
        }
      }
      if (s.has_reference[i] && present > 0) {
        const float* slot = s.rf[i].data() + 5;
        const double range_xy = std::hypot(slot[3], slot[4]);
        EXPECT_LT(range_xy, slot[1] + 3.0) << "anchor - reference within ~ the range";
      }
      if (s.has_label[i]) ++labelled;
    }
    EXPECT_GT(fixes, s.size() / 2);
    EXPECT_GT(labelled, s.size() * 9 / 10);
  }
}

TEST(LearnedDataset, FeaturesDoNotDependOnTheWorldOrTheVoFrame) {
  // The same run with the world (anchors, GT) shifted: F_r and F_v stay the same.
  const Recording rec = Simulated("home.yaml", 2);
  Recording shifted = rec;
  const Eigen::Vector3d shift(25.0, -12.0, 0.0);
  for (Anchor& a : shifted.anchors) a.p_w_anchor += shift;
  for (GtSample& g : shifted.gt) {
    g.x += shift.x();
    g.y += shift.y();
  }
  const std::vector<Sequence> a = BuildSequences(rec, "a"), b = BuildSequences(shifted, "b");
  ASSERT_EQ(a[0].size(), b[0].size());
  for (int i = 0; i < a[0].size(); ++i) {
    for (size_t k = 0; k < a[0].rf[i].size(); ++k) {
      ASSERT_NEAR(a[0].rf[i][k], b[0].rf[i][k], 2e-3) << "node " << i << " feature " << k;
    }
  }
}

TEST(LearnedDataset, VoFeaturesDoNotDependOnTheVoFrame) {
  // The same run with the VO frame moved and turned: F_v must not change.
  const Recording rec = Simulated("home.yaml", 2);
  Recording moved = rec;
  const Eigen::Rotation2Dd R(2.0);
  for (VoSample& v : moved.vo) {
    const Eigen::Vector2d p = R * Eigen::Vector2d(v.x, v.y) + Eigen::Vector2d(40.0, -7.0);
    v.x = p.x();
    v.y = p.y();
    v.yaw = std::remainder(v.yaw + 2.0, 2.0 * M_PI);
  }
  const std::vector<Sequence> a = BuildSequences(rec, "a"), b = BuildSequences(moved, "b");
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(a[0].size(), b[0].size());
  for (int i = 0; i < a[0].size(); ++i) {
    for (int k = 0; k < kVoFeatureSize; ++k) {
      EXPECT_NEAR(a[0].vo[i][k], b[0].vo[i][k], 1e-4) << "node " << i << " feature " << k;
    }
  }
}

TEST(LearnedDataset, NormalisationAndTheSplitByTrajectory) {
  std::vector<Sequence> all;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    for (Sequence& s : BuildSequences(Simulated("office-1.yaml", seed, seed == 3 ? 2 : 1),
                                      "rec" + std::to_string(seed))) {
      all.push_back(std::move(s));
    }
  }
  ASSERT_EQ(all.size(), 6u);
  const Normalization n = ComputeNormalization(all);
  EXPECT_EQ(n.rf_mean.size(), static_cast<size_t>(RfFeatureSize(4)));
  for (float s : n.rf_std) EXPECT_GT(s, 0.0f);
  // Labels relative to the reference fix: decimetres, not the floor's metres.
  EXPECT_GT(n.label_std.minCoeff(), 0.02);
  EXPECT_LT(n.label_std.maxCoeff(), 2.0);

  const Split split = SplitByTrajectory(all, 11);
  EXPECT_EQ(split.train.size() + split.validation.size() + split.test.size(), all.size());
  EXPECT_FALSE(split.train.empty());
  EXPECT_FALSE(split.validation.empty());
  // Never one recording in two parts (rec3 has two agents).
  std::set<std::string> train, other;
  for (int i : split.train) train.insert(all[i].recording);
  for (int i : split.validation) other.insert(all[i].recording);
  for (int i : split.test) other.insert(all[i].recording);
  for (const std::string& r : train) EXPECT_EQ(other.count(r), 0u) << r;
  const Split again = SplitByTrajectory(all, 11);
  EXPECT_EQ(again.train, split.train);
  EXPECT_EQ(again.test, split.test);
  EXPECT_THROW(SplitByTrajectory(all, 1, 0.9, 0.2), DataError);
}

TEST(LearnedDataset, ReliabilityTargetsMeasureEachModalityAgainstTheGroundTruth) {
  const std::vector<GtSample> gt = {{0, "a0", 0.0, 0.0, {}}, {1'000'000'000, "a0", 1.0, 0.0, {}}};
  graph::NodeInput node;
  node.t_ns = 1'000'000'000;
  node.fix_xy = Eigen::Vector2d(1.5, 0.0);  // 0.5 m off: one rf_sigma
  vo::VoFeatures v;
  v.valid = true;
  v.t0_ns = 0;
  v.t1_ns = node.t_ns;
  v.r_m = 1.1;  // 10 % long: one vo_sigma
  node.vo = v;
  std::optional<Eigen::Vector2d> q = Reliability(node, gt, 0.1);
  ASSERT_TRUE(q.has_value());
  EXPECT_NEAR(q->x(), std::exp(-0.5), 1e-9);
  EXPECT_NEAR(q->y(), std::exp(-0.5), 1e-9);
  node.fix_xy.reset();
  node.vo->reset = true;
  q = Reliability(node, gt, 0.1);
  ASSERT_TRUE(q.has_value());
  EXPECT_EQ(*q, Eigen::Vector2d::Zero());  // no fix, a VO reset: nothing to trust
  node.t_ns = 5'000'000'000;
  EXPECT_FALSE(Reliability(node, gt, 0.1).has_value());  // no GT near the node

  // office-1 practical, the open_loop path: the bright west corridor, the dim corridor
  // east, the concrete storage room (every anchor behind concrete), the open plan.
  const sim::Environment e = sim::LoadEnvironment(SourcePath("config/environments/office-1.yaml"));
  sim::SimOptions options;
  options.conditions = "practical";
  options.path = "open_loop";
  options.seed = 3;
  const Recording rec =
      sim::Simulate(e, sim::LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml")),
                    sim::LoadVoModelParams(SourcePath("config/sim/vo_model.yaml")), options);
  const std::vector<Sequence> seqs = BuildSequences(rec, "open_loop");
  ASSERT_EQ(seqs.size(), 1u);
  struct Mean {
    double rf = 0.0, vo = 0.0;
    int n = 0;
  } bright, dim, storage;
  const Sequence& s = seqs[0];
  for (int i = 0; i < s.size(); ++i) {
    if (!s.has_label[i]) continue;
    const Eigen::Vector2d& p = s.label[i];
    Mean* m = p.y() < 4.0 && p.x() > 24.0                    ? &storage
              : p.y() >= 4.0 && p.y() <= 8.5 && p.x() > 20.0 ? &dim
              : p.y() >= 4.0 && p.x() < 18.0                 ? &bright
                                                             : nullptr;
    if (m == nullptr) continue;
    m->rf += s.q_rf[i];
    m->vo += s.q_vo[i];
    ++m->n;
  }
  ASSERT_GT(bright.n, 50);
  ASSERT_GT(dim.n, 20);
  ASSERT_GT(storage.n, 20);
  std::printf("q_rf / q_vo: bright %.3f / %.3f, dim %.3f / %.3f, storage %.3f / %.3f\n",
              bright.rf / bright.n, bright.vo / bright.n, dim.rf / dim.n, dim.vo / dim.n,
              storage.rf / storage.n, storage.vo / storage.n);
  EXPECT_LT(dim.vo / dim.n, 0.85 * bright.vo / bright.n);
  EXPECT_LT(storage.rf / storage.n, 0.5 * bright.rf / bright.n);
}

TEST(LearnedDataset, RawFeaturesAreTheAnchorsInFileOrder) {
  const Recording rec = Simulated("office-1.yaml", 5);
  DatasetOptions options;
  options.features.raw = true;
  const std::vector<Sequence> seqs = BuildSequences(rec, "raw", options);
  ASSERT_EQ(seqs.size(), 1u);
  const Sequence& s = seqs[0];
  for (int i = 0; i < s.size(); ++i) {
    ASSERT_EQ(static_cast<int>(s.rf[i].size()), kRawRfFeatureSize);
    ASSERT_EQ(static_cast<int>(s.vo[i].size()), kRawVoFeatureSize);
    EXPECT_EQ(s.reference[i], Eigen::Vector2d::Zero());  // absolute
    for (const rf::RangeObs& r : s.nodes[i].ranges) {
      int slot = 0;
      while (rec.anchors[slot].id != r.anchor) ++slot;
      EXPECT_EQ(s.rf[i][3 * slot], 1.0f);
      EXPECT_FLOAT_EQ(s.rf[i][3 * slot + 1], static_cast<float>(r.range_m));
    }
  }
  Recording many = rec;
  for (int k = 0; k < kRawAnchorSlots; ++k)
    many.anchors.push_back({"extra" + std::to_string(k), {}});
  EXPECT_THROW(BuildSequences(many, "raw", options), DataError);
}

TEST(LearnedDataset, BadOptionsAndNoLabelsAreErrors) {
  const Recording rec = Simulated("home.yaml", 2);
  DatasetOptions options;
  options.features.anchor_slots = 2;
  EXPECT_THROW(BuildSequences(rec, "x", options), DataError);
  Recording no_gt = rec;
  no_gt.gt.clear();
  const std::vector<Sequence> unlabelled = BuildSequences(no_gt, "x");
  ASSERT_EQ(unlabelled.size(), 1u);
  for (bool has : unlabelled[0].has_label) EXPECT_FALSE(has);
  EXPECT_THROW(ComputeNormalization(unlabelled), DataError);
}

}  // namespace
}  // namespace rovar::learned
