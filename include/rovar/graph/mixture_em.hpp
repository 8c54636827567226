#pragma once
// Expectation-maximisation of a range noise model (factors/range_noise_model.hpp) from
// range errors at a solution (Pfeifer et al., ICRA 2019: solve, fit, solve again).
//
// E-step: responsibilities g_ik = w_k N(e_i; mu_k, s_k^2) / sum_j w_j N(e_i; mu_j, s_j^2);
// M-step: w_k = mean_i g_ik, mu_k = sum_i g_ik e_i / sum_i g_ik, s_k^2 = sum_i g_ik (e_i -
// mu_k)^2 / sum_i g_ik; until the mean log-likelihood changes by less than tolerance.
// Warm-started from the model's components (K stays). Two guards keep a component from
// collapsing onto a few errors (a solution fits some ranges exactly, e.g. where a node
// has a single range): s_k >= max(min_sigma_m, min_sigma_of_spread * 1.4826 MAD(e)) and
// w_k >= min_weight. Fewer than min_samples errors: the model is left as it is.

#include <utility>
#include <vector>

#include "factors/range_noise_model.hpp"

namespace rovar::graph {

struct MixtureEmOptions {
  int max_iterations = 100;
  double tolerance = 1e-7;           // on the mean log-likelihood per error
  double min_sigma_m = 1e-3;         // an absolute floor (the ranging resolution is ~1 cm)
  double min_sigma_of_spread = 0.1;  // times the errors' robust std (1.4826 MAD)
  double min_weight = 1e-3;
  int min_samples = 40;
};

// EM of the model's components (K >= 1) from the errors; false (the model unchanged)
// for fewer than min_samples errors.
bool FitMixture(const std::vector<double>& errors_m,
                factors::RangeNoiseModel* model,
                const MixtureEmOptions& options = {});

// A Student-t (its kind kStudentT) by maximum likelihood: for each nu of a grid from 1
// (Cauchy) to 64 (nearly Gaussian), EM of mu and s (Lange, Little and Taylor, "Robust
// statistical modeling using the t distribution", JASA 1989: weights w_i = (nu + 1) /
// (nu + u_i^2), mu = sum w e / sum w, s^2 = sum w (e - mu)^2 / n, from the errors'
// median and robust spread, until mu and s move by less than 1e-4 s), then
// the nu of the largest log-likelihood. s has MixtureEm's floor. False (unchanged) for
// fewer than min_samples errors.
bool FitStudentT(const std::vector<double>& errors_m,
                 factors::RangeNoiseModel* model,
                 const MixtureEmOptions& options = {});

// One Gaussian that a robust loss goes with: the errors' median and robust spread (at
// least min_sigma_m), not EM's mean and std, which follow the outliers the loss is there
// for; false (unchanged) for fewer than min_samples errors.
bool FitRobustGaussian(const std::vector<double>& errors_m,
                       factors::RangeNoiseModel* model,
                       const MixtureEmOptions& options = {});

// The median and the robust std (1.4826 MAD) of x; (0, 0) for none.
std::pair<double, double> RobustCentre(std::vector<double> x);

// The largest change between two models of the same K, in units a caller can threshold:
// max over components of |dmu| / s, |ds| / s and |dw| (s: the old sigma), and a
// Student-t's |dnu| / nu.
double ModelChange(const factors::RangeNoiseModel& before, const factors::RangeNoiseModel& after);

}  // namespace rovar::graph
