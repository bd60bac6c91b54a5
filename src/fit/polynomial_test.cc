#include "omniguide/fit/polynomial.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace omniguide::fit {
namespace {

TEST(PolynomialFitTest, RecoversAnExactPolynomial) {
  const Polynomial truth{{1.5, -0.25, 0.125, 0.01}};
  std::vector<double> x, y;
  for (int i = 0; i < 30; ++i) {
    x.push_back(-3.0 + 0.2 * i);
    y.push_back(truth(x.back()));
  }
  PolynomialFitOptions options;
  options.degree = 3;
  const PolynomialFitSummary fit = *FitPolynomial(x, y, options);
  for (int i = 0; i <= 3; ++i)
    EXPECT_NEAR(fit.polynomial.coefficients[i], truth.coefficients[i], 1e-12);
  EXPECT_LT(fit.rms_residual, 1e-12);
}

TEST(PolynomialFitTest, EqualsNormalEquationsWhereTheyAreWellConditioned) {
  // ERRATA 8: same least-squares problem, same answer, where Eq. 4.10 can be trusted.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<double> x, y;
  for (int i = 0; i < 40; ++i) {
    x.push_back(-1.0 + 0.05 * i);
    y.push_back(0.3 + 0.7 * x.back() - 0.2 * x.back() * x.back() + noise(rng));
  }
  PolynomialFitOptions options;
  options.degree = 2;
  const PolynomialFitSummary qr = *FitPolynomial(x, y, options);
  const Polynomial normal = FitPolynomialNormalEquations(x, y, 2);
  for (int i = 0; i <= 2; ++i)
    EXPECT_NEAR(qr.polynomial.coefficients[i], normal.coefficients[i], 1e-12);
}

TEST(PolynomialFitTest, StaysAccurateWhereNormalEquationsFail) {
  // A 5th-degree f_r-like fit over large abscissae (x in 100…600): the unscaled normal
  // equations have condition ~1e30 and lose every digit; the scaled QR fit does not.
  const Polynomial truth{{2.0, 0.5, -1e-3, 2e-6, -1e-9, 3e-13}};
  std::vector<double> x, y;
  for (int i = 0; i <= 100; ++i) {
    x.push_back(100.0 + 5.0 * i);
    y.push_back(truth(x.back()));
  }
  PolynomialFitOptions options;
  options.degree = 5;
  const PolynomialFitSummary qr = *FitPolynomial(x, y, options);
  const Polynomial normal = FitPolynomialNormalEquations(x, y, 5);
  double qr_error = 0.0, normal_error = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    qr_error = std::max(qr_error, std::abs(qr.polynomial(x[i]) - y[i]));
    normal_error = std::max(normal_error, std::abs(normal(x[i]) - y[i]));
  }
  EXPECT_LT(qr_error, 1e-6);
  EXPECT_GT(normal_error, 100.0 * qr_error);
  EXPECT_LT(qr.condition_number, 100.0);
}

TEST(PolynomialFitTest, DerivativeAndEvaluation) {
  const Polynomial p{{1.0, 2.0, 3.0}};
  EXPECT_DOUBLE_EQ(p(2.0), 1.0 + 4.0 + 12.0);
  EXPECT_DOUBLE_EQ(p.Derivative(2.0), 2.0 + 12.0);
  EXPECT_EQ(p.degree(), 2);
}

TEST(PolynomialFitTest, RejectsBadInput) {
  PolynomialFitOptions options;
  options.degree = 2;
  const std::vector<double> two{1.0, 2.0};
  EXPECT_FALSE(FitPolynomial(two, two, options).has_value());  // too few distinct x
  const std::vector<double> three{1.0, 2.0, 3.0}, nan_y{1.0, std::nan(""), 2.0};
  EXPECT_FALSE(FitPolynomial(three, nan_y, options).has_value());
  EXPECT_FALSE(FitPolynomial(three, two, options).has_value());
  options.degree = -1;
  EXPECT_FALSE(FitPolynomial(three, three, options).has_value());
}

}  // namespace
}  // namespace omniguide::fit
