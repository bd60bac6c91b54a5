// Polynomial least squares (thesis Eq. 4.1–4.10), solved by QR on scaled abscissae.
//
// ERRATA 8: the normal equations of Eq. 4.10, A = (XᵀX)⁻¹XᵀY, square the condition number of the
// Vandermonde matrix; for the 5th-degree f_r of Eq. 4.11 with α in radians, or x in cm up to
// 500, they lose most of the digits of double precision. We map x to t = (x − centre)/scale
// ∈ [−1, 1], solve the same least-squares problem with a column-pivoting Householder QR, and
// convert the coefficients back to powers of x. Where the normal equations are well
// conditioned both give the same answer (pinned by a test).
#pragma once

#include <span>
#include <vector>

#include "omniguide/core/expected.h"

namespace omniguide::fit {

/// y = c[0] + c[1] x + … + c[k] x^k.
struct Polynomial {
  std::vector<double> coefficients;

  int degree() const { return static_cast<int>(coefficients.size()) - 1; }
  /// Horner evaluation; cost O(k).
  double operator()(double x) const;
  /// dy/dx at x.
  double Derivative(double x) const;
};

struct PolynomialFitOptions {
  int degree = 2;  ///< k ≥ 0; needs at least k + 1 distinct abscissae

  bool IsValid(std::string* error) const;
};

struct PolynomialFitSummary {
  Polynomial polynomial;
  std::vector<double> residuals;  ///< y_i − p(x_i), same order as the input
  double rms_residual = 0.0;      ///< sqrt(mean residual²)
  double max_abs_residual = 0.0;
  /// Condition number of the scaled design matrix (ratio of extreme singular values).
  double condition_number = 0.0;
};

/// Least-squares fit of a degree-k polynomial to (x_i, y_i). Fails (kInvalidInput) on
/// mismatched sizes, non-finite data or fewer than k + 1 distinct x.
Expected<PolynomialFitSummary> FitPolynomial(std::span<const double> x, std::span<const double> y,
                                             const PolynomialFitOptions& options);

/// The textbook solution of Eq. 4.10 (normal equations, unscaled). Kept only to show, in tests
/// and docs, where it agrees with FitPolynomial and where it breaks down.
Polynomial FitPolynomialNormalEquations(std::span<const double> x, std::span<const double> y,
                                        int degree);

}  // namespace omniguide::fit
