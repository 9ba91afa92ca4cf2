#include "amsys/control/hildreth.hpp"

#include <Eigen/Dense>
#include <algorithm>

namespace amsys::control {

QpResult hildreth_solve(const Eigen::Ref<const Eigen::MatrixXd>& e_inv,
                        const Eigen::Ref<const Eigen::MatrixXd>& m,
                        const Eigen::Ref<const Eigen::MatrixXd>& h,
                        const Eigen::Ref<const Eigen::VectorXd>& m_eta0,
                        const Eigen::Ref<const Eigen::VectorXd>& gamma,
                        Eigen::Ref<Eigen::VectorXd> eta, HildrethWorkspace& work,
                        const HildrethOptions& options) {
  const Eigen::Index nc = m.rows();
  QpResult result;
  bool feasible = true;
  for (Eigen::Index i = 0; i < nc; ++i) {
    if (m_eta0(i) > gamma(i)) {
      feasible = false;
      break;
    }
  }
  if (feasible) {
    work.lambda.setZero(nc);  // the solution's multipliers: the next warm start begins there
    return result;
  }

  // Dual: max_λ≥0 -½ λ^T H λ - λ^T k with k = γ + M E^-1 f = γ - M η0.
  work.k.resize(nc);
  work.k = gamma - m_eta0;
  if (!options.warm_start || work.lambda.size() != nc || !work.lambda.allFinite()) {
    work.lambda.setZero(nc);
  }
  result.converged = false;
  for (int sweep = 0; sweep < options.max_sweeps; ++sweep) {
    double change = 0.0, size = 0.0;
    for (Eigen::Index i = 0; i < nc; ++i) {
      const double hii = h(i, i);
      if (!(hii > 0.0)) continue;  // a zero row constrains nothing
      const double w = work.k(i) + h.row(i).dot(work.lambda) - hii * work.lambda(i);
      const double li = std::max(0.0, -w / hii);
      const double d = li - work.lambda(i);
      change += d * d;
      size += li * li;
      work.lambda(i) = li;
    }
    result.sweeps = sweep + 1;
    // Relative to the multipliers' size: Ω (hence λ) scales with the weights, which differ by
    // orders of magnitude between the axes' designs.
    if (change <= options.tolerance * std::max(1.0, size)) {
      result.converged = true;
      break;
    }
  }
  work.correction.resize(eta.size());
  work.correction.noalias() = m.transpose() * work.lambda;
  eta.noalias() -= e_inv * work.correction;
  for (Eigen::Index i = 0; i < nc; ++i) {
    if (work.lambda(i) > options.active_threshold) ++result.active;
  }
  return result;
}

QpResult hildreth_solve_dense(const Eigen::MatrixXd& e, const Eigen::VectorXd& f,
                              const Eigen::MatrixXd& m, const Eigen::VectorXd& gamma,
                              Eigen::VectorXd& eta, Eigen::VectorXd* lambda_out,
                              const HildrethOptions& options) {
  const Eigen::MatrixXd e_inv = e.ldlt().solve(Eigen::MatrixXd::Identity(e.rows(), e.cols()));
  const Eigen::MatrixXd h = m * e_inv * m.transpose();
  eta = -e_inv * f;
  const Eigen::VectorXd m_eta0 = m * eta;
  HildrethWorkspace work;
  const QpResult r = hildreth_solve(e_inv, m, h, m_eta0, gamma, eta, work, options);
  if (lambda_out != nullptr) {
    if (r.sweeps == 0) {
      lambda_out->setZero(m.rows());
    } else {
      *lambda_out = work.lambda;
    }
  }
  return r;
}

}  // namespace amsys::control
