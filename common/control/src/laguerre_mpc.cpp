#include "amsys/control/laguerre_mpc.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>

#include "amsys/linalg/linalg.hpp"

namespace amsys::control {

void validate_laguerre_params(const LaguerreParams& p) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("Laguerre MPC: " + what); };
  if (!(p.pole > 0.0) || !std::isfinite(p.pole)) bad("pole must be positive");
  if (p.terms < 1 || p.terms > kMaxLaguerreTerms) {
    bad("terms must be in [1, " + std::to_string(kMaxLaguerreTerms) + "]");
  }
  if (!(p.horizon_s > 0.0) || !std::isfinite(p.horizon_s)) bad("horizon must be positive");
  // α > 0 makes the design model A - αI Hurwitz, which the Lyapunov method needs
  // (docs/control.md §2.3 (a)).
  if (!(p.alpha > 0.0) || !std::isfinite(p.alpha)) bad("alpha must be positive");
  if (!(p.beta >= 0.0) || !std::isfinite(p.beta)) bad("beta must not be negative");
}

AxisModel augmented_axis_model() {
  AxisModel m;
  // eq. (13): x_p = [q̇; q], A_p = [0 0; 1 0], B_p = [1; 0], C_p = [0 1].
  // eq. (14): A = [A_p 0; C_p 0], B = [B_p; 0], C = [0 0 1] (corner 0, not the printed 1).
  m.a << 0, 0, 0,  //
      1, 0, 0,     //
      0, 1, 0;
  m.b << 1, 0, 0;
  m.c << 0, 0, 1;
  return m;
}

Eigen::MatrixXd laguerre_generator(double pole, int terms) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(terms, terms);
  for (int i = 0; i < terms; ++i) {
    a(i, i) = -pole;
    for (int j = 0; j < i; ++j) a(i, j) = -2.0 * pole;
  }
  return a;
}

Eigen::VectorXd laguerre_initial(double pole, int terms) {
  return Eigen::VectorXd::Constant(terms, std::sqrt(2.0 * pole));
}

OmegaPsi omega_psi_lyapunov(const LaguerreParams& p, const Eigen::Matrix3d& q_alpha) {
  const AxisModel m = augmented_axis_model();
  const int n = 3;
  const int nl = p.terms;
  const Eigen::MatrixXd a_l = laguerre_generator(p.pole, nl);
  const Eigen::VectorXd l0 = laguerre_initial(p.pole, nl);
  // χ = [x̃; ν], u̇ = L(0)^T ν, ν̇ = A_l^T ν, ν(0) = η.
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(n + nl, n + nl);
  f.topLeftCorner(n, n) = m.a - p.alpha * Eigen::Matrix3d::Identity();
  f.topRightCorner(n, nl) = m.b * l0.transpose();
  f.bottomRightCorner(nl, nl) = a_l.transpose();
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(n + nl, n + nl);
  w.topLeftCorner(n, n) = q_alpha;
  w.bottomRightCorner(nl, nl) = l0 * l0.transpose();  // R = 1
  const Eigen::MatrixXd x_inf = linalg::solve_continuous_lyapunov(f, w);
  const Eigen::MatrixXd e = linalg::matrix_exponential(f, p.horizon_s);
  Eigen::MatrixXd x = x_inf - e.transpose() * x_inf * e;
  x = 0.5 * (x + x.transpose());
  OmegaPsi out;
  out.omega = x.bottomRightCorner(nl, nl);
  out.psi = x.bottomLeftCorner(nl, n);
  return out;
}

