// Laguerre MPC design (docs/control.md §2.3 and §2.6).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <vector>

#include "amsys/control/laguerre_mpc.hpp"
#include "amsys/linalg/linalg.hpp"

using namespace amsys::control;

namespace {

LaguerreParams params(double pole, int terms, double horizon, double alpha, double beta) {
  LaguerreParams p;
  p.pole = pole;
  p.terms = terms;
  p.horizon_s = horizon;
  p.alpha = alpha;
  p.beta = beta;
  return p;
}

// Table 1: a = 0.6, b = 6, Tp = 70; ζ: α = 10, β = 5; σ: α = 15, β = 10.
const LaguerreParams kPaperZeta = params(0.6, 6, 70.0, 10.0, 5.0);
const LaguerreParams kPaperSigma = params(0.6, 6, 70.0, 15.0, 10.0);
// p = α + 2β (docs/control.md §2.6).
const LaguerreParams kMatchedZeta = params(20.0, 6, 70.0, 10.0, 5.0);
const LaguerreParams kMatchedSigma = params(35.0, 6, 70.0, 15.0, 10.0);

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1e-300, b.norm());
}

}  // namespace

TEST(LaguerreBasis, LyapunovIdentityHoldsWithIdentityForAnyPoleAndLength) {
  for (double pole : {0.6, 5.0, 20.0, 35.0}) {
    for (int n : {1, 2, 6, 12, 16}) {
      const Eigen::MatrixXd al = laguerre_generator(pole, n);
      const Eigen::VectorXd l0 = laguerre_initial(pole, n);
      const Eigen::MatrixXd residual = al + al.transpose() + l0 * l0.transpose();  // X = I
      EXPECT_LT(residual.norm(), 1e-12 * (1.0 + pole * n)) << "p=" << pole << " N=" << n;
      // ...and the Lyapunov solver finds X = I from (A_l^T)^T X + X A_l^T + L0 L0^T = 0.
      const Eigen::MatrixXd x =
          amsys::linalg::solve_continuous_lyapunov(al.transpose(), l0 * l0.transpose());
      EXPECT_LT((x - Eigen::MatrixXd::Identity(n, n)).norm(), 1e-10) << "p=" << pole;
    }
  }
}

TEST(LaguerreMpc, CareGivesTheBetaShiftedLqrGainsOfTheReferenceTable) {
  const LaguerreMpcDesign z = design_laguerre_mpc(kMatchedZeta);
  const LaguerreMpcDesign s = design_laguerre_mpc(kMatchedSigma);
  // The table of docs/control.md §2.6 prints the gains to five digits.
  EXPECT_LT(rel(z.k_lqr, Eigen::RowVector3d(30.0, 300.0, 1000.0)), 1e-4) << z.k_lqr;
  EXPECT_LT(rel(s.k_lqr, Eigen::RowVector3d(60.0, 1200.0, 8000.0)), 1e-4) << s.k_lqr;
  // Exactly: for G(s) = 1/(s - β)^3, Q = C^T C, R = 1 the LQR poles of the shifted model are the
  // stable roots of (s^2 - β^2)^3 = 1, i.e. s^2 ∈ {β^2 + 1, β^2 + e^{±2πi/3}}; shifted back by -β.
  for (const LaguerreMpcDesign* d : {&z, &s}) {
    const double beta = d->params.beta;
    std::vector<std::complex<double>> expected;
    for (int k = 0; k < 3; ++k) {
      const std::complex<double> w = std::polar(1.0, 2.0 * M_PI * k / 3.0);
      expected.push_back(-std::sqrt(beta * beta + w) - beta);  // principal sqrt: Re > 0
    }
    for (int i = 0; i < 3; ++i) {
      double best = INFINITY;
      for (const auto& e : expected) best = std::min(best, std::abs(d->lqr_eigenvalues(i) - e));
      EXPECT_LT(best, 1e-9) << d->lqr_eigenvalues.transpose();
    }
  }
  // Prescribed degree of stability: every pole of A - B K_lqr left of -β
  // (docs/control.md §2.6: -9.95, -19.98).
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(z.lqr_eigenvalues(i).real(), -5.0);
    EXPECT_LT(s.lqr_eigenvalues(i).real(), -10.0);
  }
  EXPECT_NEAR(z.lqr_eigenvalues(2).real(), -9.95, 0.01);
  EXPECT_NEAR(s.lqr_eigenvalues(2).real(), -19.98, 0.01);
}

