#include "omniguide/fit/polynomial.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <set>
#include <string>

namespace omniguide::fit {

double Polynomial::operator()(double x) const {
  double value = 0.0;
  for (auto it = coefficients.rbegin(); it != coefficients.rend(); ++it) value = value * x + *it;
  return value;
}

double Polynomial::Derivative(double x) const {
  double value = 0.0;
  for (int power = degree(); power >= 1; --power) value = value * x + power * coefficients[power];
  return value;
}

bool PolynomialFitOptions::IsValid(std::string* error) const {
  if (degree < 0 || degree > 12) {
    if (error) *error = "degree must be in [0, 12], got " + std::to_string(degree);
    return false;
  }
  return true;
}

Expected<PolynomialFitSummary> FitPolynomial(std::span<const double> x, std::span<const double> y,
                                             const PolynomialFitOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  if (x.size() != y.size()) {
    return Error::InvalidInput("x and y have different lengths (" + std::to_string(x.size()) +
                               " vs " + std::to_string(y.size()) + ")");
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      return Error::InvalidInput("sample " + std::to_string(i + 1) + " is not finite");
    }
  }
  const int k = options.degree;
  const std::set<double> distinct(x.begin(), x.end());
  if (static_cast<int>(distinct.size()) < k + 1) {
    return Error::InvalidInput("a degree-" + std::to_string(k) + " fit needs at least " +
                               std::to_string(k + 1) + " distinct abscissae, got " +
                               std::to_string(distinct.size()));
  }

  // Scale abscissae to [−1, 1]: t = (x − centre) / half_range.
  const auto [min_it, max_it] = std::minmax_element(x.begin(), x.end());
  const double centre = 0.5 * (*min_it + *max_it);
  const double half_range = std::max(0.5 * (*max_it - *min_it), 1e-300);
  const Eigen::Index n = static_cast<Eigen::Index>(x.size());
  Eigen::MatrixXd design(n, k + 1);
  Eigen::VectorXd rhs(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = (x[i] - centre) / half_range;
    double power = 1.0;
    for (int j = 0; j <= k; ++j) {
      design(i, j) = power;
      power *= t;
    }
    rhs(i) = y[i];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  const Eigen::VectorXd scaled = qr.solve(rhs);  // coefficients of powers of t

  // Back to powers of x: Σ_j s_j ((x − m)/h)^j = Σ_i x^i Σ_{j≥i} s_j C(j,i) (−m)^{j−i} / h^j.
  std::vector<double> coefficients(k + 1, 0.0);
  for (int j = 0; j <= k; ++j) {
    const double sj = scaled(j) / std::pow(half_range, j);
    double binomial = 1.0;  // C(j, i), built up over i
    for (int i = 0; i <= j; ++i) {
      if (i > 0) binomial = binomial * (j - i + 1) / i;
      coefficients[i] += sj * binomial * std::pow(-centre, j - i);
    }
  }

  PolynomialFitSummary summary;
  summary.polynomial.coefficients = std::move(coefficients);
  summary.residuals.resize(x.size());
  double sum_squares = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = (x[i] - centre) / half_range;
    double fitted = 0.0;  // evaluate in the scaled basis: exact to rounding
    for (int j = k; j >= 0; --j) fitted = fitted * t + scaled(j);
    summary.residuals[i] = y[i] - fitted;
    sum_squares += summary.residuals[i] * summary.residuals[i];
    summary.max_abs_residual = std::max(summary.max_abs_residual, std::abs(summary.residuals[i]));
  }
  summary.rms_residual = std::sqrt(sum_squares / static_cast<double>(x.size()));
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(design);
  const Eigen::VectorXd singular = svd.singularValues();
  summary.condition_number = singular(0) / singular(singular.size() - 1);
  return summary;
}

Polynomial FitPolynomialNormalEquations(std::span<const double> x, std::span<const double> y,
                                        int degree) {
  const int k = degree;
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(k + 1, k + 1);  // Eq. 4.7, left
  Eigen::VectorXd moments = Eigen::VectorXd::Zero(k + 1);        // Eq. 4.7, right
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (int r = 0; r <= k; ++r) {
      moments(r) += std::pow(x[i], r) * y[i];
      for (int c = 0; c <= k; ++c) normal(r, c) += std::pow(x[i], r + c);
    }
  }
  const Eigen::VectorXd solution = normal.inverse() * moments;  // Eq. 4.10, literally
  return Polynomial{std::vector<double>(solution.data(), solution.data() + solution.size())};
}

}  // namespace omniguide::fit