OmegaPsi omega_psi_quadrature(const LaguerreParams& p, const Eigen::Matrix3d& q_alpha,
                              double step_s) {
  const AxisModel m = augmented_axis_model();
  const int nl = p.terms;
  const Eigen::MatrixXd a = m.a - p.alpha * Eigen::Matrix3d::Identity();
  const Eigen::MatrixXd b = m.b;
  const Eigen::MatrixXd a_l = laguerre_generator(p.pole, nl);
  const Eigen::VectorXd l0 = laguerre_initial(p.pole, nl);

  long steps = static_cast<long>(std::ceil(p.horizon_s / step_s));
  if (steps % 2 != 0) ++steps;  // Simpson needs an even number of intervals
  const double h = p.horizon_s / static_cast<double>(steps);

  const Eigen::MatrixXd e_a_h = linalg::matrix_exponential(a, h);
  const Eigen::MatrixXd e_l_h = linalg::matrix_exponential(a_l.transpose(), h);  // e^{A_l^T h}
  const Eigen::RowVectorXd l_h = l0.transpose() * e_l_h;                         // L(h)^T

  // φ(h)^T solves A X - X A_l^T = -B L(h)^T + e^{Ah} B L(0)^T; A_l^T is upper triangular, so
  // column k: (A + pI) X_k = Y_k - 2p Σ_{j<k} X_j. Singular when α = p: then take the exact
  // block of the composite exponential instead.
  Eigen::MatrixXd phi_h(3, nl);
  if (std::abs(p.alpha - p.pole) > 1e-9 * (1.0 + p.pole)) {
    const Eigen::MatrixXd y = -b * l_h + e_a_h * b * l0.transpose();
    const Eigen::MatrixXd lhs = a + p.pole * Eigen::MatrixXd::Identity(3, 3);
    const auto lu = lhs.partialPivLu();
    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
    for (int k = 0; k < nl; ++k) {
      phi_h.col(k) = lu.solve(y.col(k) - 2.0 * p.pole * acc);
      acc += phi_h.col(k);
    }
  } else {
    Eigen::MatrixXd f = Eigen::MatrixXd::Zero(3 + nl, 3 + nl);
    f.topLeftCorner(3, 3) = a;
    f.topRightCorner(3, nl) = b * l0.transpose();
    f.bottomRightCorner(nl, nl) = a_l.transpose();
    phi_h = linalg::matrix_exponential(f, h).topRightCorner(3, nl);
  }

  Eigen::MatrixXd phi_t = Eigen::MatrixXd::Zero(3, nl);     // φ(τ)^T
  Eigen::MatrixXd e_a = Eigen::MatrixXd::Identity(3, 3);    // e^{A τ}
  Eigen::MatrixXd e_l = Eigen::MatrixXd::Identity(nl, nl);  // e^{A_l^T τ}
  Eigen::MatrixXd omega = Eigen::MatrixXd::Zero(nl, nl);
  Eigen::MatrixXd psi = Eigen::MatrixXd::Zero(nl, 3);
  for (long i = 0; i <= steps; ++i) {
    const double wgt = (i == 0 || i == steps) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    const Eigen::RowVectorXd l_t = l0.transpose() * e_l;  // L(τ)^T
    omega.noalias() += wgt * (phi_t.transpose() * q_alpha * phi_t + l_t.transpose() * l_t);
    psi.noalias() += wgt * (phi_t.transpose() * q_alpha * e_a);
    // φ(τ+h)^T = e^{Ah} φ(τ)^T + φ(h)^T e^{A_l^T τ}
    phi_t = e_a_h * phi_t + phi_h * e_l;
    e_a = e_a * e_a_h;
    e_l = e_l * e_l_h;
  }
  OmegaPsi out;
  out.omega = (h / 3.0) * omega;
  out.omega = 0.5 * (out.omega + out.omega.transpose());
  out.psi = (h / 3.0) * psi;
  return out;
}

namespace {
Eigen::Vector3cd eigenvalues_of(const Eigen::Matrix3d& m) {
  Eigen::Vector3cd ev = linalg::eigenvalues(m);
  // Sorted by real part, then imaginary part, so that printed and compared values are stable.
  std::sort(ev.data(), ev.data() + 3,
            [](const std::complex<double>& x, const std::complex<double>& y) {
              if (x.real() != y.real()) return x.real() < y.real();
              return x.imag() < y.imag();
            });
  return ev;
}
}  // namespace

LaguerreMpcDesign design_laguerre_mpc(const LaguerreParams& p, OmegaPsiMethod method,
                                      double quadrature_step_s) {
  validate_laguerre_params(p);
  const AxisModel m = augmented_axis_model();
  LaguerreMpcDesign d;
  d.params = p;
  const Eigen::Matrix3d q = m.c.transpose() * m.c;                            // Q = C^T C
  const Eigen::Matrix<double, 1, 1> r = Eigen::Matrix<double, 1, 1>::Ones();  // R = 1
  const Eigen::Matrix3d a_beta = m.a + p.beta * Eigen::Matrix3d::Identity();
  d.riccati = linalg::solve_care(a_beta, m.b, q, r);
  d.k_lqr = m.b.transpose() * d.riccati;
  d.a_alpha = m.a - p.alpha * Eigen::Matrix3d::Identity();
  // docs/control.md §2.3: P also solves the CARE of (A - αI, Q + 2(α + β)P), so the weighted design
  // keeps the LQR optimum of the β-shifted model as its N, Tp → ∞ limit while staying Hurwitz.
  d.q_alpha = q + 2.0 * (p.alpha + p.beta) * d.riccati;
  d.a_l = laguerre_generator(p.pole, p.terms);
  d.l0 = laguerre_initial(p.pole, p.terms);
  const OmegaPsi op = method == OmegaPsiMethod::kLyapunov
                          ? omega_psi_lyapunov(p, d.q_alpha)
                          : omega_psi_quadrature(p, d.q_alpha, quadrature_step_s);
  d.omega = op.omega;
  d.psi = op.psi;
  d.k_mpc = d.l0.transpose() * d.omega.ldlt().solve(d.psi);
  d.mpc_eigenvalues = eigenvalues_of(m.a - m.b * d.k_mpc);
  d.lqr_eigenvalues = eigenvalues_of(m.a - m.b * d.k_lqr);
  return d;
}

