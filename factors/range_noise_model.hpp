#pragma once
// The error model of a range factor when it is estimated from the data (uwb_range's
// noise_model: gaussian | student_t | max_mixture | sum_mixture; graph/mixture_em.hpp
// fits it), over the range error e = predicted - measured (m).
//
// A mixture of K Gaussians: p(e) = sum_k w_k N(e; mu_k, s_k^2), c_k = w_k / s_k,
// u_k = (e - mu_k) / s_k. Its negative log-likelihood as least-squares residuals (two
// per range, so that the cost 0.5 |r|^2 is -ln p(e) up to a constant), after Pfeifer et
// al., "Expectation-Maximization for Adaptive Mixture Models in Graph Optimization"
// (ICRA 2019), with the sum-mixture split of Pfeifer, Lange and Protzel (RA-L 2021):
//   m = argmax_k c_k exp(-u_k^2 / 2)   (the dominant component at e)
//   max-mixture (ln p ~ ln max_k ...):   r0 = u_m,   r1 = sqrt(2 ln(c_max / c_m))
//   sum-mixture (ln p exactly):          r0 = u_m,
//       r1 = sqrt(2 ln(K c_max) - 2 ln(sum_k c_k exp(-(u_k^2 - u_m^2) / 2)) + eps)
// r1^2 >= 0 holds because every term of the sum is <= c_max (m dominates) and the sum is
// >= c_m's term; eps (1e-6) keeps the square root differentiable where r1 would be 0. A
// Gaussian (K = 1) is r0 = (e - mu) / s and r1 = 0: the mean is a range bias common to
// every anchor, s the noise scale; Kind::kGaussian (one component, always) has r0
// alone, the range factor's one residual (uwb_range_factor.hpp). The means let the
// mixture model NLoS ranges (long, with a wider spread) and a constant bias without a
// robust loss. Until a model is fitted (its builder starts from one Gaussian at the
// configured sigma), huber_k > 0 bends a Gaussian's r0 as Ceres's HuberLoss would:
// r0 = sign(u) sqrt(2 k |u| - k^2) for |u| > k, so that a first solve far from the
// solution is not pulled by the Gaussian's quadratic tails.
//
// Kind::kStudentT: one component (mu, s) and dof nu, the Student-t density
// p(e) ~ (1 + u^2 / nu)^(-(nu + 1) / 2), u = (e - mu) / s; heavy tails of its own (no
// robust loss goes with it), a Gaussian as nu grows, Cauchy at nu = 1. One residual:
//   r0 = u sqrt((nu + 1) / nu g(u^2 / nu)),  g(x) = ln(1 + x) / x  (g(0) = 1),
// so 0.5 r0^2 = (nu + 1) / 2 ln(1 + u^2 / nu) = -ln p(e) up to a constant, and r0 is
// smooth through u = 0 (r0 ~ u sqrt((nu + 1) / nu) there).

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace rovar::factors {

struct RangeNoiseModel {
  enum class Kind { kGaussian, kStudentT, kMaxMixture, kSumMixture };
  struct Component {
    double weight = 1.0;  // > 0; the weights sum to 1
    double mean_m = 0.0;
    double sigma_m = 0.1;  // > 0
  };

  Kind kind = Kind::kSumMixture;
  std::vector<Component> components = {Component{}};
  double huber_k = 0.0;  // > 0: a Gaussian's r0 robust (in sigmas); 0: as is
  double dof = 4.0;      // kStudentT's nu (> 0)

  // The factor's residual count: 1 for kGaussian and kStudentT, else 2.
  int Residuals() const { return kind == Kind::kGaussian || kind == Kind::kStudentT ? 1 : 2; }

  // Finite, positive weights summing to 1 (1e-6), positive sigmas, at least one (one
  // for kGaussian and kStudentT, whose dof is finite and > 0).
  bool IsValid(std::string* error) const {
    double sum = 0.0;
    bool ok = !components.empty() && (Residuals() == 2 || components.size() == 1) &&
              (kind != Kind::kStudentT || (std::isfinite(dof) && dof > 0.0));
    for (const Component& c : components) {
      ok = ok && std::isfinite(c.weight) && c.weight > 0.0 && std::isfinite(c.mean_m) &&
           std::isfinite(c.sigma_m) && c.sigma_m > 0.0;
      sum += c.weight;
    }
    ok = ok && std::abs(sum - 1.0) < 1e-6;
    if (!ok && error != nullptr) {
      *error =
          "RangeNoiseModel: components need weights > 0 summing to 1 and sigmas > 0 (one "
          "for a Gaussian or a Student-t, with dof > 0)";
    }
    return ok;
  }

  // The one residual of kGaussian ((e - mu) / s) or kStudentT (above) for the range
  // error e (double or ceres::Jet).
  template <typename T>
  T WhitenOne(const T& e) const {
    using std::log;
    using std::sqrt;
    const Component& c = components[0];
    const T u = (e - c.mean_m) / c.sigma_m;
    if (kind != Kind::kStudentT) return u;
    const T x = u * u / dof;
    // g(x) = ln(1 + x) / x; below 1e-6 its series 1 - x / 2 (exact to 3e-13).
    const T g = ScalarPart(x) < 1e-6 ? T(1.0) - 0.5 * x : log(T(1.0) + x) / x;
    return u * sqrt((dof + 1.0) / dof * g);
  }

  // r[0], r[1] for the range error e (double or ceres::Jet): a mixture's, or a one-
  // residual kind's r0 with r1 = 0.
  template <typename T>
  void Whiten(const T& e, T* r) const {
    using std::exp;
    using std::log;
    using std::sqrt;
    if (kind == Kind::kStudentT) {
      r[0] = WhitenOne(e);
      r[1] = T(0.0);
      return;
    }
    const int m = Dominant(ScalarPart(e));
    const Component& cm = components[m];
    r[0] = (e - cm.mean_m) / cm.sigma_m;
    const double c_max = MaxCoefficient();
    const double c_m = cm.weight / cm.sigma_m;
    if (components.size() == 1) {
      if (huber_k > 0.0 && std::abs(ScalarPart(r[0])) > huber_k) {
        const T magnitude = sqrt(2.0 * huber_k * (r[0] < 0.0 ? -r[0] : r[0]) - huber_k * huber_k);
        r[0] = r[0] < 0.0 ? -magnitude : magnitude;
      }
      r[1] = T(0.0);
    } else if (kind == Kind::kMaxMixture) {
      r[1] = T(std::sqrt(2.0 * std::log(c_max / c_m)));
    } else {
      T sum(0.0);
      for (const Component& c : components) {
        const T u = (e - c.mean_m) / c.sigma_m;
        sum += (c.weight / c.sigma_m) * exp(-0.5 * (u * u - r[0] * r[0]));
      }
      const double log_k_c_max = std::log(static_cast<double>(components.size()) * c_max);
      r[1] = sqrt(2.0 * (log_k_c_max - log(sum)) + 1e-6);
    }
  }

  // The component with the largest density at e.
  int Dominant(double e) const {
    int best = 0;
    double best_log = -INFINITY;
    for (size_t k = 0; k < components.size(); ++k) {
      const Component& c = components[k];
      const double u = (e - c.mean_m) / c.sigma_m;
      const double log_density = std::log(c.weight / c.sigma_m) - 0.5 * u * u;
      if (log_density > best_log) {
        best_log = log_density;
        best = static_cast<int>(k);
      }
    }
    return best;
  }

  // Whether an innovation nu (predicted - measured, m) with the prediction's own variance
  // var_pred (m^2) is plausible under some component: (nu - mu_k)^2 / (var_pred + s_k^2)
  // <= chi2 (a gate for the mixture, as for one Gaussian); a Student-t's residual at that
  // standardised innovation, r0^2 <= chi2 (its tails pass what a Gaussian's would not).
  bool Plausible(double nu, double var_pred, double chi2) const {
    if (kind == Kind::kStudentT) {
      const Component& c = components[0];
      const double u_sq = (nu - c.mean_m) * (nu - c.mean_m) / (var_pred + c.sigma_m * c.sigma_m);
      return (dof + 1.0) * std::log1p(u_sq / dof) <= chi2;
    }
    return std::any_of(components.begin(), components.end(), [&](const Component& c) {
      const double d = nu - c.mean_m;
      return d * d <= chi2 * (var_pred + c.sigma_m * c.sigma_m);
    });
  }

 private:
  double MaxCoefficient() const {
    double c_max = 0.0;
    for (const Component& c : components) c_max = std::max(c_max, c.weight / c.sigma_m);
    return c_max;
  }
  static double ScalarPart(double e) { return e; }
  template <typename J>
  static double ScalarPart(const J& e) {
    return e.a;
  }
};

}  // namespace rovar::factors
