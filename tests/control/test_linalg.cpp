// amsys::linalg (common/linalg): the offline dense linear algebra of the controller design and the
// estimator's gains, against matrices whose answers are known in closed form.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <complex>
#include <stdexcept>
#include <vector>

#include "amsys/linalg/linalg.hpp"

namespace {

using amsys::linalg::eigenvalues;

std::vector<std::complex<double>> sorted(const Eigen::VectorXcd& v) {
  std::vector<std::complex<double>> out(v.data(), v.data() + v.size());
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return out;
}

TEST(Linalg, EigenvaluesOfACompanionMatrixAreTheRootsOfItsPolynomial) {
  // s^3 + 6 s^2 + 11 s + 6 = (s + 1)(s + 2)(s + 3)
  Eigen::MatrixXd c(3, 3);
  c << 0, 1, 0,  //
      0, 0, 1,   //
      -6, -11, -6;
  const auto ev = sorted(eigenvalues(c));
  ASSERT_EQ(ev.size(), 3u);
  EXPECT_NEAR(ev[0].real(), -3.0, 1e-12);
  EXPECT_NEAR(ev[1].real(), -2.0, 1e-12);
  EXPECT_NEAR(ev[2].real(), -1.0, 1e-12);
  for (const auto& z : ev) EXPECT_NEAR(z.imag(), 0.0, 1e-12);
}

TEST(Linalg, EigenvaluesOfADampedRotationAreAComplexPair) {
  // [σ ω; -ω σ] has σ ± iω.
  Eigen::MatrixXd r(2, 2);
  r << -0.5, 2.0,  //
      -2.0, -0.5;
  const auto ev = sorted(eigenvalues(r));
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_NEAR(ev[0].real(), -0.5, 1e-12);
  EXPECT_NEAR(ev[0].imag(), -2.0, 1e-12);
  EXPECT_NEAR(ev[1].real(), -0.5, 1e-12);
  EXPECT_NEAR(ev[1].imag(), 2.0, 1e-12);
}

TEST(Linalg, EigenvaluesOfANonSquareMatrixAreRefused) {
  EXPECT_THROW(eigenvalues(Eigen::MatrixXd::Zero(2, 3)), std::invalid_argument);
}

TEST(Linalg, ExponentialOfANilpotentMatrixIsItsFiniteSeries) {
  // N = [0 1; 0 0]: e^{N t} = I + N t, ∫_0^t e^{N s} ds = I t + N t^2 / 2.
  Eigen::MatrixXd n = Eigen::MatrixXd::Zero(2, 2);
  n(0, 1) = 1.0;
  const double t = 0.7;
  const Eigen::MatrixXd e = amsys::linalg::matrix_exponential(n, t);
  const Eigen::MatrixXd i = amsys::linalg::integral_of_exponential(n, t);
  EXPECT_NEAR((e - (Eigen::MatrixXd::Identity(2, 2) + n * t)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((i - (Eigen::MatrixXd::Identity(2, 2) * t + n * t * t / 2.0)).norm(), 0.0, 1e-14);
}

TEST(Linalg, LyapunovSolutionSatisfiesItsEquation) {
  Eigen::MatrixXd f(2, 2);
  f << -1.0, 0.5,  //
      0.0, -2.0;
  const Eigen::MatrixXd w = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd x = amsys::linalg::solve_continuous_lyapunov(f, w);
  EXPECT_LT((f.transpose() * x + x * f + w).norm(), 1e-12);
  EXPECT_LT((x - x.transpose()).norm(), 1e-15);
}

}  // namespace
