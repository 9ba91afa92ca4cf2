#pragma once

#include <Eigen/Core>

#include "amsys/control/controller.hpp"

// Linear analyses of a controller design at hover (for amsys-design and docs/control.md). Exact
// velocity, no noise, continuous time; the true inertias are the nominal vehicle's rigid-body
// diag M(q0), which is what makes Mn ≠ M visible (docs/control.md §2.2).
namespace amsys::control {

// One axis closed through its DOb and MPC, states [q, q̇, z_DOb, u_mpc]:
//   M q̈ = Mn u + τ̂,  τ̂ = z - Mn g q̇,  ż = g (-z + τ + Mn g q̇),  u̇ = -K_mpc [u; q̇; q - r].
Eigen::Matrix4d axis_loop_matrix(double true_inertia, double nominal_inertia, double dob_bandwidth,
                                 const Eigen::RowVector3d& k_mpc);

// The x-θ (position_axis = kX) or y-φ (kY) cascade of Fig. 4 at hover, 8 states
// [p, ṗ, z_p, u_p, σ, σ̇, z_σ, u_σ]: the position loop's force request sets σ_r through eq. (16)
// (σ_r = f / (m g)), the attitude loop tracks it, and the horizontal force m g σ moves p and
// feeds the position DOb (the force actually produced, docs/control.md §2.2).
Eigen::Matrix<double, 8, 8> cascade_matrix(const ControllerDesign& design, int position_axis);

Eigen::VectorXcd sorted_eigenvalues(const Eigen::MatrixXd& m);

// Stability margins of a loop broken at its actuator input (docs/control.md §9.2): the open loop
// from the force the plant receives to the force the controller commands, as the negative-feedback
// return ratio L(jω). The gain margin at the phase crossover (|1 / L| where arg L = -180°), the
// phase margin at the gain crossover (|L| = 1), and the delay margin: the smallest pure delay that
// closes the loop unstable, min over gain crossovers of phase margin / ω. Infinite values are
// reported as +inf (no crossover in 1e-3..1e5 rad/s).
struct LoopMargins {
  double gain_margin_db = 0.0;
  double phase_crossover_rad_s = 0.0;
  double phase_margin_deg = 0.0;
  double gain_crossover_rad_s = 0.0;
  double delay_margin_s = 0.0;
};
// `closed` is a closed-loop matrix in which state `velocity` obeys inertia * v̇ = τ, with τ the
// controller's command expressed in the states (axis_loop_matrix: velocity 1; cascade_matrix: the
// attitude rate, 5): the loop is broken there.
LoopMargins loop_margins(const Eigen::MatrixXd& closed, int velocity, double inertia);

}  // namespace amsys::control