LaggedMpcDesign design_lagged_mpc(const LaguerreParams& p, double lag_s) {
  validate_laguerre_params(p);
  if (!(lag_s >= 0.0) || !std::isfinite(lag_s)) {
    throw std::invalid_argument("Laguerre MPC: lag must be finite and not negative");
  }
  LaggedMpcDesign d;
  d.params = p;
  d.lag_s = lag_s;
  const AxisModel m3 = augmented_axis_model();
  const int n = lag_s > 0.0 ? 4 : 3;
  if (n == 3) {
    d.a = m3.a;
    d.b = m3.b;
    d.c = m3.c;
  } else {
    // x = [u; a; q̇; q]: u̇ = input, ȧ = (u - a)/T, q̈ = a.
    d.a = Eigen::MatrixXd::Zero(4, 4);
    d.a(1, 0) = 1.0 / lag_s;
    d.a(1, 1) = -1.0 / lag_s;
    d.a(2, 1) = 1.0;
    d.a(3, 2) = 1.0;
    d.b = Eigen::VectorXd::Unit(4, 0);
    d.c = Eigen::RowVectorXd::Unit(4, 3);
  }
  const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd q = d.c.transpose() * d.c;
  const Eigen::MatrixXd r = Eigen::MatrixXd::Ones(1, 1);
  d.riccati = linalg::solve_care(d.a + p.beta * eye, d.b, q, r);
  d.k_lqr = d.b.transpose() * d.riccati;
  const Eigen::MatrixXd a_alpha = d.a - p.alpha * eye;
  const Eigen::MatrixXd q_alpha = q + 2.0 * (p.alpha + p.beta) * d.riccati;
  const int nl = p.terms;
  d.a_l = laguerre_generator(p.pole, nl);
  d.l0 = laguerre_initial(p.pole, nl);
  // Ω, Ψ by the composite-system Lyapunov equation, as omega_psi_lyapunov.
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(n + nl, n + nl);
  f.topLeftCorner(n, n) = a_alpha;
  f.topRightCorner(n, nl) = d.b * d.l0.transpose();
  f.bottomRightCorner(nl, nl) = d.a_l.transpose();
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(n + nl, n + nl);
  w.topLeftCorner(n, n) = q_alpha;
  w.bottomRightCorner(nl, nl) = d.l0 * d.l0.transpose();
  const Eigen::MatrixXd x_inf = linalg::solve_continuous_lyapunov(f, w);
  const Eigen::MatrixXd e = linalg::matrix_exponential(f, p.horizon_s);
  Eigen::MatrixXd x = x_inf - e.transpose() * x_inf * e;
  x = 0.5 * (x + x.transpose());
  d.omega = x.bottomRightCorner(nl, nl);
  d.psi = x.bottomLeftCorner(nl, n);
  d.k_mpc = d.l0.transpose() * d.omega.ldlt().solve(d.psi);
  Eigen::VectorXcd ev = linalg::eigenvalues(d.a - d.b * d.k_mpc);
  std::sort(ev.data(), ev.data() + ev.size(),
            [](const std::complex<double>& x1, const std::complex<double>& y1) {
              if (x1.real() != y1.real()) return x1.real() < y1.real();
              return x1.imag() < y1.imag();
            });
  d.mpc_eigenvalues = ev;
  return d;
}

Eigen::RowVectorXd predicted_input_change_row(const LaguerreMpcDesign& d, double tau_s) {
  const int nl = d.params.terms;
  const Eigen::MatrixXd mm = d.a_l.transpose() + d.params.alpha * Eigen::MatrixXd::Identity(nl, nl);
  return d.l0.transpose() * linalg::integral_of_exponential(mm, tau_s);
}

Eigen::RowVectorXd predicted_input_change_row(const LaggedMpcDesign& d, double tau_s) {
  const int nl = d.params.terms;
  const Eigen::MatrixXd mm = d.a_l.transpose() + d.params.alpha * Eigen::MatrixXd::Identity(nl, nl);
  return d.l0.transpose() * linalg::integral_of_exponential(mm, tau_s);
}

}  // namespace amsys::control
