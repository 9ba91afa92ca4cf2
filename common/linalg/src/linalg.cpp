#include "amsys/linalg/linalg.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <stdexcept>
#include <unsupported/Eigen/KroneckerProduct>
#include <unsupported/Eigen/MatrixFunctions>

namespace amsys::linalg {

Eigen::MatrixXd solve_continuous_lyapunov(const Eigen::MatrixXd& f, const Eigen::MatrixXd& w) {
  const Eigen::Index n = f.rows();
  if (f.cols() != n || w.rows() != n || w.cols() != n) {
    throw std::invalid_argument("solve_continuous_lyapunov: F and W must be square and alike");
  }
  const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd ft = f.transpose();
  // vec(F^T X) = (I ⊗ F^T) vec X and vec(X F) = (F^T ⊗ I) vec X (column-major vec).
  const Eigen::MatrixXd k = Eigen::kroneckerProduct(eye, ft) + Eigen::kroneckerProduct(ft, eye);
  const Eigen::VectorXd rhs = -Eigen::Map<const Eigen::VectorXd>(w.data(), n * n);
  const Eigen::VectorXd x = k.fullPivLu().solve(rhs);
  Eigen::MatrixXd out = Eigen::Map<const Eigen::MatrixXd>(x.data(), n, n);
  if ((w - w.transpose()).norm() <= 1e-14 * (1.0 + w.norm())) out = 0.5 * (out + out.transpose());
  return out;
}

namespace {

// One Newton-Kleinman step: given P, K = R^-1 B^T P, solve (A - B K)^T P+ + P+ (A - B K) + Q +
// K^T R K = 0.
Eigen::MatrixXd newton_kleinman_step(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                     const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                                     const Eigen::MatrixXd& p) {
  const Eigen::MatrixXd k = r.ldlt().solve(b.transpose() * p);
  const Eigen::MatrixXd acl = a - b * k;
  return solve_continuous_lyapunov(acl, q + k.transpose() * r * k);
}

double care_residual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& q,
                     const Eigen::MatrixXd& r, const Eigen::MatrixXd& p) {
  const Eigen::MatrixXd res =
      p * a + a.transpose() * p - p * b * r.ldlt().solve(b.transpose() * p) + q;
  return res.norm() / (1.0 + p.norm() * (1.0 + a.norm()) + q.norm());
}

}  // namespace

Eigen::MatrixXd solve_care(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                           const Eigen::MatrixXd& q, const Eigen::MatrixXd& r) {
  const Eigen::Index n = a.rows();
  const Eigen::MatrixXd s = b * r.ldlt().solve(b.transpose());
  Eigen::MatrixXd ham(2 * n, 2 * n);
  ham << a, -s, -q, -a.transpose();
  Eigen::EigenSolver<Eigen::MatrixXd> es(ham);
  if (es.info() != Eigen::Success)
    throw std::runtime_error("solve_care: eigen decomposition failed");
  Eigen::MatrixXcd x(2 * n, n);
  Eigen::Index cols = 0;
  const double scale = 1.0 + ham.norm();
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    const double re = es.eigenvalues()(i).real();
    if (std::abs(re) <= 1e-12 * scale) {
      throw std::runtime_error("solve_care: Hamiltonian has imaginary-axis eigenvalues");
    }
    if (re < 0.0 && cols < n) x.col(cols++) = es.eigenvectors().col(i);
  }
  if (cols != n) throw std::runtime_error("solve_care: stable subspace has the wrong dimension");
  const Eigen::MatrixXcd x1 = x.topRows(n);
  const Eigen::MatrixXcd x2 = x.bottomRows(n);
  Eigen::MatrixXd p = (x2 * x1.fullPivLu().inverse()).real();
  p = 0.5 * (p + p.transpose());
  // Polish: Newton-Kleinman converges quadratically from a stabilising start.
  for (int it = 0; it < 6; ++it) {
    if (care_residual(a, b, q, r, p) < 1e-15) break;
    p = newton_kleinman_step(a, b, q, r, p);
  }
  if (!p.allFinite() || care_residual(a, b, q, r, p) > 1e-9) {
    throw std::runtime_error("solve_care: no accurate stabilising solution");
  }
  return p;
}

Eigen::MatrixXd integral_of_exponential(const Eigen::MatrixXd& m, double t) {
  const Eigen::Index n = m.rows();
  Eigen::MatrixXd big = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  big.topLeftCorner(n, n) = m * t;
  big.topRightCorner(n, n) = Eigen::MatrixXd::Identity(n, n) * t;
  const Eigen::MatrixXd e = big.exp();
  return e.topRightCorner(n, n);
}

Eigen::MatrixXd matrix_exponential(const Eigen::MatrixXd& m, double t) {
  const Eigen::MatrixXd mt = m * t;
  return mt.exp();
}

Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& m) {
  if (m.rows() != m.cols()) throw std::invalid_argument("eigenvalues: M must be square");
  Eigen::EigenSolver<Eigen::MatrixXd> es(m, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("eigenvalues: decomposition failed");
  return es.eigenvalues();
}

}  // namespace amsys::linalg
