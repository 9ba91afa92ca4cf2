#pragma once

#include <Eigen/Core>

// Liuping Wang's continuous-time Laguerre MPC with exponential weighting and a prescribed degree
// of stability, for one SISO axis of the DOb-linearised plant (eqs. 13-15, docs/control.md §2.3).
namespace amsys::control {

// Upper bound on the number of Laguerre terms, so that the run-time matrices are fixed-size.
inline constexpr int kMaxLaguerreTerms = 16;

// Per-axis MPC design parameters (paper Table 1: a, b, Tp, α ("%"), β).
struct LaguerreParams {
  double pole = 0.6;        // a = p, Laguerre scaling pole, 1/s
  int terms = 6;            // b = N, number of Laguerre terms
  double horizon_s = 70.0;  // Tp, prediction window in seconds (docs/control.md §2.6)
  double alpha = 10.0;      // exponential weight α, 1/s (design model A - αI)
  double beta = 5.0;        // prescribed degree of stability β, 1/s (CARE of A + βI)
};

// Throws std::invalid_argument naming the bad field.
void validate_laguerre_params(const LaguerreParams& p);

// Augmented design model of eq. (14), x = [q̈; q̇; q], input u̇_mpc. The paper prints "Cp 1" in the
// corner of A; Wang's augmentation (and stability of the design) needs 0 there
// (docs/control.md §2.3).
struct AxisModel {
  Eigen::Matrix3d a;
  Eigen::Vector3d b;
  Eigen::RowVector3d c;
};
AxisModel augmented_axis_model();

// A_l and L(0) of the Laguerre network L̇ = A_l L (docs/control.md §2.3).
Eigen::MatrixXd laguerre_generator(double pole, int terms);
Eigen::VectorXd laguerre_initial(double pole, int terms);

// Cost matrices of J = η^T Ω η + 2 η^T Ψ x̃ + const for the exponentially weighted model
// (A_α = A - αI, B, Q_α, R = 1).
struct OmegaPsi {
  Eigen::MatrixXd omega;  // N x N
  Eigen::MatrixXd psi;    // N x 3
};
// Exact: Lyapunov equation of the composite system [x̃; ν] (docs/control.md §2.3 (a)).
OmegaPsi omega_psi_lyapunov(const LaguerreParams& p, const Eigen::Matrix3d& q_alpha);
// Cross-check: Wang's Sylvester recursion for φ(τ) and composite Simpson quadrature with a step
// of about `step_s` (docs/control.md §2.3 (b)); the R term is integrated too, not approximated
// by I.
OmegaPsi omega_psi_quadrature(const LaguerreParams& p, const Eigen::Matrix3d& q_alpha,
                              double step_s);

enum class OmegaPsiMethod { kLyapunov, kQuadrature };

// Everything the design of one axis produces; immutable once built.
struct LaguerreMpcDesign {
  LaguerreParams params;
  Eigen::Matrix3d riccati;   // P: CARE of (A + βI, B, Q = C^T C, R = 1)
  Eigen::RowVector3d k_lqr;  // R^-1 B^T P: LQR gain of the β-shifted model
  Eigen::Matrix3d a_alpha;   // A - αI
  Eigen::Matrix3d q_alpha;   // C^T C + 2(α + β) P
  Eigen::MatrixXd a_l;       // Laguerre generator
  Eigen::VectorXd l0;        // L(0)
  Eigen::MatrixXd omega;     // Ω
  Eigen::MatrixXd psi;       // Ψ
  Eigen::RowVector3d k_mpc;  // L(0)^T Ω^-1 Ψ: u̇ = -K_mpc x̃ (receding horizon, unconstrained)
  Eigen::Vector3cd mpc_eigenvalues;  // eig(A - B K_mpc): nominal loop q̈ = u_mpc
  Eigen::Vector3cd lqr_eigenvalues;  // eig(A - B K_lqr)
};

LaguerreMpcDesign design_laguerre_mpc(const LaguerreParams& p,
                                      OmegaPsiMethod method = OmegaPsiMethod::kLyapunov,
                                      double quadrature_step_s = 5e-4);

// The design model with a first-order actuator lag between u_mpc and q̈ (docs/control.md §10):
// x = [u_mpc; a; q̇; q], ȧ = (u_mpc - a) / T_lag, q̈ = a; input u̇_mpc, output q. With T_lag = 0 it
// is the model of eq. (14). Same Q = C^T C, R = 1, α, β and Laguerre network as the 3-state
// design; every field is dynamic-size (4 states, or 3 when lag_s = 0).
inline constexpr int kMaxAxisStates = 4;
struct LaggedMpcDesign {
  LaguerreParams params;
  double lag_s = 0.0;
  Eigen::MatrixXd a, b, c;           // design model
  Eigen::MatrixXd riccati;           // CARE of (A + βI, B, Q, R)
  Eigen::RowVectorXd k_lqr;          // LQR gain of the β-shifted model
  Eigen::MatrixXd a_l;               // Laguerre generator
  Eigen::VectorXd l0;                // L(0)
  Eigen::MatrixXd omega;             // Ω
  Eigen::MatrixXd psi;               // Ψ (N x states)
  Eigen::RowVectorXd k_mpc;          // u̇ = -K_mpc x̃
  Eigen::VectorXcd mpc_eigenvalues;  // eig(A - B K_mpc), sorted by real part
};
LaggedMpcDesign design_lagged_mpc(const LaguerreParams& p, double lag_s);

// Row vector r with u(τ) - u(0) = ∫_0^τ u̇ = r η for the actual (unweighted) input rate
// u̇(τ) = e^{ατ} L(τ)^T η (docs/control.md §2.4): r = L(0)^T ∫_0^τ e^{(A_l^T + αI) s} ds.
Eigen::RowVectorXd predicted_input_change_row(const LaguerreMpcDesign& d, double tau_s);
Eigen::RowVectorXd predicted_input_change_row(const LaggedMpcDesign& d, double tau_s);

}  // namespace amsys::control
