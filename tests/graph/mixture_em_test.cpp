#include "rovar/graph/mixture_em.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace rovar::graph {
namespace {

using factors::RangeNoiseModel;

RangeNoiseModel Start(int components, double sigma_m) {
  RangeNoiseModel model;
  model.components.clear();
  for (int k = 0; k < components; ++k) {
    model.components.push_back({components == 1 ? 1.0 : (k == 0 ? 0.7 : 0.3 / (components - 1)),
                                0.0, sigma_m * std::pow(3.0, k)});
  }
  return model;
}

// LoS ranges (80 %, +0.03 m, 0.05 m) and NLoS ones (20 %, +0.5 m, 0.25 m), from a start
// at one sigma of 0.1 m: EM finds both.
TEST(MixtureEm, RecoversALosAndAnNlosComponent) {
  std::mt19937 rng(3);
  std::normal_distribution<double> los(0.03, 0.05), nlos(0.5, 0.25);
  std::bernoulli_distribution is_nlos(0.2);
  std::vector<double> errors;
  for (int i = 0; i < 20000; ++i) errors.push_back(is_nlos(rng) ? nlos(rng) : los(rng));
  RangeNoiseModel model = Start(2, 0.1);
  ASSERT_TRUE(FitMixture(errors, &model));
  const auto& a = model.components[0];
  const auto& b = model.components[1];
  EXPECT_NEAR(a.weight, 0.8, 0.02);
  EXPECT_NEAR(a.mean_m, 0.03, 0.005);
  EXPECT_NEAR(a.sigma_m, 0.05, 0.004);
  EXPECT_NEAR(b.mean_m, 0.5, 0.03);
  EXPECT_NEAR(b.sigma_m, 0.25, 0.02);
  std::string error;
  EXPECT_TRUE(model.IsValid(&error)) << error;
  // One component: the mean and the standard deviation.
  RangeNoiseModel gaussian = Start(1, 0.1);
  ASSERT_TRUE(FitMixture(errors, &gaussian));
  double mean = 0.0, var = 0.0;
  for (double e : errors) mean += e / static_cast<double>(errors.size());
  for (double e : errors) var += (e - mean) * (e - mean) / static_cast<double>(errors.size());
  EXPECT_NEAR(gaussian.components[0].mean_m, mean, 1e-9);
  EXPECT_NEAR(gaussian.components[0].sigma_m, std::sqrt(var), 1e-9);
  EXPECT_GT(ModelChange(Start(1, 0.1), gaussian), 0.5);
  EXPECT_EQ(ModelChange(gaussian, gaussian), 0.0);
}

// Errors a solution fits exactly (a node with one range) do not collapse a component:
// its sigma stays at 0.1 of the errors' robust spread; too few errors leave the model.
TEST(MixtureEm, AComponentDoesNotCollapseOntoExactFits) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<double> errors;
  for (int i = 0; i < 3000; ++i) errors.push_back(i % 3 == 0 ? 0.0 : noise(rng));
  RangeNoiseModel model = Start(2, 0.1);
  ASSERT_TRUE(FitMixture(errors, &model));
  for (const auto& c : model.components)
    EXPECT_GE(c.sigma_m, 0.004) << c.weight;  // 1e-3 without the guard
  RangeNoiseModel untouched = Start(2, 0.1);
  const std::vector<double> few(errors.begin(), errors.begin() + 20);
  EXPECT_FALSE(FitMixture(few, &untouched));
  EXPECT_EQ(ModelChange(Start(2, 0.1), untouched), 0.0);
}

// Student-t errors (nu 3, +0.05 m, 0.08 m): the fit finds the dof on its grid's
// neighbourhood, the bias and the scale; Gaussian errors give a large dof; too few
// errors leave the model.
TEST(MixtureEm, AStudentTFitFindsItsDegreesOfFreedom) {
  std::mt19937 rng(7);
  std::student_t_distribution<double> t3(3.0);
  std::normal_distribution<double> gauss(-0.02, 0.1);
  std::vector<double> heavy, light;
  for (int i = 0; i < 20000; ++i) {
    heavy.push_back(0.05 + 0.08 * t3(rng));
    light.push_back(gauss(rng));
  }
  RangeNoiseModel model;
  model.kind = RangeNoiseModel::Kind::kStudentT;
  ASSERT_TRUE(FitStudentT(heavy, &model));
  EXPECT_GE(model.dof, 2.0);
  EXPECT_LE(model.dof, 4.0);
  ASSERT_EQ(model.components.size(), 1u);
  EXPECT_NEAR(model.components[0].mean_m, 0.05, 0.003);
  EXPECT_NEAR(model.components[0].sigma_m, 0.08, 0.006);
  std::string error;
  EXPECT_TRUE(model.IsValid(&error)) << error;
  RangeNoiseModel other = model;
  ASSERT_TRUE(FitStudentT(light, &other));
  EXPECT_GE(other.dof, 24.0);
  EXPECT_NEAR(other.components[0].mean_m, -0.02, 0.003);
  EXPECT_NEAR(other.components[0].sigma_m, 0.1, 0.006);
  EXPECT_GT(ModelChange(model, other), 1.0);  // the dof moved 8x or more
  const RangeNoiseModel before = other;
  EXPECT_FALSE(FitStudentT({light.begin(), light.begin() + 20}, &other));
  EXPECT_EQ(ModelChange(before, other), 0.0);
}

}  // namespace
}  // namespace rovar::graph
