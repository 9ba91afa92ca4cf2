// Hildreth's QP (docs/control.md §2.4): solutions checked against the KKT conditions.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "amsys/control/hildreth.hpp"

using namespace amsys::control;

namespace {

struct Kkt {
  double stationarity;   // ‖E η + f + M^T λ‖
  double primal;         // max(M η - γ, 0)
  double dual;           // max(-λ, 0)
  double complementary;  // max |λ_i (M η - γ)_i|
};

Kkt kkt(const Eigen::MatrixXd& e, const Eigen::VectorXd& f, const Eigen::MatrixXd& m,
        const Eigen::VectorXd& g, const Eigen::VectorXd& eta, const Eigen::VectorXd& lambda) {
  const Eigen::VectorXd slack = m * eta - g;
  Kkt k;
  k.stationarity = (e * eta + f + m.transpose() * lambda).norm();
  k.primal = std::max(0.0, slack.maxCoeff());
  k.dual = std::max(0.0, -lambda.minCoeff());
  k.complementary = lambda.cwiseProduct(slack).cwiseAbs().maxCoeff();
  return k;
}

}  // namespace

TEST(Hildreth, FeasibleUnconstrainedOptimumIsReturnedWithoutSweeps) {
  Eigen::MatrixXd e(2, 2);
  e << 2, 0.5, 0.5, 1;
  const Eigen::VectorXd f = Eigen::Vector2d(-1, -1);
  Eigen::MatrixXd m(2, 2);
  m << 1, 0, 0, 1;
  const Eigen::VectorXd g = Eigen::Vector2d(10, 10);
  Eigen::VectorXd eta, lambda;
  const QpResult r = hildreth_solve_dense(e, f, m, g, eta, &lambda);
  EXPECT_EQ(r.sweeps, 0);
  EXPECT_EQ(r.active, 0);
  EXPECT_LT((e * eta + f).norm(), 1e-12);
}

TEST(Hildreth, BoxConstrainedSeparableProblemHasTheClippedSolution) {
  // min ½‖η - c‖² s.t. η ≤ b: solution min(c, b) componentwise, λ = max(c - b, 0).
  const Eigen::VectorXd c = (Eigen::VectorXd(4) << 1.0, -2.0, 3.0, 0.5).finished();
  const Eigen::VectorXd b = (Eigen::VectorXd(4) << 0.0, 0.0, 1.0, 2.0).finished();
  const Eigen::MatrixXd e = Eigen::MatrixXd::Identity(4, 4);
  Eigen::VectorXd eta, lambda;
  const QpResult r = hildreth_solve_dense(e, -c, e, b, eta, &lambda);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.active, 2);
  EXPECT_LT((eta - c.cwiseMin(b)).norm(), 1e-9);
  EXPECT_LT((lambda - (c - b).cwiseMax(0.0)).norm(), 1e-9);
}

TEST(Hildreth, CoupledConstraintsSatisfyKkt) {
  // A correlated 3-variable problem with two coupled constraints, one of them redundant.
  Eigen::MatrixXd e(3, 3);
  e << 4, 1, 0.5,  //
      1, 3, 0.2,   //
      0.5, 0.2, 2;
  const Eigen::VectorXd f = Eigen::Vector3d(-8, -6, -4);
  Eigen::MatrixXd m(3, 3);
  m << 1, 1, 1,  // η1 + η2 + η3 ≤ 1
      1, -1, 0,  // η1 - η2 ≤ 0.2
      -1, 0, 0;  // η1 ≥ -5 (inactive)
  const Eigen::VectorXd g = Eigen::Vector3d(1.0, 0.2, 5.0);
  Eigen::VectorXd eta, lambda;
  const QpResult r = hildreth_solve_dense(e, f, m, g, eta, &lambda);
  EXPECT_TRUE(r.converged);
  const Kkt k = kkt(e, f, m, g, eta, lambda);
  EXPECT_LT(k.stationarity, 1e-5);
  EXPECT_LT(k.primal, 1e-5);
  EXPECT_EQ(k.dual, 0.0);
  EXPECT_LT(k.complementary, 1e-5);
  EXPECT_GE(r.active, 1);
  EXPECT_LE(r.active, 2);
  EXPECT_EQ(lambda(2), 0.0);                  // the slack constraint carries no multiplier
  EXPECT_NEAR(m.row(0).dot(eta), 1.0, 1e-5);  // the sum constraint binds
}

TEST(Hildreth, LaguerreStyleInstantConstraintsAreEnforcedAndCounted) {
  // The controller's shape: rows ±r_j (the input at future instants) with box bounds.
  const int n = 6;
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n);
  const Eigen::MatrixXd e = a * a.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd f = Eigen::VectorXd::Constant(n, -10.0);
  Eigen::MatrixXd rows = Eigen::MatrixXd::Random(3, n);
  Eigen::MatrixXd m(6, n);
  m << rows, -rows;
  const Eigen::VectorXd g = Eigen::VectorXd::Constant(6, 0.3);  // |r_j η| ≤ 0.3
  Eigen::VectorXd eta, lambda;
  const QpResult r = hildreth_solve_dense(e, f, m, g, eta, &lambda);
  const Kkt k = kkt(e, f, m, g, eta, lambda);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.sweeps, 0);
  EXPECT_LT(k.primal, 1e-4);
  EXPECT_LT(k.stationarity, 1e-4);
  EXPECT_LT(k.complementary, 1e-4);
  int active = 0;
  for (int i = 0; i < 6; ++i) active += lambda(i) > 0.0 ? 1 : 0;
  EXPECT_EQ(r.active, active);
  EXPECT_GE(r.active, 1);
}

TEST(Hildreth, ConflictingConstraintsGiveAFiniteCompromise) {
  const Eigen::MatrixXd e = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::VectorXd f = Eigen::VectorXd::Constant(1, 0.0);
  Eigen::MatrixXd m(2, 1);
  m << 1, -1;
  const Eigen::VectorXd g = Eigen::Vector2d(-1.0, -1.0);  // η ≤ -1 and η ≥ 1
  Eigen::VectorXd eta, lambda;
  HildrethOptions opt;
  opt.max_sweeps = 30;
  const QpResult r = hildreth_solve_dense(e, f, m, g, eta, &lambda, opt);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.sweeps, 30);
  EXPECT_TRUE(eta.allFinite());
}
