#pragma once

#include <Eigen/Core>

// Hildreth's quadratic programming procedure (docs/control.md §2.4, as in Wang's book):
//   min ½ η^T E η + η^T f   subject to   M η ≤ γ
// solved through its dual by Gauss-Seidel sweeps on the multipliers λ ≥ 0. It never fails: for
// conflicting constraints it returns a compromise after the sweep limit.
namespace amsys::control {

inline constexpr int kMaxQpVariables = 16;
inline constexpr int kMaxQpConstraints = 32;

using QpVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxQpConstraints, 1>;
using QpEta = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxQpVariables, 1>;

struct HildrethOptions {
  int max_sweeps = 80;            // Wang uses 38; 80 leaves margin for tight corner cases
  double tolerance = 1e-10;       // stop when ‖Δλ‖² < tolerance
  double active_threshold = 0.0;  // λ_i > threshold counts as an active constraint
  // Start the sweeps from the multipliers left in the workspace (the previous step's solution of
  // the same axis): consecutive receding-horizon QPs differ little, and the dual of nearly
  // parallel instant rows is ill-conditioned, so a cold start needs hundreds of sweeps.
  bool warm_start = false;
};

struct QpResult {
  int sweeps = 0;  // Gauss-Seidel sweeps done (0: unconstrained optimum was feasible)
  int active = 0;  // constraints with λ_i > active_threshold
  bool converged = true;
};

// Work buffers of one QP, sized once (fixed capacity: no heap allocation while solving). With
// warm_start, `lambda` carries the multipliers from one solve to the next.
struct HildrethWorkspace {
  QpVector k;
  QpVector lambda;
  QpEta correction;
};

// Solves the QP given the precomputed E^-1 (n×n), H = M E^-1 M^T (m×m) and M (m×n).
// On entry `eta` holds the unconstrained optimum η0 = -E^-1 f; on exit the constrained solution
// η = η0 - E^-1 M^T λ. `m_eta0` is M η0 (m), `gamma` the bounds (m).
QpResult hildreth_solve(const Eigen::Ref<const Eigen::MatrixXd>& e_inv,
                        const Eigen::Ref<const Eigen::MatrixXd>& m,
                        const Eigen::Ref<const Eigen::MatrixXd>& h,
                        const Eigen::Ref<const Eigen::VectorXd>& m_eta0,
                        const Eigen::Ref<const Eigen::VectorXd>& gamma,
                        Eigen::Ref<Eigen::VectorXd> eta, HildrethWorkspace& work,
                        const HildrethOptions& options = {});

// Convenience for tests and offline use: builds E^-1 and H itself.
QpResult hildreth_solve_dense(const Eigen::MatrixXd& e, const Eigen::VectorXd& f,
                              const Eigen::MatrixXd& m, const Eigen::VectorXd& gamma,
                              Eigen::VectorXd& eta, Eigen::VectorXd* lambda_out = nullptr,
                              const HildrethOptions& options = {});

}  // namespace amsys::control
