#include "rovar/graph/mixture_em.hpp"

#include <algorithm>
#include <cmath>

#include "factors/pose2.hpp"

namespace rovar::graph {

std::pair<double, double> RobustCentre(std::vector<double> x) {
  if (x.empty()) return {0.0, 0.0};
  const auto mid = x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2);
  std::nth_element(x.begin(), mid, x.end());
  const double median = *mid;
  for (double& v : x) v = std::abs(v - median);
  std::nth_element(x.begin(), mid, x.end());
  return {median, 1.4826 * *mid};
}

bool FitMixture(const std::vector<double>& errors_m,
                factors::RangeNoiseModel* model,
                const MixtureEmOptions& options) {
  std::vector<factors::RangeNoiseModel::Component>& comps = model->components;
  const size_t n = errors_m.size(), k_count = comps.size();
  if (n < static_cast<size_t>(std::max(options.min_samples, 1)) || k_count == 0) return false;
  const double sigma_floor =
      std::max(options.min_sigma_m, options.min_sigma_of_spread * RobustCentre(errors_m).second);
  const double log_sqrt_2pi = 0.5 * std::log(2.0 * factors::kPi);
  std::vector<double> log_p(k_count), sum_g(k_count), sum_ge(k_count), sum_gee(k_count);
  double previous = -INFINITY;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    std::fill(sum_g.begin(), sum_g.end(), 0.0);
    std::fill(sum_ge.begin(), sum_ge.end(), 0.0);
    std::fill(sum_gee.begin(), sum_gee.end(), 0.0);
    double total_log_likelihood = 0.0;
    for (double e : errors_m) {
      double top = -INFINITY;
      for (size_t k = 0; k < k_count; ++k) {
        const double u = (e - comps[k].mean_m) / comps[k].sigma_m;
        log_p[k] = std::log(comps[k].weight / comps[k].sigma_m) - log_sqrt_2pi - 0.5 * u * u;
        top = std::max(top, log_p[k]);
      }
      double norm = 0.0;
      for (size_t k = 0; k < k_count; ++k) norm += std::exp(log_p[k] - top);
      total_log_likelihood += top + std::log(norm);
      for (size_t k = 0; k < k_count; ++k) {
        const double g = std::exp(log_p[k] - top) / norm;
        sum_g[k] += g;
        sum_ge[k] += g * e;
        sum_gee[k] += g * e * e;
      }
    }
    const double mean_log_likelihood = total_log_likelihood / static_cast<double>(n);
    double weight_sum = 0.0;
    for (size_t k = 0; k < k_count; ++k) {
      factors::RangeNoiseModel::Component& c = comps[k];
      if (sum_g[k] > 1e-12) {
        c.mean_m = sum_ge[k] / sum_g[k];
        const double var = std::max(sum_gee[k] / sum_g[k] - c.mean_m * c.mean_m, 0.0);
        c.sigma_m = std::max(std::sqrt(var), sigma_floor);
      }
      c.weight = std::max(sum_g[k] / static_cast<double>(n), options.min_weight);
      weight_sum += c.weight;
    }
    for (auto& c : comps) c.weight /= weight_sum;
    if (std::abs(mean_log_likelihood - previous) < options.tolerance) break;
    previous = mean_log_likelihood;
  }
  return true;
}

namespace {

// The mean log-likelihood of a Student-t (mu, s, nu) over the errors.
double StudentTLogLikelihood(const std::vector<double>& errors_m,
                             const factors::RangeNoiseModel::Component& c,
                             double nu) {
  const double constant = std::lgamma(0.5 * (nu + 1.0)) - std::lgamma(0.5 * nu) -
                          0.5 * std::log(nu * factors::kPi) - std::log(c.sigma_m);
  double sum = 0.0;
  for (double e : errors_m) {
    const double u = (e - c.mean_m) / c.sigma_m;
    sum += std::log1p(u * u / nu);
  }
  return constant - 0.5 * (nu + 1.0) * sum / static_cast<double>(errors_m.size());
}

// EM of mu and s for a fixed nu, from c, until they move by less than 1e-4 s.
factors::RangeNoiseModel::Component FitStudentTScale(const std::vector<double>& errors_m,
                                                     factors::RangeNoiseModel::Component c,
                                                     double nu,
                                                     double sigma_floor,
                                                     const MixtureEmOptions& options) {
  std::vector<double> w(errors_m.size());  // the E-step's weights at (mu, s)
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    double sum_w = 0.0, sum_we = 0.0;
    for (size_t i = 0; i < errors_m.size(); ++i) {
      const double u = (errors_m[i] - c.mean_m) / c.sigma_m;
      w[i] = (nu + 1.0) / (nu + u * u);
      sum_w += w[i];
      sum_we += w[i] * errors_m[i];
    }
    const double mean = sum_we / sum_w;
    double sum_wee = 0.0;
    for (size_t i = 0; i < errors_m.size(); ++i) {
      sum_wee += w[i] * (errors_m[i] - mean) * (errors_m[i] - mean);
    }
    const double sigma =
        std::max(std::sqrt(sum_wee / static_cast<double>(errors_m.size())), sigma_floor);
    const double step = std::max(std::abs(mean - c.mean_m), std::abs(sigma - c.sigma_m));
    c.mean_m = mean;
    c.sigma_m = sigma;
    if (step < 1e-4 * sigma) break;
  }
  return c;
}

}  // namespace

bool FitStudentT(const std::vector<double>& errors_m,
                 factors::RangeNoiseModel* model,
                 const MixtureEmOptions& options) {
  if (errors_m.size() < static_cast<size_t>(std::max(options.min_samples, 1))) return false;
  const auto [median, spread] = RobustCentre(errors_m);
  const double sigma_floor = std::max(options.min_sigma_m, options.min_sigma_of_spread * spread);
  const factors::RangeNoiseModel::Component start{1.0, median, std::max(spread, sigma_floor)};
  double best_log_likelihood = -INFINITY;
  for (double nu : {1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 24.0, 32.0, 64.0}) {
    const factors::RangeNoiseModel::Component c =
        FitStudentTScale(errors_m, start, nu, sigma_floor, options);
    const double log_likelihood = StudentTLogLikelihood(errors_m, c, nu);
    if (log_likelihood > best_log_likelihood) {
      best_log_likelihood = log_likelihood;
      model->components = {c};
      model->dof = nu;
    }
  }
  return true;
}

bool FitRobustGaussian(const std::vector<double>& errors_m,
                       factors::RangeNoiseModel* model,
                       const MixtureEmOptions& options) {
  if (errors_m.size() < static_cast<size_t>(std::max(options.min_samples, 1))) return false;
  const auto [median, spread] = RobustCentre(errors_m);
  model->components = {{1.0, median, std::max(spread, options.min_sigma_m)}};
  return true;
}

double ModelChange(const factors::RangeNoiseModel& before, const factors::RangeNoiseModel& after) {
  double change = 0.0;
  const size_t k_count = std::min(before.components.size(), after.components.size());
  for (size_t k = 0; k < k_count; ++k) {
    const auto& b = before.components[k];
    const auto& a = after.components[k];
    change = std::max({change, std::abs(a.mean_m - b.mean_m) / b.sigma_m,
                       std::abs(a.sigma_m - b.sigma_m) / b.sigma_m, std::abs(a.weight - b.weight)});
  }
  if (before.kind == factors::RangeNoiseModel::Kind::kStudentT) {
    change = std::max(change, std::abs(after.dof - before.dof) / before.dof);
  }
  return change;
}

}  // namespace rovar::graph
