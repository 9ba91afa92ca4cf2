#pragma once

#include <Eigen/Core>

// Offline linear algebra for the controller design (docs/control.md §2.3) and the estimator's
// gains. These run once when a profile is loaded, never in the control loop, so they use
// dynamic-size matrices; eigenvalues() is the project's one instantiation of Eigen's EigenSolver.
namespace amsys::linalg {

// Solves the continuous Lyapunov equation F^T X + X F + W = 0 by its Kronecker form
// (I ⊗ F^T + F^T ⊗ I) vec X = -vec W (docs/control.md §2.3 (a)). Needs F Hurwitz for X to be the
// integral of e^{F^T t} W e^{F t}; the result is symmetrised when W is symmetric.
Eigen::MatrixXd solve_continuous_lyapunov(const Eigen::MatrixXd& f, const Eigen::MatrixXd& w);

// Stabilising solution P of the CARE  P A + A^T P - P B R^-1 B^T P + Q = 0 (docs/control.md §2.3):
// stable invariant subspace of the Hamiltonian [A, -B R^-1 B^T; -Q, -A^T] (P = X2 X1^-1), then
// Newton-Kleinman steps to polish it to machine precision. Throws std::runtime_error if (A, B)
// has no stabilising solution (Hamiltonian eigenvalues on the imaginary axis).
Eigen::MatrixXd solve_care(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                           const Eigen::MatrixXd& q, const Eigen::MatrixXd& r);

// ∫_0^t e^{M s} ds, from the exponential of the block matrix [M I; 0 0] t (valid for singular M).
Eigen::MatrixXd integral_of_exponential(const Eigen::MatrixXd& m, double t);

// e^{M t} (scaling and squaring Padé, Eigen's MatrixFunctions).
Eigen::MatrixXd matrix_exponential(const Eigen::MatrixXd& m, double t);

// Eigenvalues of the square matrix M, in the order of Eigen's real Schur form (no sorting).
// Throws std::runtime_error if the decomposition does not converge.
Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& m);

}  // namespace amsys::linalg