TEST(LaguerreMpc, OmegaIsSymmetricPositiveDefinite) {
  for (const LaguerreParams& p : {kPaperZeta, kPaperSigma, kMatchedZeta, kMatchedSigma}) {
    const LaguerreMpcDesign d = design_laguerre_mpc(p);
    EXPECT_LT((d.omega - d.omega.transpose()).norm(), 1e-12 * d.omega.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(d.omega);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "p=" << p.pole;
  }
}

TEST(LaguerreMpc, AlgebraicAndQuadratureOmegaPsiAgree) {
  for (const LaguerreParams& p : {kPaperZeta, kPaperSigma, kMatchedZeta, kMatchedSigma}) {
    const LaguerreMpcDesign exact = design_laguerre_mpc(p, OmegaPsiMethod::kLyapunov);
    const OmegaPsi quad = omega_psi_quadrature(p, exact.q_alpha, 5e-4);
    EXPECT_LT(rel(quad.omega, exact.omega), 1e-6) << "p=" << p.pole << " alpha=" << p.alpha;
    EXPECT_LT(rel(quad.psi, exact.psi), 1e-6) << "p=" << p.pole << " alpha=" << p.alpha;
  }
}

TEST(LaguerreMpc, QuadratureHandlesPoleEqualToAlpha) {
  // The Sylvester recursion is singular when α = p; the design must still agree.
  const LaguerreParams p = params(10.0, 4, 5.0, 10.0, 5.0);
  const LaguerreMpcDesign exact = design_laguerre_mpc(p);
  const OmegaPsi quad = omega_psi_quadrature(p, exact.q_alpha, 5e-4);
  EXPECT_LT(rel(quad.omega, exact.omega), 1e-6);
  EXPECT_LT(rel(quad.psi, exact.psi), 1e-6);
}

TEST(LaguerreMpc, PoleAlphaPlusTwoBetaWithSixTermsReproducesTheLqrGain) {
  const LaguerreMpcDesign z = design_laguerre_mpc(kMatchedZeta);
  const LaguerreMpcDesign s = design_laguerre_mpc(kMatchedSigma);
  EXPECT_LT(rel(z.k_mpc, z.k_lqr), 1e-6) << z.k_mpc << " vs " << z.k_lqr;
  EXPECT_LT(rel(s.k_mpc, s.k_lqr), 1e-6) << s.k_mpc << " vs " << s.k_lqr;
  EXPECT_LT(rel(z.k_mpc, Eigen::RowVector3d(30.0, 300.0, 1000.0)), 1e-4);  // table precision
  EXPECT_LT(rel(s.k_mpc, Eigen::RowVector3d(60.0, 1200.0, 8000.0)), 1e-4);
}

TEST(LaguerreMpc, GainErrorShrinksAsTermsGrowForAnotherPole) {
  // Below the matched pole (20 for α = 10, β = 5) the error falls monotonically; above it the
  // first few terms can overshoot (p = 60: N = 1 beats N = 2), so the check uses p < α + 2β.
  for (double pole : {2.0, 5.0, 10.0}) {
    double previous = INFINITY;
    for (int n = 1; n <= 12; ++n) {
      const LaguerreMpcDesign d = design_laguerre_mpc(params(pole, n, 70.0, 10.0, 5.0));
      const double err = rel(d.k_mpc, d.k_lqr);
      EXPECT_LT(err, previous) << "p=" << pole << " N=" << n;
      previous = err;
    }
    EXPECT_LT(previous, 0.6) << "p=" << pole;
  }
}

TEST(LaguerreMpc, HorizonIsSecondsAndSeventyIsInfiniteInPractice) {
  for (const LaguerreParams& base : {kPaperZeta, kPaperSigma}) {
    LaguerreParams a = base, b = base;
    a.horizon_s = 40.0;
    b.horizon_s = 1.0;
    const LaguerreMpcDesign d70 = design_laguerre_mpc(base);
    const LaguerreMpcDesign d40 = design_laguerre_mpc(a);
    const LaguerreMpcDesign d1 = design_laguerre_mpc(b);
    EXPECT_LT(rel(d40.k_mpc, d70.k_mpc), 1e-8) << d40.k_mpc << " vs " << d70.k_mpc;
    EXPECT_GT(rel(d1.k_mpc, d70.k_mpc), 0.1) << d1.k_mpc << " vs " << d70.k_mpc;
  }
}

TEST(LaguerreMpc, PaperSigmaGainLeavesTheNominalLoopWithARightHalfPlanePair) {
  // docs/control.md §2.6: with p = 0.6 the σ design is unstable if q̈ = u_mpc held exactly.
  const LaguerreMpcDesign s = design_laguerre_mpc(kPaperSigma);
  int rhp = 0;
  for (int i = 0; i < 3; ++i) rhp += s.mpc_eigenvalues(i).real() > 0.0 ? 1 : 0;
  EXPECT_EQ(rhp, 2) << s.mpc_eigenvalues.transpose();
  // ...and the paper gains are far from the LQR limit (much softer).
  EXPECT_GT(rel(s.k_mpc, s.k_lqr), 0.5);
}

TEST(LaguerreMpc, PredictedInputChangeRowMatchesDirectIntegration) {
  const LaguerreMpcDesign d = design_laguerre_mpc(kMatchedZeta);
  const double tau = 0.05;
  const Eigen::RowVectorXd row = predicted_input_change_row(d, tau);
  // ∫_0^τ e^{αs} L(s)^T ds by fine midpoint quadrature.
  const int steps = 20000;
  const double h = tau / steps;
  Eigen::RowVectorXd acc = Eigen::RowVectorXd::Zero(d.params.terms);
  for (int i = 0; i < steps; ++i) {
    const double s = (i + 0.5) * h;
    acc += h * std::exp(d.params.alpha * s) *
           (amsys::linalg::matrix_exponential(d.a_l, s) * d.l0).transpose();
  }
  EXPECT_LT((row - acc).norm(), 1e-7 * acc.norm());
}

TEST(LaguerreMpc, InvalidParametersRefused) {
  EXPECT_THROW(design_laguerre_mpc(params(0.0, 6, 70, 10, 5)), std::invalid_argument);
  EXPECT_THROW(design_laguerre_mpc(params(0.6, 0, 70, 10, 5)), std::invalid_argument);
  EXPECT_THROW(design_laguerre_mpc(params(0.6, 17, 70, 10, 5)), std::invalid_argument);
  EXPECT_THROW(design_laguerre_mpc(params(0.6, 6, 0, 10, 5)), std::invalid_argument);
  EXPECT_THROW(design_laguerre_mpc(params(0.6, 6, 70, 0, 5)), std::invalid_argument);
  EXPECT_THROW(design_laguerre_mpc(params(0.6, 6, 70, 10, -1)), std::invalid_argument);
}
